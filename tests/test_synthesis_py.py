"""The synthesis from Python: ``vigil.synthesis`` and ``vigil synth`` / ``vigil figure``."""

from __future__ import annotations

import itertools
import json
import math

import numpy as np
import pytest

from vigil import synthesis

START = (3.0, 0.0, math.pi)  # facing the landmark at the origin
GOAL = (0.0, 2.0, -math.pi / 2)


def test_shortest_returns_word_cost_segments_and_optimality():
    path = synthesis.shortest(start=START, goal=GOAL, landmark=(0, 0), fov=math.radians(30), q=2.3)
    assert path.word == "R S+ R S- L R"
    assert path.optimality == {"kind": "optimal"}
    assert math.isclose(path.cost, sum(s["cost"] for s in path.segments), rel_tol=1e-12)
    assert path.length <= path.cost <= 2.3 * path.length
    kinds = [(s["kind"], s["sign"], s["direction"]) for s in path.segments]
    assert ("spiral", "+", "forward") in kinds and ("spiral", "-", "backward") in kinds
    assert all(
        s["cost"] == pytest.approx(s["length"] * (2.3 if s["direction"] == "backward" else 1))
        for s in path.segments
    )


def test_a_half_angle_and_the_symmetric_pair_are_the_same_fov():
    a = synthesis.shortest(START, GOAL, (0, 0), math.radians(30), q=1.7)
    b = synthesis.shortest(START, GOAL, (0, 0), (-math.radians(30), math.radians(30)), q=1.7)
    assert a.cost == b.cost and a.word == b.word


def test_samples_are_feasible_rows_x_y_theta_phi_dir():
    fov = (math.radians(-20), math.radians(35))
    path = synthesis.shortest(START, (-2.0, 1.0, math.atan2(-1.0, 2.0)), (0, 0), fov, q=2.3)
    rows = path.sample(0.01, math.radians(1))
    assert rows.shape[1] == 5 and rows.dtype == np.float64
    assert np.allclose(rows[0, :3], START) and np.allclose(rows[-1, :2], (-2.0, 1.0))
    steps = np.hypot(np.diff(rows[:, 0]), np.diff(rows[:, 1]))
    assert steps.max() <= 0.01 + 1e-9
    turns = np.abs(np.angle(np.exp(1j * np.diff(rows[:, 2]))))
    assert turns.max() <= math.radians(1) + 1e-9
    assert rows[:, 3].min() >= fov[0] - 1e-9 and rows[:, 3].max() <= fov[1] + 1e-9
    # Bearing recomputed from the pose: φ = direction to the landmark − heading.
    phi = np.angle(np.exp(1j * (np.arctan2(-rows[:, 1], -rows[:, 0]) - rows[:, 2])))
    assert np.allclose(phi, rows[:, 3], atol=1e-9)
    assert set(np.unique(rows[:, 4])) <= {-1.0, 0.0, 1.0}
    assert np.all(steps[rows[1:, 4] == 0] < 1e-12), "rotations do not move"


def test_behind_the_landmark_the_path_is_epsilon_optimal():
    goal = (-4.0, 0.3, math.atan2(-0.3, 4.0))
    path = synthesis.shortest(START, goal, (0, 0), math.radians(30), q=1.0, r_min=0.05)
    opt = path.optimality
    assert opt["kind"] == "epsilon-optimal" and opt["r_min"] == 0.05
    assert 0 < opt["excess_bound"] < 1.0
    r = np.hypot(*path.sample(0.005)[:, :2].T)
    assert r.min() >= 0.05 * (1 - 1e-9)


def test_bad_input_raises_value_error_naming_the_field():
    with pytest.raises(ValueError, match=r"^goal: the point coincides with the landmark"):
        synthesis.shortest(START, (0, 0, 0), (0, 0), 0.5)
    with pytest.raises(ValueError, match=r"^start.theta: "):
        synthesis.shortest((3, 0, 0), GOAL, (0, 0), 0.5)
    with pytest.raises(ValueError, match=r"^q: "):
        synthesis.shortest(START, GOAL, (0, 0), 0.5, q=0.5)
    with pytest.raises(ValueError, match=r"^fov: "):
        synthesis.shortest(START, GOAL, (0, 0), (0.1, 0.5))
    with pytest.raises(ValueError, match=r"^start: expected \(x, y, theta\)"):
        synthesis.shortest((1, 2), GOAL, (0, 0), 0.5)


def test_partition_labels_each_goal_with_its_word():
    goals = np.array([[0.5, 0.05], [3.0, 0.1], [-2.0, 0.2], [0.0, 0.0]])
    words = synthesis.partition((1, 0, math.pi), (0, 0), math.radians(30), 1.0, goals, r_min=1e-9)
    assert words == ["L (forward)", "L (backward)", "W9", ""]


def test_cli_json_has_the_documented_fields(vigil):
    out = vigil(
        "synth",
        "--start",
        "3,0,180",
        "--goal",
        "0,2,-90",
        "--landmark",
        "0,0",
        "--fov",
        "30",
        "--q",
        "2.3",
        "--json",
    )
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert {"word", "cost", "length", "segments", "samples"} <= set(doc)
    assert doc["word"] == "R S+ R S- L R"
    assert set(doc["segments"][0]) == {"kind", "sign", "direction", "length", "cost"}
    samples = np.array(doc["samples"])
    assert samples.shape[1] == 5
    assert np.hypot(*np.diff(samples[:, :2], axis=0).T).max() <= 0.01 + 1e-9
    rotations = samples[1:, 4] == 0
    assert np.abs(np.diff(samples[:, 2]))[rotations].max() <= math.radians(1) + 1e-9
    assert math.isclose(
        doc["cost"], synthesis.shortest(START, GOAL, (0, 0), math.radians(30), 2.3).cost
    )


