"""End to end with a model-based landmark (``datasets/scenes/model_landmark.toml``: a closet
tracked by ViSP's model-based tracker in the rendered head-camera frames): the walk reaches the
goal within 5 cm and 5°, there is a guiding landmark at every tick, the closet is tracked (not
lost) in at least 99 % of the frames where the ground truth says it is visible, the visual error
stays bounded, the multibody ZMP stays inside the support polygon and no joint limit is crossed.
The ground truth is only recorded: perturbing it changes nothing the robot does."""

from __future__ import annotations

import json
import locale

import numpy as np
import pytest

SCENE = "datasets/scenes/model_landmark.toml"
# The centroid of the closet's front face, from the optical axis, in normalised image
# coordinates (0.01 ≈ 2 px at 320×240). The closet guides from the first frame, where the
# start pose already has it near the image centre: the whole run stays within IMAGE_BOUND;
# 3 s after each (re-)acquisition within SETTLED_BOUND (measured: 6.6e-3 on the whole walk,
# 4.4e-3 after the switch of tests/data/simulate/tag_then_closet.toml; 0.161 at the first frame;
# the tracked corners: see CORNER_BOUND_PX; 5.1 px after the switch's transient, below).
IMAGE_BOUND = 0.3
SETTLE = 3.0
SETTLED_BOUND = 0.02
# The tracked front face's corners against the projected ground truth (pixels; recorded only).
# Between about 19 and 26 s the model tracker drifts off the face by 5-6.5 px for seconds
# (not one frame), then recovers or loses the closet: measured 6.51 px (23-25 s, median
# 4.04 px, one frame lost) with hrp2c's welded sole plates, 5.38 px (20 s, then three frames
# lost at 20.5 s) without them, 4.37 px with the camera at 33.3 Hz. The bound is above that
# spread; a tracker off the face is tens of pixels away.
CORNER_BOUND_PX = 7.0
# After the switch of tag_then_closet.toml the closet enters the image moving. The transient
# was measured on two builds whose stack solves differ only by rounding (2026-12-18: the gaze
# levels solved over all joint velocities, and in the camera's velocity space):
# - in its first 0.25 s the corner error stays at 5-6 px over about eight frames, up to
#   6.24 / 6.07 px;
# - after it the worst is 5.14 / 5.11 px;
# - the median over the whole run is 2.76 / 2.66 px.
# Which of those first frames peaks, and by how much, moves with rounding, so the transient is
# bounded as a window, not as one frame.
SWITCH_TRANSIENT = 0.25


@pytest.fixture(scope="module")
def run(tmp_path_factory, simulate):
    out = tmp_path_factory.mktemp("model") / "run"
    simulate(SCENE, out, timeout=900)
    return out


def test_the_closed_loop_on_a_model_landmark(run):
    m = json.loads((run / "metrics.json").read_text())
    print(f"\n{json.dumps({k: m[k] for k in ('goal', 'visual_error', 'model_tracking')})}")
    assert m["goal"]["position_error"] <= 0.05, m["goal"]
    assert m["goal"]["heading_error_deg"] <= 5.0, m["goal"]
    assert m["frames_visible"] >= 0.9 * m["frames"], "the closet is mostly visible"
    assert m["detection_ratio"] >= 0.99, (m["frames_detected_of_visible"], m["frames_visible"])
    assert m["visual_error"]["max"] <= IMAGE_BOUND, m["visual_error"]
    assert m["zmp_margin"]["multibody_min"] > 0.0, m["zmp_margin"]
    assert m["joint_limit_clearance_min"] > 0.0
    tr = np.load(run / "trajectory.npz")
    assert np.all(tr["guiding"] == 0), "the closet guides at every tick"
    closet = m["model_tracking"]["closet"]
    assert closet["initialisations"]["start"] == 1, "initialised once, at the start pose"
    assert closet["tracked_of_visible"] >= 0.99 * closet["visible"]
    assert closet["corner_error_px"]["max"] <= CORNER_BOUND_PX, closet["corner_error_px"]


def test_the_visual_error_settles(run, settled):
    frames = json.loads((run / "frames.json").read_text())["frames"]
    after = settled(frames, SETTLE)
    assert len(after) > 0.5 * len(frames)
    assert max(after) <= SETTLED_BOUND, max(after)


