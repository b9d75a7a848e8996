"""End to end on the paper's scenarios (Figs. 6, 7 and 9–12): the plan walked by the whole
body while the gaze is servoed on the rendered head-camera frames. Each run must keep the
paper's promise as the ground truth sees it — some landmark in the camera's view in at least
99.5 % of the frames, never none for longer than 0.2 s, the guiding one detected in at least 99 %
of the frames it is in view — keep every robot geom clear of the obstacles, inside the disc the
planner checked and the camera within the offset it assumed, reach the goal within 5 cm and 5°,
keep the visual error bounded, keep the multibody ZMP inside the support polygon and cross no
joint limit. Videos and the Rerun recording are skipped here
(``tests/test_simulate.py`` checks them)."""

from __future__ import annotations

import itertools
import json
import math
import tomllib

import numpy as np
import pytest

SCENES = [
    "obstacles.toml",
    "two_landmarks.toml",
    "four_landmarks.toml",
    "paper_fig6_three_landmarks.toml",
    "paper_fig7_free.toml",
    "paper_fig7_obstacles.toml",
    "paper_fig7_hard.toml",
    "free_space.toml",
    "fig9_columns.toml",
    "paper_fig11_closet_wall.toml",
    "paper_fig12_closet_screen.toml",
    "fig10_wide_fov.toml",
]
# The promise (issue goals): the share of rendered frames with some landmark in view, the longest
# stretch with none, and the guiding landmark detected of its in-view frames.
IN_VIEW_SHARE = 0.995
LONGEST_GAP_S = 0.2
DETECTED_SHARE = 0.99
# The centroid error, in normalised image coordinates (x = X/Z, y = Y/Z; at 320×240 and 60°
# vertical field of view the image's half-width is 0.77, its half-height 0.58, its
# half-diagonal 0.96). Where the landmark is seen, the error is bounded by the image (a
# landmark entering it at a corner after a switch comes close to the half-diagonal). Right
# after a change of guiding landmark the new one is servoed on its map-predicted centroid until
# it enters the image: that error is bounded by the angle, at the camera, between the two
# landmarks at the switch (the planner keeps it within its field of view's aperture from the
# disc's centre; the camera rides off it), measured in the run itself from the camera's
# ground-truth pose, plus 5° for the head's lag. Settled (3 s after the start and after each
# detection that follows frames without one) it stays below SETTLED_BOUND (≈ 10 px).
IMAGE_BOUND = 0.97
PREDICTED_MARGIN_DEG = 5.0
SETTLE = 3.0
SETTLED_BOUND = 0.05


def switch_angle(frames: list[dict], scene: dict) -> float:
    """The largest angle (degrees) at the camera between the landmark left and the one taken
    at a change of guiding landmark, from the frames' ground-truth camera poses; 0 without a
    switch."""
    centres = [np.asarray(lm["position"], float) for lm in scene["landmark"]]
    worst = 0.0
    for before, after in itertools.pairwise(frames):
        if before["guiding"] == after["guiding"]:
            continue
        eye = np.asarray(after["camera_pose"], float)[:3, 3]
        a, b = (centres[f["guiding"]] - eye for f in (before, after))
        cos = float(a @ b / (np.linalg.norm(a) * np.linalg.norm(b)))
        worst = max(worst, math.degrees(math.acos(max(-1.0, min(1.0, cos)))))
    return worst


@pytest.mark.parametrize("name", SCENES)
def test_closed_loop_on_the_paper_scenario(tmp_path, name, simulate, settled, repo):
    out = tmp_path / "run"
    m, frames = simulate(f"datasets/scenes/{name}", out)
    v = m["in_view"]
    assert v["any_share"] >= IN_VIEW_SHARE, v
    assert v["longest_gap"] is None or v["longest_gap"]["seconds"] <= LONGEST_GAP_S, v
    assert v["guiding_detected_share"] >= DETECTED_SHARE, v
    # the body inside the planner's disc and clear of the obstacles, the camera within its offset
    scene = tomllib.loads((repo / "datasets/scenes" / name).read_text())
    if scene.get("obstacle"):
        assert m["body_clearance"]["min_m"] > 0.0, m["body_clearance"]
    else:
        assert m["body_clearance"] is None, "no obstacle, no clearance"
    assert m["walking_extent"]["max_m"] <= scene["robot"]["radius"], m["walking_extent"]
    assert m["head_camera"]["offset_max_m"] <= scene["robot"]["camera_offset"], m["head_camera"]
    assert m["goal"]["position_error"] <= 0.05, m["goal"]
    assert m["goal"]["heading_error_deg"] <= 5.0, m["goal"]
    assert m["frames_visible"] >= 0.5 * m["frames"], "the guiding landmark is mostly visible"
    assert m["detection_ratio"] >= 0.99, (m["frames_detected_of_visible"], m["frames_visible"])
    assert m["visual_error"]["max"] <= IMAGE_BOUND, m["visual_error"]
    bound = math.tan(math.radians(min(89.0, switch_angle(frames, scene) + PREDICTED_MARGIN_DEG)))
    assert (m["visual_error"]["max_predicted"] or 0.0) <= bound, (m["visual_error"], bound)
    # the settling clock restarts at each (re-)acquisition: the first detection after a change
    # of guiding landmark or after frames without a detection
    after = settled(frames, SETTLE)
    assert len(after) > 0.5 * len(frames)
    assert max(after) <= SETTLED_BOUND, max(after)
    assert m["zmp_margin"]["multibody_min"] > 0.0, m["zmp_margin"]
    assert m["joint_limit_clearance_min"] > 0.0
    tr = np.load(out / "trajectory.npz")
    assert np.all(tr["guiding"] >= 0), "a guiding landmark at every tick"
    plan = json.loads((out / "plan.json").read_text())
    used = list(dict.fromkeys(tr["guiding"].tolist()))
    names = [g["landmark"] for g in plan["gaze"]]
    assert len(used) == len(dict.fromkeys(names)), "the walk uses the plan's landmarks"


def test_the_wide_field_of_view_needs_three_of_the_four_landmarks(vigil, repo, tmp_path):
    # Fig. 10's variant: with ±36° the plan hands over from west-centre to east directly and
    # leaves east-centre (behind its screen wall) out; with the shipped ±30° it has no path.
    text = (repo / "datasets/scenes/fig10_wide_fov.toml").read_text()
    assert "fov_deg = 36.0" in text
    for fov, code in (("36.0", 0), ("30.0", 1)):
        scene = tmp_path / f"fov{fov}.toml"
        scene.write_text(text.replace("fov_deg = 36.0", f"fov_deg = {fov}"))
        out = tmp_path / f"plan{fov}.json"
        res = vigil("plan", str(scene), "-o", str(out))
        assert res.returncode == code, res.stderr
        if code == 0:
            plan = json.loads(out.read_text())
            used = {g["landmark"] for g in plan["gaze"]}
            assert used == {"west", "west-centre", "east"}, used
        else:
            assert "no path" in res.stderr + res.stdout