def test_cli_asymmetric_fov_and_range(vigil):
    out = vigil(
        "synth",
        "--start=-3,0,0",
        "--goal",
        "0,2,-90",
        "--landmark",
        "0,0",
        "--fov=-20,35",
        "--q",
        "1",
        "--range",
        "0.1,5",
        "--json",
    )
    assert out.returncode == 0, out.stderr
    rows = np.array(json.loads(out.stdout)["samples"])
    assert (
        rows[:, 3].min() >= math.radians(-20) - 1e-9 and rows[:, 3].max() <= math.radians(35) + 1e-9
    )


def test_cli_text_output_is_readable(vigil):
    out = vigil(
        "synth",
        "--start",
        "3,0,180",
        "--goal",
        "0,2,-90",
        "--landmark",
        "0,0",
        "--fov",
        "30",
        "--q",
        "2.3",
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("word:    R S+ R S- L R\ncost:    ")
    assert "optimal: yes" in out.stdout


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ["--start", "3,0", "--goal", "0,2,-90"],
            "--start: expected 3 comma-separated numbers, got 2",
        ),
        (
            ["--start", "3,0,x", "--goal", "0,2,-90"],
            "--start: expected 3 comma-separated numbers, got '3,0,x'",
        ),
        (
            ["--start", "3,0,0", "--goal", "0,2,-90"],
            "start.theta: at this heading the landmark's bearing is 180",
        ),
        (
            ["--start", "3,0,180", "--goal", "0,2,-90", "--range", "0.1"],
            "--range: expected 2 comma-separated",
        ),
        (
            ["--start", "3,0,180", "--goal", "0,2,-90", "--range", "0.1,2.5"],
            "start: its distance 3 m to the landmark is outside",
        ),
    ],
)
def test_cli_bad_arguments_exit_2_with_a_clear_message(vigil, args, message):
    out = vigil("synth", *args, "--landmark", "0,0", "--fov", "30", "--q", "2")
    assert out.returncode == 2
    assert out.stderr.startswith(f"vigil synth: error: {message}"), out.stderr


def test_cli_q_below_one_is_refused(vigil):
    out = vigil(
        "synth",
        "--start",
        "3,0,180",
        "--goal",
        "0,2,-90",
        "--landmark",
        "0,0",
        "--fov",
        "30",
        "--q",
        "0.5",
    )
    assert out.returncode == 2 and "q: the backward penalty must be at least 1" in out.stderr


def test_figure_commands_write_png_and_svg(vigil, tmp_path):
    out = vigil(
        "figure",
        "synthesis-regions",
        "--fov=-20,35",
        "--q",
        "2.3",
        "--resolution",
        "60",
        "-o",
        str(tmp_path / "r"),
    )
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "r.png").stat().st_size > 1000 and (tmp_path / "r.svg").stat().st_size > 1000
    out = vigil("figure", "q-effect", "-o", str(tmp_path / "q.png"))
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "q.png").exists() and not (tmp_path / "q.svg").exists()


def test_footprints_come_from_the_planner_and_follow_the_path():
    # the one footprint generator (vigil-planner) through the extension: double support at both
    # ends, alternating feet, steps within step_length, every footprint beside the path
    path = synthesis.shortest(START, GOAL, (0, 0), math.radians(30), q=2.3)
    feet = path.footprints(0.2, 0.19)
    assert feet[0][0] != feet[1][0] and feet[-1][0] != feet[-2][0]
    (_, x0, y0, _), (_, x1, y1, _) = feet[0], feet[1]
    assert math.hypot(x1 - x0, y1 - y0) == pytest.approx(0.19, abs=1e-9)
    assert math.hypot(0.5 * (x0 + x1) - START[0], 0.5 * (y0 + y1) - START[1]) < 1e-9
    samples = path.sample(0.005, math.radians(1))
    for foot, x, y, theta in feet:
        side = 1 if foot == "left" else -1
        cx, cy = x + side * 0.095 * math.sin(theta), y - side * 0.095 * math.cos(theta)
        assert np.hypot(samples[:, 0] - cx, samples[:, 1] - cy).min() < 0.01
    for a, b in itertools.pairwise(feet):
        assert math.hypot(b[1] - a[1], b[2] - a[2]) < 0.2 + 0.19 + 1e-9
    with pytest.raises(ValueError, match="step_length"):
        path.footprints(-1.0, 0.19)


def test_synth_json_carries_the_footprints(vigil):
    out = vigil(
        "synth", "--start", "3,0,180", "--goal", "0,2,-90", "--landmark", "0,0", "--fov", "30",
        "--q", "2.3", "--json", "--step-length", "0.15",
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    feet = json.loads(out.stdout)["footprints"]
    assert len(feet) > 4 and {f["foot"] for f in feet} == {"left", "right"}
    assert set(feet[0]) == {"foot", "x", "y", "theta"}