def test_frames_record_the_model_trackers_state(run):
    doc = json.loads((run / "frames.json").read_text())
    frames = doc["frames"]
    assert all(f["model"] is not None for f in frames)
    for f in frames:
        rec = f["model"]
        assert set(rec) >= {"cMo", "lost", "projection_error", "initialised"}
        assert rec["lost"] == (not f["detected"])
        if not rec["lost"]:
            c_m_o = np.asarray(rec["cMo"])
            assert c_m_o.shape == (4, 4) and c_m_o[2, 3] > 0
            assert f["detections"][0]["model"] == "closet"
            assert len(f["detections"][0]["corners"]) == 4
            assert f["tracker_state"] in ("tracking", "reacquired")
        else:
            assert f["tracker_state"] == "lost" and f["detections"] == []
    assert frames[0]["model"]["initialised"] == "start"
    assert (run / "tracker.xml").exists() and (run / "closet.cao").exists()


def test_the_ground_truth_does_not_leak_into_the_loop(tmp_path, monkeypatch):
    """Two short runs, the second with every ground-truth record shifted (camera pose, corners,
    landmark poses): the robot's configurations are the same to the last bit."""
    from vigil import simulate, world

    # inline: the patched ground truth must reach the recorder, which then runs in this process
    opt = simulate.Options(seconds=1.5, videos=False, rerun=False, quiet=True, record_inline=True)
    encoding = locale.getpreferredencoding(False)
    simulate.run(SCENE, tmp_path / "a", opt)
    # ViSP's XML parser sets the C locale to "C"; vigil.sight puts it back
    assert locale.getpreferredencoding(False) == encoding
    true_truth = world.World.truth

    def shifted(self, frame, data, camera_body=-1):
        out = true_truth(self, frame, data, camera_body)
        out["camera_pose"] = (np.asarray(out["camera_pose"]) + 0.5).tolist()
        for lm in out["landmarks"]:
            lm["pose"] = (np.asarray(lm["pose"]) - 0.3).tolist()
            for face in lm["faces"]:
                face["corners"] = (np.asarray(face["corners"]) + 40.0).tolist()
        return out

    monkeypatch.setattr(world.World, "truth", shifted)
    simulate.run(SCENE, tmp_path / "b", opt)
    a, b = np.load(tmp_path / "a/trajectory.npz"), np.load(tmp_path / "b/trajectory.npz")
    assert np.array_equal(a["q"], b["q"])
    fa = json.loads((tmp_path / "a/frames.json").read_text())["frames"]
    fb = json.loads((tmp_path / "b/frames.json").read_text())["frames"]
    assert [f["error_norm"] for f in fa] == [f["error_norm"] for f in fb]
    assert fa[0]["truth"]["corners"] != fb[0]["truth"]["corners"]


def test_a_lost_model_is_reinitialised_at_the_predicted_pose(tmp_path, simulate):
    """A panel crosses the line of sight from 3 to 4 s: the frames where ViSP loses the closet
    are servoed on the prediction, the next frame re-initialises the tracker at the predicted
    pose, and it is tracked again with no jump of the error."""
    m, frames = simulate(
        SCENE, tmp_path / "run", "--seconds", "8", "--occluder", "3,4", timeout=900
    )
    lost = [f for f in frames if not f["detected"]]
    assert len(lost) >= 5 and all(3.0 <= f["t"] <= 4.0 for f in lost), "the panel hides it"
    assert all(f["predicted"] for f in lost), "every lost frame is servoed on the prediction"
    # The ground truth agrees it is hidden, except just as the panel's edge leaves the closet:
    # the tracker may re-initialise while a sliver is still covered (the truth counts that as
    # hidden) and lose the moving edges in the next frame (the truth already sees it). Each
    # such frame comes at most 0.1 s after the truth's last hidden frame.
    hidden = [f["t"] for f in frames if not f["truth"]["visible"]]
    assert hidden, "the panel hides the closet"
    for f in lost:
        if f["truth"]["visible"]:
            assert 0.0 < f["t"] - max(h for h in hidden if h < f["t"]) <= 0.1, f["t"]
    closet = m["model_tracking"]["closet"]
    assert closet["initialisations"]["predicted"] == len(lost)
    after = [f for f in frames if f["model"]["initialised"] == "predicted" and f["detected"]]
    assert after and after[0]["tracker_state"] == "reacquired"
    assert m["detection_ratio"] >= 0.99
    p = m["prediction"]
    assert p["recoveries"] >= 1
    assert p["max_error_jump_at_recovery"] <= p["max_error_change_detected"]


