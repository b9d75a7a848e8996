"""The paper's scenario files (``datasets/scenes/paper_*.toml``, ``docs/results.md``): each one
passes ``vigil check-scene``, and ``vigil plan`` solves its ``[query]`` (exit 0) with a path that
the independent NumPy sample checker of ``test_plan_cli`` accepts and the gaze hand-overs the
scene is built for. And the Fig. 3 query of ``vigil figure q-effect``: its backward spiral
shrinks as Q grows and is gone from Q = −1/cos 2Φ on, the backward part a straight line."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from test_plan_cli import check_samples

from vigil.planner import Planner
from vigil.plotting.synthesis import q_sweep, spiral_free_threshold

REPO = Path(__file__).resolve().parent.parent
SCENES = REPO / "datasets/scenes"

# Per scene: the guiding landmarks a path must use, in the order it first uses them. With one
# landmark no switch is possible; the three-landmark scene needs at least two (west → north →
# east: the west and east tags never fit in one field of view, see the scene's comment).
DESIGN = {
    "paper_fig7_free.toml": ["post"],
    "paper_fig7_obstacles.toml": ["post"],
    "paper_fig7_hard.toml": ["wall-tag"],
    "paper_fig6_three_landmarks.toml": ["west", "north", "east"],
    "paper_fig11_closet_wall.toml": ["closet"],
    "paper_fig12_closet_screen.toml": ["closet", "screen"],
}


def test_every_paper_scene_has_a_design():
    assert sorted(p.name for p in SCENES.glob("paper_*.toml")) == sorted(DESIGN)


@pytest.mark.parametrize("name", sorted(DESIGN))
def test_paper_scene_checks_and_plans(vigil, tmp_path, name):
    scene = f"datasets/scenes/{name}"
    res = vigil("check-scene", scene)
    assert res.returncode == 0 and res.stdout.strip() == "ok", res.stdout + res.stderr
    out = tmp_path / "plan.json"
    res = vigil("plan", scene, "-o", str(out))
    assert res.returncode == 0, res.stderr
    doc = json.loads(out.read_text())
    assert doc["status"] == "ok"
    planner = Planner(SCENES / name)
    check_samples(planner.scene, doc)
    landmarks = [g["landmark"] for g in doc["gaze"]]
    first_use = list(dict.fromkeys(landmarks))
    assert first_use == DESIGN[name]
    switches = doc["stats"]["switches"]
    assert switches == len(landmarks) - 1
    # exactly the designed hand-overs: the search weighs a switch like 0.5 m of roadmap, so it
    # does not alternate between landmarks where their free spaces overlap
    assert landmarks == DESIGN[name]


def test_the_q_effect_query_loses_its_backward_spiral_beyond_the_threshold():
    # the defaults of `vigil figure q-effect`: Φ = 60°, so the threshold is −1/cos 120° = 2
    fov = math.radians(60)
    start, goal = (3.0, 0.0, math.pi), (-1.5, 2.598, math.radians(-60))
    threshold = spiral_free_threshold(fov)
    assert threshold == pytest.approx(2.0)
    qs = [1.0, 1.25, 1.5, 1.75, 1.95, 2.05, 2.3, 3.0, 4.0]
    data = q_sweep(fov, start, goal, (0.0, 0.0), qs)
    below = [s for q, s in zip(qs, data["spiral"], strict=True) if q < threshold]
    above = [s for q, s in zip(qs, data["spiral"], strict=True) if q > threshold]
    assert all(s > 0 for s in below) and below == sorted(below, reverse=True)
    assert all(s == 0 for s in above)
    assert all(line > 1.5 for line in data["line"])
    assert data["word"][0].split() == ["R", "L", "S+", "R", "S-", "L", "R"]
    assert data["word"][qs.index(2.3)].split() == ["R", "L", "S+", "R", "L", "R"]
    assert spiral_free_threshold(math.radians(45)) is None
    assert spiral_free_threshold((math.radians(-50), math.radians(60))) is None


def test_q_effect_rejects_a_bad_sweep(vigil, tmp_path):
    res = vigil("figure", "q-effect", "--sweep", "3,2", "-o", str(tmp_path / "q.png"))
    assert res.returncode == 2 and "--sweep" in res.stderr
    assert list(tmp_path.iterdir()) == []
