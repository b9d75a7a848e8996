"""vigil's camera models against OpenCV's own projection and undistortion, live."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from vigil._core import camera, sequence

REPO = Path(__file__).resolve().parent.parent
K = np.array([[610.0, 0.0, 322.5], [0.0, 605.0, 238.25], [0.0, 0.0, 1.0]])
DIST = np.array([-0.31, 0.12, 7e-4, -1.2e-3, -0.02])


@pytest.fixture
def points():
    rng = np.random.default_rng(7)
    z = rng.uniform(0.3, 5.0, 300)
    return np.stack([rng.uniform(-0.5, 0.5, 300) * z, rng.uniform(-0.4, 0.4, 300) * z, z], axis=1)


def test_projection_matches_cv2_project_points(points):
    cam = camera.Camera.from_opencv(610.0, 605.0, 322.5, 238.25, list(DIST))
    ours = np.array([cam.project(list(p)) for p in points])
    theirs, _ = cv2.projectPoints(points, np.zeros(3), np.zeros(3), K, DIST)
    assert np.abs(ours - theirs.reshape(-1, 2)).max() < 1e-9


def test_unprojection_matches_cv2_undistort_points_iterated_to_convergence(points):
    cam = camera.Camera.from_opencv(610.0, 605.0, 322.5, 238.25, list(DIST))
    uv, _ = cv2.projectPoints(points, np.zeros(3), np.zeros(3), K, DIST)
    criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 200, 1e-14)
    theirs = cv2.undistortPoints(uv, K, DIST, criteria=criteria).reshape(-1, 2)
    ours = np.array([cam.unproject(list(p))[:2] for p in uv.reshape(-1, 2)])
    truth = points[:, :2] / points[:, 2:]
    assert np.abs(ours - truth).max() < 1e-12
    assert np.abs(ours - theirs).max() < 1e-8


def test_arrays_of_points_project_and_unproject_in_one_call(points):
    cam = camera.Camera.from_opencv(610.0, 605.0, 322.5, 238.25, list(DIST))
    uv = cam.project(points)
    assert uv.shape == (len(points), 2)
    theirs, _ = cv2.projectPoints(points, np.zeros(3), np.zeros(3), K, DIST)
    assert np.abs(uv - theirs.reshape(-1, 2)).max() < 1e-9
    rays = cam.unproject(uv)
    assert rays.shape == (len(points), 3) and np.all(rays[:, 2] == 1.0)
    assert np.abs(rays[:, :2] - points[:, :2] / points[:, 2:]).max() < 1e-12
    # A strided (non-contiguous) view gives the same as its copy.
    assert np.array_equal(cam.project(points[::2]), uv[::2])


def test_bad_points_raise_value_error_naming_the_problem(points):
    cam = camera.Camera.from_visp(600.0, 600.0, 319.5, 239.5)
    with pytest.raises(ValueError, match=r"expected shape \(N, 3\)"):
        cam.project(points[:, :2])
    behind = points.copy()
    behind[4, 2] = -1.0
    with pytest.raises(ValueError, match=r"points\[4\].*in front of the camera"):
        cam.project(behind)
    with pytest.raises(ValueError, match=r"pixels\[0\]: non-finite"):
        cam.unproject([[np.nan, 1.0]])
    with pytest.raises(ValueError, match="not an array of numbers"):
        cam.project([["a", "b", "c"]])


def test_fovy_intrinsics_follow_the_pixel_centre_convention():
    cam = camera.Camera.from_fovy(320, 240, np.radians(60.0))
    d = cam.to_dict()
    assert (d["u0"], d["v0"], cam.size) == (159.5, 119.5, (320, 240))
    assert abs(d["px"] - 120 / np.tan(np.radians(30))) < 1e-12
    # The top edge of the field of view is the top edge of the image, half a pixel above
    # the first row's centre.
    top = cam.project([0.0, -np.tan(np.radians(30)), 1.0])
    assert abs(top[1] + 0.5) < 1e-12
    with pytest.raises(ValueError, match="fovy"):
        camera.Camera.from_fovy(320, 240, 4.0)


def test_camera_files_load_by_extension():
    yml = camera.Camera.load(REPO / "tests/data/cameras/opencv_calib.yml").to_dict()
    assert (yml["width"], yml["px"], yml["distortion"]["k1"]) == (640, 520.0, -0.28)
    xml = camera.Camera.load(REPO / "tests/data/cameras/visp_camera.xml", name="head")
    assert xml.to_dict()["px"] == 207.85
    with pytest.raises(ValueError, match="cannot read"):
        camera.Camera.load(REPO / "tests/data/cameras/missing.xml")


def test_castle_simu_sequence_exposes_its_ground_truth():
    seq = sequence.visp_castle_simu()
    assert len(seq["frames"]) == 40
    assert seq["frames"][0]["ground_truth"][3] == [0.0, 0.0, 0.0, 1.0]
    assert seq["camera"].to_dict()["px"] == 700.0