def test_a_model_that_becomes_guiding_at_a_switch_starts_from_its_map_pose(tmp_path, simulate):
    """A tag guides first, the closet after the plan's switch: its tracker starts from the
    map pose seen from the kinematic camera pose, is lost while the closet is still outside the
    image (re-initialised at the prediction each frame) and tracked once it is in view."""
    m, frames = simulate("tests/data/simulate/tag_then_closet.toml", tmp_path / "run", timeout=900)
    assert m["goal"]["position_error"] <= 0.05 and m["goal"]["heading_error_deg"] <= 5.0
    assert m["plan"]["switches"] == 1
    guiding = [f["guiding"] for f in frames]
    k = guiding.index(1)
    assert set(guiding[:k]) == {0} and set(guiding[k:]) == {1}, "tag, then closet"
    assert all(f["model"] is None for f in frames[:k])
    assert frames[k]["model"]["initialised"] == "map"
    closet = m["model_tracking"]["closet"]
    assert closet["initialisations"] == {"start": 0, "map": 1, "predicted": closet["lost"]}
    assert closet["tracked_of_visible"] >= 0.99 * closet["visible"], closet
    # The head turns towards the closet's map-predicted centre at the switch, so the closet
    # enters the image moving and the tracker takes a few frames to settle on it: within
    # SWITCH_TRANSIENT of its first tracked frame the corners may be off by more than the usual
    # bound, within twice it; after that the usual bound holds.
    tracked = [
        (
            f["t"],
            float(
                np.max(
                    np.linalg.norm(
                        np.asarray(f["detections"][0]["corners"])
                        - np.asarray(f["truth"]["corners"]),
                        axis=1,
                    )
                )
            ),
        )
        for f in frames[k:]
        if f["truth"]["visible"] and f["detected"]
    ]
    assert max(c for _, c in tracked) == closet["corner_error_px"]["max"]
    start = tracked[0][0]
    transient = [c for t, c in tracked if t - start < SWITCH_TRANSIENT]
    settled = [c for t, c in tracked if t - start >= SWITCH_TRANSIENT]
    assert max(transient) <= 2 * CORNER_BOUND_PX, transient
    assert settled and max(settled) <= CORNER_BOUND_PX, max(settled)
    assert m["detection_ratio"] >= 0.99
    assert m["zmp_margin"]["multibody_min"] > 0.0 and m["joint_limit_clearance_min"] > 0.0
    # settled on the closet: 3 s after its first tracked frame the centroid is centred
    first = next(f["t"] for f in frames[k:] if f["detected"])
    late = [f["error_norm"] for f in frames[k:] if f["t"] - first > SETTLE]
    assert late and max(e for e in late if e is not None) <= SETTLED_BOUND


def test_vigil_track_on_the_written_sequence_repeats_the_loops_tracking(tmp_path, simulate, vigil):
    """``--frames`` writes what the loop saw; ``vigil track --model`` on it, initialised from the
    ``.pos`` the world wrote, finds the same poses as the loop's tracker, to the last bit."""
    m, frames = simulate(SCENE, tmp_path / "run", "--seconds", "2", "--frames", timeout=900)
    run = tmp_path / "run"
    res = vigil(
        "track",
        str(run / "sequence"),
        "--camera",
        str(run / "sequence/camera.xml"),
        "--model",
        str(run / "closet.cao"),
        "--init",
        str(run / "closet.pos"),
        "--tracker-settings",
        str(run / "tracker.xml"),
        "-o",
        str(tmp_path / "track.json"),
        "--quiet",
    )
    assert res.returncode == 0, res.stderr
    offline = json.loads((tmp_path / "track.json").read_text())["frames"]
    assert len(offline) == len(frames) == m["frames"]
    for a, b in zip(offline, frames, strict=True):
        assert a["model"]["lost"] == b["model"]["lost"]
        assert np.array_equal(np.asarray(a["model"]["cMo"]), np.asarray(b["model"]["cMo"]))
