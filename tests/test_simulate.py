"""``vigil simulate``: a short closed-loop run writes every output, the guiding landmark is
detected in the rendered frames where the ground truth says it is visible, with corners where
the simulated world projects them; bad runs write nothing."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    import subprocess
    import sys

    out = tmp_path_factory.mktemp("sim") / "run"
    res = subprocess.run(
        [sys.executable, "-m", "vigil", "simulate", "datasets/scenes/two_landmarks.toml"]
        + ["-o", str(out), "--seconds", "2", "--quiet"],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=900,
        check=False,
    )
    assert res.returncode == 0, res.stderr
    return out, res


def test_a_short_run_writes_every_output(short_run):
    out, res = short_run
    for name in (
        "world.xml",
        "robot.model.json",
        "plan.json",
        "plan.png",
        "trajectory.npz",
        "frames.json",
        "metrics.json",
        "camera.mp4",
        "outside.mp4",
        "plots.png",
        "run.rrd",
    ):
        assert (out / name).stat().st_size > 0, name
    assert "camera.mp4" in res.stdout
    assert not [p for p in out.parent.iterdir() if p.name.startswith(".")], "staging left behind"


def test_the_trajectory_is_in_the_simulated_worlds_qpos_order(short_run):
    import mujoco

    out, _ = short_run
    model = mujoco.MjModel.from_xml_path(str(out / "world.xml"))
    tr = np.load(out / "trajectory.npz")
    n = len(tr["t"])
    assert tr["q"].shape == (n, model.nq)
    assert tr["t"][-1] == pytest.approx(2.0, abs=0.01)
    assert tr["guiding"].shape == (n,) and set(np.unique(tr["guiding"])) <= {0, 1}
    assert tr["com"].shape == (n, 3) and tr["zmp_multibody"].shape == (n, 2)
    assert np.all(np.isfinite(tr["q"]))


def test_detections_match_the_ground_truth(short_run):
    out, _ = short_run
    doc = json.loads((out / "frames.json").read_text())
    frames = doc["frames"]
    assert len(frames) == pytest.approx(2.0 * 30, abs=2)
    visible = [f for f in frames if f["truth"]["visible"]]
    assert len(visible) >= 0.9 * len(frames)
    detected = [f for f in visible if f["detected"]]
    assert len(detected) >= 0.99 * len(visible)
    tag_ids = {0: 2, 1: 3}  # scene order → tag id (two_landmarks.toml)
    worst = 0.0
    for f in detected:
        det = next(d for d in f["detections"] if d["id"] == tag_ids[f["guiding"]])
        truth = np.asarray(f["truth"]["corners"], float)
        found = np.asarray(det["corners"], float)
        worst = max(worst, float(np.abs(found - truth).max()))
    assert worst <= 1.0, f"corner error {worst:.3f} px"
    m = json.loads((out / "metrics.json").read_text())
    assert m["frames_visible"] == len(visible)
    assert m["frames_detected_of_visible"] == len(detected)
    assert m["real_time_factor"] > 0 and set(m["time_per_stage"]) >= {"render", "detect", "sot"}
    assert m["zmp_margin"]["cart_table_min"] > 0


def test_the_camera_runs_on_its_own_clock(short_run):
    """2 s at 30 Hz: 61 frames stamped k / 30, each drawn from a tick at most one control
    period before its stamp; the metrics say the rate."""
    out, _ = short_run
    frames = json.loads((out / "frames.json").read_text())["frames"]
    assert len(frames) == 61
    assert [f["t"] for f in frames] == [k / 30.0 for k in range(61)]
    m = json.loads((out / "metrics.json").read_text())
    assert m["head_camera"]["frame_rate_hz"] == 30.0 and m["head_camera"]["frames"] == 61


def test_the_clock_stamps_k_over_hz_within_the_tick():
    from vigil.simulate import _Clock

    for hz, dt in ((30.0, 0.005), (40.0, 0.005), (200.0, 0.005), (7.0, 0.01)):
        clock = _Clock(hz, dt)
        stamps = []
        for tick in range(1001):
            t = tick * dt
            stamp = clock.due(t)
            if stamp is not None:
                assert t - 1e-12 <= stamp < t + dt, (hz, dt, tick, stamp)
                stamps.append(stamp)
        assert stamps == [k / hz for k in range(len(stamps))]
        assert len(stamps) == math.floor(1000 * dt * hz + 1e-9) + 1


def test_the_videos_hold_every_frame(short_run):
    """camera.mp4 has one frame per frames.json record at 30 fps; outside.mp4 one per 0.1 s of
    the run (stamps 0, 0.1, …, 2.0) at 10 fps."""
    from vigil.video import probe

    out, _ = short_run
    frames = json.loads((out / "frames.json").read_text())["frames"]
    cam = probe(out / "camera.mp4")
    assert cam["frames"] == len(frames) and cam["fps"] == pytest.approx(30.0)
    outside = probe(out / "outside.mp4")
    assert outside["frames"] == 21 and outside["fps"] == pytest.approx(10.0)
    assert (outside["width"], outside["height"]) == (480, 360)


def test_a_scene_without_a_path_exits_1_and_writes_nothing(vigil, tmp_path):
    text = (REPO / "datasets/scenes/obstacles.toml").read_text()
    heading = math.degrees(math.atan2(5.8 - 2.1, 4.0 - 3.5))
    start = next(line for line in text.splitlines() if line.startswith("start = "))
    scene = tmp_path / "hidden_start.toml"
    scene.write_text(text.replace(start, f"start = [3.5, 2.1, {heading}]"))
    out = tmp_path / "run"
    res = vigil("simulate", str(scene), "-o", str(out), "--quiet")
    assert res.returncode == 1, res.stderr
    assert "no path" in res.stderr and "occluded by obstacle[0]" in res.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["hidden_start.toml"]


def test_a_non_empty_output_folder_is_refused(vigil, tmp_path):
    (tmp_path / "keep.txt").write_text("mine")
    res = vigil("simulate", "datasets/scenes/two_landmarks.toml", "-o", str(tmp_path), "--quiet")
    assert res.returncode == 2
    assert "exists and is not empty" in res.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.txt"]


def test_an_occluder_crossing_the_view_is_bridged_by_prediction(vigil, tmp_path):
    out = tmp_path / "run"
    res = vigil(
        "simulate",
        "datasets/scenes/two_landmarks.toml",
        "-o",
        str(out),
        "--seconds",
        "6",
        "--occluder",
        "3,4",
        "--no-video",
        "--no-rerun",
        "--quiet",
    )
    assert res.returncode == 0, res.stderr
    m = json.loads((out / "metrics.json").read_text())
    frames = json.loads((out / "frames.json").read_text())["frames"]
    lost = [f for f in frames if 3.0 <= f["t"] <= 4.0 and not f["detected"]]
    assert len(lost) >= 5, "the panel hides the tag"
    assert all(f["predicted"] for f in lost), "every lost frame is servoed on the prediction"
    assert all(not f["truth"]["visible"] for f in lost), "the ground truth agrees it is hidden"
    p = m["prediction"]
    assert p["recoveries"] >= 1
    # re-detection does not jump: no larger than the error's own frame-to-frame change
    assert p["max_error_jump_at_recovery"] <= p["max_error_change_detected"]
    assert m["detection_ratio"] >= 0.99
    assert all(f["detected"] for f in frames if f["t"] > 4.2)
