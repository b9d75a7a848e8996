"""``vigil.stepper.WalkStepper``: the walk one tick at a time is the batch walk (``track``) to the
bit; with an (unfed) gaze slot it walks within tolerance; fed from the servo's features (projected here with
NumPy from the camera pose), the visual task drives the image error down without disturbing the
feet; bad input is a ValueError."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vigil import data, robot, servo
from vigil.stepper import WalkStepper

MODEL_JSON = robot.json_path(data.robot_mjcf())


def straight_walk(steps: int, length: float = 0.15) -> list[tuple[str, float, float, float]]:
    prints = [("left", 0.0, 0.095, 0.0), ("right", 0.0, -0.095, 0.0)]
    for i in range(steps):
        foot = "left" if i % 2 == 0 else "right"
        prints.append((foot, length * (i + 1), 0.095 if foot == "left" else -0.095, 0.0))
    return prints


def run(walker: WalkStepper) -> np.ndarray:
    q = [walker.q]
    while not walker.done:
        walker.step()
        q.append(walker.q)
    return np.array(q)


def test_stepping_is_the_batch_walk_to_the_bit():
    from vigil._core import walk as core

    prints = straight_walk(3)
    batch = core.track(prints, str(MODEL_JSON)).arrays()
    walker = WalkStepper(prints)
    assert len(walker) == len(batch["t"])
    assert walker.dt == pytest.approx(0.005)
    assert not walker.has_gaze
    np.testing.assert_array_equal(walker.zmp, batch["zmp"][0])
    q = run(walker)
    np.testing.assert_array_equal(q, batch["q"])
    np.testing.assert_array_equal(walker.com, batch["com_achieved"][-1])
    assert walker.t == batch["t"][-1]
    with pytest.raises(ValueError, match="done"):
        walker.step()


def test_an_unfed_gaze_slot_walks_within_tolerance():
    walker = WalkStepper(straight_walk(3), gaze_camera="head_camera")
    assert walker.has_gaze
    worst = 0.0
    while not walker.done:
        tick = walker.step()
        worst = max(worst, tick["foot_position_error"], tick["com_error"])
    assert worst < 1e-3


def project(pose: np.ndarray, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Normalised coordinates and depths of world ``points`` (N, 3) seen from the optical-frame
    pose ``pose`` (4×4, camera → world)."""
    c = (points - pose[:3, 3]) @ pose[:3, :3]
    return c[:, :2] / c[:, 2:], c[:, 2]


def test_the_fed_visual_task_servoes_while_the_feet_keep_to_the_pattern():
    prints = straight_walk(2)
    plain = WalkStepper(prints)
    walker = WalkStepper(prints, gaze_camera="head_camera", centering=False, gaze_gain=2.0)
    pose = walker.camera_pose()
    # A 0.2 m square 1.5 m ahead of the camera, wanted 0.03 to the right and 0.02 down in the image.
    square = np.array([[-0.1, -0.1, 1.5], [0.1, -0.1, 1.5], [0.1, 0.1, 1.5], [-0.1, 0.1, 1.5]])
    points = square @ pose[:3, :3].T + pose[:3, 3]
    s0, _ = project(pose, points)
    s_star = s0 + [0.03, 0.02]
    errors, worst_foot = [], 0.0
    for _ in range(200):  # 1 s of the standing start
        s, z = project(walker.camera_pose(), points)
        e = (s - s_star).ravel()
        errors.append(np.linalg.norm(e))
        walker.set_gaze(servo.interaction_matrix(s, z), e)
        tick = walker.step()
        plain.step()
        worst_foot = max(worst_foot, tick["foot_position_error"])
    rate = -np.polyfit(np.arange(len(errors)) * walker.dt, np.log(errors), 1)[0]
    print(f"visual error {errors[0]:.3e} → {errors[-1]:.3e} in 1 s, fitted rate {rate:.3f} /s")
    assert errors[-1] < 0.2 * errors[0]
    assert math.isclose(rate, 2.0, rel_tol=0.1), rate
    assert worst_foot < 1e-3
    assert not np.array_equal(walker.q, plain.q)
    # Without features the slot is inactive again: the next ticks follow the plain walk's rule.
    walker.clear_gaze()
    walker.step()


def test_bad_gaze_input_is_a_value_error():
    prints = straight_walk(2)
    walker = WalkStepper(prints, gaze_camera="head_camera")
    L = np.full((8, 6), 0.1)
    with pytest.raises(ValueError, match=r"L must have shape \(k, 6\)"):
        walker.set_gaze(np.zeros((8, 5)), np.zeros(8))
    with pytest.raises(ValueError, match=r"e must have shape \(8,\)"):
        walker.set_gaze(L, np.zeros(7))
    bad = L.copy()
    bad[2, 4] = np.nan
    with pytest.raises(ValueError, match=r"L\[2, 4\] is NaN"):
        walker.set_gaze(bad, np.zeros(8))
    with pytest.raises(ValueError, match=r"e\[1\] is inf"):
        walker.set_gaze(L, [0.0, np.inf, 0, 0, 0, 0, 0, 0])
    with pytest.raises(ValueError, match="at most 16×6"):
        walker.set_gaze(np.zeros((18, 6)), np.zeros(18))
    with pytest.raises(ValueError, match="at most 2×6"):
        walker.set_centering(np.zeros((3, 6)), np.zeros(3))
    with pytest.raises(ValueError, match="not an array of numbers"):
        walker.set_gaze([["x"] * 6], [0.0])
    with pytest.raises(ValueError, match="no gaze slot"):
        WalkStepper(prints).set_gaze(L, np.zeros(8))
    with pytest.raises(ValueError, match="camera"):
        WalkStepper(prints, gaze_camera="no_such_camera")
    with pytest.raises(ValueError, match="footprint 2"):
        WalkStepper([*prints[:2], ("middle", 0.1, 0.0, 0.0)])
