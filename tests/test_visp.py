"""The ViSP bridge from Python (``vigil._core.visp``) on Debian's ``visp-images-data``."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from vigil._core import vision

visp = pytest.importorskip("vigil._core.visp")

DATA = Path("/usr/share/visp-images-data/ViSP-images")
MBT = DATA / "mbt"
BENCH = DATA / "AprilTag" / "benchmark" / "640x480"


def frame(index: int) -> np.ndarray:
    image = cv2.imread(str(MBT / "cube" / f"image{index:04d}.pgm"), cv2.IMREAD_GRAYSCALE)
    assert image is not None
    return image


def cube_tracker(klt: bool = True):
    return visp.ModelTracker(str(MBT / "cube.xml"), str(MBT / "cube.cao"), klt=klt)


def test_ten_cube_frames_are_tracked_without_loss():
    tracker = cube_tracker()
    tracker.init_from_pose_file(str(MBT / "cube.0.pos"))
    results = [tracker.track(frame(k)) for k in range(10)]
    errors = [r["projection_error"] for r in results]
    print(f"projection error mean {np.mean(errors):.2f}°, max {np.max(errors):.2f}°")
    assert not any(r["lost"] for r in results)
    assert max(errors) < tracker.lost_threshold
    c_m_o = results[-1]["cMo"]
    assert c_m_o.shape == (4, 4)
    np.testing.assert_allclose(c_m_o[3], [0, 0, 0, 1])
    # the cube starts about half a metre in front of the camera (cube.0.pos: tz = 0.507 m)
    assert 0.45 < c_m_o[2, 3] < 0.6


def test_init_from_a_pose_matrix_tracks_like_the_pose_file():
    by_file = cube_tracker()
    by_file.init_from_pose_file(str(MBT / "cube.0.pos"), frame(0))
    c_m_o = by_file.pose()
    by_matrix = cube_tracker()
    by_matrix.init_from_pose(c_m_o)
    for k in range(3):
        a, b = by_file.track(frame(k)), by_matrix.track(frame(k))
        np.testing.assert_allclose(a["cMo"], b["cMo"], atol=1e-12)


def test_a_wrong_initial_pose_is_reported_lost():
    tracker = cube_tracker()
    tracker.init_from_pose_file(str(MBT / "cube.0.pos"), frame(0))
    wrong = tracker.pose()
    wrong[0, 3] += 0.05
    tracker.init_from_pose(wrong)
    result = tracker.track(frame(0))
    assert result["lost"], result


def test_init_from_points_recovers_the_pose_that_projects_them():
    reference = cube_tracker(klt=False)
    reference.init_from_pose_file(str(MBT / "cube.0.pos"), frame(0))
    c_m_o = reference.pose()
    cam = reference.intrinsics()
    corners = np.array(
        [
            [x, y, z]
            for z in (0.0, 0.084)
            for x, y in ((0, 0), (-0.084, 0), (-0.084, 0.084), (0, 0.084))
        ]
    )
    in_camera = corners @ c_m_o[:3, :3].T + c_m_o[:3, 3]
    pixels = np.stack(
        [
            cam["u0"] + cam["px"] * in_camera[:, 0] / in_camera[:, 2],
            cam["v0"] + cam["py"] * in_camera[:, 1] / in_camera[:, 2],
        ],
        axis=1,
    )
    tracker = cube_tracker(klt=False)
    tracker.init_from_points(pixels, corners, frame(0))
    np.testing.assert_allclose(tracker.pose(), c_m_o, atol=1e-6)


def test_a_non_contiguous_image_is_tracked_like_a_contiguous_one():
    image = frame(0)
    padded = np.zeros((480, 700), dtype=np.uint8)
    padded[:, :640] = image
    a, b = cube_tracker(), cube_tracker()
    for tracker in (a, b):
        tracker.init_from_pose_file(str(MBT / "cube.0.pos"))
    np.testing.assert_array_equal(a.track(image)["cMo"], b.track(padded[:, :640])["cMo"])


def test_missing_files_and_bad_arguments_raise_clear_errors(tmp_path):
    with pytest.raises(OSError, match="no-such.cao"):
        visp.ModelTracker(str(MBT / "cube.xml"), str(MBT / "no-such.cao"))
    bad = tmp_path / "bad.cao"
    bad.write_text("V1\n8\nnot a model\n")
    with pytest.raises(ValueError, match="CAD model"):
        visp.ModelTracker(str(MBT / "cube.xml"), str(bad))
    tracker = cube_tracker()
    with pytest.raises(ValueError, match="4x4"):
        tracker.init_from_pose(np.eye(3))
    with pytest.raises(RuntimeError, match="not initialised"):
        tracker.track(frame(0))
    with pytest.raises(ValueError, match="family"):
        visp.detect_apriltags_visp(frame(0), family="tag99h1")


def test_visp_apriltags_are_found_at_the_benchmark_corners():
    image = cv2.imread(str(BENCH / "tag36_11_640x480.png"), cv2.IMREAD_GRAYSCALE)
    lines = [
        ln.split() for ln in (BENCH / "corners_tag36_11.txt").read_text().splitlines() if ln.strip()
    ]
    # libapriltag's pixel convention in the file; ViSP's corners come back in vigil's
    shift = vision.LIBAPRILTAG_TO_PIXEL_CENTRE
    truth = {
        int(lines[k][0]): np.array(lines[k + 1 : k + 5], dtype=float) + shift
        for k in range(0, len(lines), 5)
    }
    found = {d["id"]: d["corners"] for d in visp.detect_apriltags_visp(image, "tag36h11", 1.0)}
    assert sorted(found) == sorted(truth)
    for tag_id, corners in truth.items():
        np.testing.assert_allclose(found[tag_id], corners, atol=0.01)


def test_visp_prints_nothing_while_loading_tracking_and_losing(capfd):
    tracker = cube_tracker()
    tracker.init_from_pose_file(str(MBT / "cube.0.pos"))
    tracker.track(frame(0))
    blank = tracker.track(np.zeros((480, 640), dtype=np.uint8))
    assert blank["lost"] and "Not enough" in blank["failure"]
    tracker.track(frame(1))
    visp.detect_apriltags_visp(frame(0))
    out, err = capfd.readouterr()
    assert (out, err) == ("", "")


def point_interaction(x: float, y: float, z: float) -> np.ndarray:
    return np.array(
        [
            [-1 / z, 0, x / z, x * y, -(1 + x * x), y],
            [0, -1 / z, y / z, 1 + y * y, -x * y, -x],
        ]
    )


def test_servo_control_law_is_the_ibvs_law_with_the_mean_interaction_matrix():
    current = np.array(
        [[-0.12, -0.08, 0.9], [0.15, -0.11, 1.1], [0.13, 0.14, 1.0], [-0.1, 0.12, 0.8]]
    )
    desired = np.array([[-0.1, -0.1, 0.5], [0.1, -0.1, 0.5], [0.1, 0.1, 0.5], [-0.1, 0.1, 0.5]])
    step = visp.servo_control_law(current, desired, interaction="mean", gain=0.7)
    L = np.vstack(
        [
            (point_interaction(*s) + point_interaction(*d)) / 2
            for s, d in zip(current, desired, strict=True)
        ]
    )
    e = (current[:, :2] - desired[:, :2]).ravel()
    np.testing.assert_allclose(step["interaction"], L, atol=1e-12)
    np.testing.assert_allclose(step["error"], e, atol=1e-15)
    np.testing.assert_allclose(step["velocity"], -0.7 * np.linalg.pinv(L) @ e, atol=1e-9)
    with pytest.raises(ValueError, match="interaction"):
        visp.servo_control_law(current, desired, interaction="median")


def test_the_lost_threshold_decides_the_verdict():
    tracker = cube_tracker()
    assert tracker.lost_threshold == visp.DEFAULT_LOST_THRESHOLD_DEG
    tracker.init_from_pose_file(str(MBT / "cube.0.pos"))
    result = tracker.track(frame(0))
    assert not result["lost"]
    tracker.lost_threshold = result["projection_error"] / 2
    assert tracker.track(frame(1))["lost"]
    with pytest.raises(ValueError, match="lost threshold"):
        tracker.lost_threshold = 120.0


def test_building_a_model_tracker_keeps_the_process_locale():
    """ViSP's XML parser sets LC_ALL to "C" and leaves it so; the binding puts it back (it
    turned Python's default text encoding into ASCII for the rest of the process)."""
    import locale

    saved = locale.setlocale(locale.LC_ALL)
    try:
        locale.setlocale(locale.LC_ALL, "C.UTF-8")
        visp.ModelTracker(str(MBT / "cube.xml"), str(MBT / "cube.cao"))
        assert locale.setlocale(locale.LC_ALL) == "C.UTF-8"
        assert locale.getpreferredencoding(False).lower().replace("-", "") == "utf8"
    finally:
        locale.setlocale(locale.LC_ALL, saved)
