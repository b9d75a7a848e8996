"""``vigil._core.vision``: AprilTag detection and image loading from Python, checked against
the ground truth of ViSP's AprilTag benchmark (Debian ``visp-images-data``)."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from vigil._core import vision

BENCH = Path("/usr/share/visp-images-data/ViSP-images/AprilTag/benchmark/640x480")
TAG36_11 = BENCH / "tag36_11_640x480.png"


def ground_truth(path: Path) -> dict[int, np.ndarray]:
    """``corners_*.txt``: an id line, then four ``u v`` lines in libapriltag's corner order and
    pixel convention, converted to vigil's."""
    rows = [line.split() for line in path.read_text().splitlines() if line.strip()]
    shift = vision.LIBAPRILTAG_TO_PIXEL_CENTRE
    return {
        int(rows[k][0]): np.array(rows[k + 1 : k + 5], dtype=float) + shift
        for k in range(0, len(rows), 5)
    }


@pytest.fixture(scope="module")
def benchmark_image() -> np.ndarray:
    return vision.load_gray(str(TAG36_11))


def test_load_gray_gives_a_height_by_width_uint8_array(benchmark_image):
    assert benchmark_image.shape == (480, 640)
    assert benchmark_image.dtype == np.uint8
    assert benchmark_image.flags["C_CONTIGUOUS"]


def test_detected_corners_match_the_ground_truth_in_order(benchmark_image):
    truth = ground_truth(BENCH / "corners_tag36_11.txt")
    found = vision.detect_apriltags(benchmark_image)
    assert [d["id"] for d in found] == sorted(truth)
    errors = [np.linalg.norm(np.asarray(d["corners"]) - truth[d["id"]], axis=1) for d in found]
    assert float(np.mean(errors)) < 0.01
    for d in found:
        assert d["family"] == "tag36h11"
        assert d["hamming"] == 0
        assert d["decision_margin"] > 50
        assert np.allclose(d["center"], np.asarray(d["homography"])[:2, 2])


def test_every_benchmark_family_is_found_from_python():
    names = {
        "tag16_05": "tag16h5",
        "tag21_07": "tagCircle21h7",
        "tag25_09": "tag25h9",
        "tag41_12": "tagStandard41h12",
        "tag48_12": "tagCustom48h12",
    }
    for stem, family in names.items():
        image = vision.load_gray(str(BENCH / f"{stem}_640x480.png"))
        found = vision.detect_apriltags(image, family=stem)
        assert [d["id"] for d in found] == [0, 1, 2, 3, 4], stem
        assert {d["family"] for d in found} == {family}


def test_detection_does_not_copy_or_modify_the_array(benchmark_image):
    before = benchmark_image.copy()
    vision.detect_apriltags(benchmark_image, sigma=0.8)
    assert np.array_equal(benchmark_image, before)


def test_options_change_the_result_as_libapriltag_documents(benchmark_image):
    full = vision.detect_apriltags(benchmark_image, decimate=1.0)
    half = vision.detect_apriltags(benchmark_image, decimate=2.0, threads=2)
    assert [d["id"] for d in half] == [d["id"] for d in full]
    shift = np.abs(np.asarray(half[0]["corners"]) - np.asarray(full[0]["corners"])).max()
    assert 0 < shift < 0.5


@pytest.mark.parametrize(
    ("array", "error", "message"),
    [
        (np.zeros((48, 64), dtype=np.float32), ValueError, "dtype must be uint8, got float32"),
        (np.zeros((48, 64, 3), dtype=np.uint8), ValueError, "must be 2-D (height, width)"),
        (np.zeros((64, 48), dtype=np.uint8).T, ValueError, "must be C-contiguous"),
        ([[0, 1], [2, 3]], TypeError, "expected a numpy.ndarray of dtype uint8, got list"),
    ],
)
def test_wrong_arrays_are_rejected_with_a_clear_message(array, error, message):
    with pytest.raises(error, match=re.escape("image: " + message)):
        vision.detect_apriltags(array)


def test_wrong_family_and_options_are_value_errors(benchmark_image):
    with pytest.raises(ValueError, match='unknown AprilTag family "tag99h1"'):
        vision.detect_apriltags(benchmark_image, family="tag99h1")
    with pytest.raises(ValueError, match="option decimate = 0.5"):
        vision.detect_apriltags(benchmark_image, decimate=0.5)


def test_rendered_tag_reads_back_from_python():
    grid = vision.family_grid("tag36h11")
    tag = vision.tag_image("tag36h11", 42)
    assert tag.shape == (grid["total_width"], grid["total_width"])
    scale, pad = 12, 24
    image = np.pad(np.kron(tag, np.ones((scale, scale), dtype=np.uint8)), pad, constant_values=255)
    found = vision.detect_apriltags(np.ascontiguousarray(image), refine_edges=False)
    assert [d["id"] for d in found] == [42]
    # An edge e pixels from the image's border is at e − 0.5 in the pixel-centre convention.
    near = pad + grid["border_start"] * scale - 0.5
    far = near + grid["width_at_border"] * scale
    expected = [[near, far], [far, far], [far, near], [near, near]]
    assert np.abs(np.asarray(found[0]["corners"]) - expected).max() < 0.02


def test_families_lists_all_nine():
    assert vision.families() == [
        "tag16h5",
        "tag25h9",
        "tag36h10",
        "tag36h11",
        "tagCircle21h7",
        "tagCircle49h12",
        "tagCustom48h12",
        "tagStandard41h12",
        "tagStandard52h13",
    ]


def test_load_gray_errors_name_the_file_and_reason(tmp_path):
    missing = tmp_path / "missing.png"
    with pytest.raises(FileNotFoundError, match=re.escape(f"image file {missing}: no such file")):
        vision.load_gray(str(missing))
    empty = tmp_path / "empty.pgm"
    empty.write_bytes(b"")
    with pytest.raises(ValueError, match=re.escape(f"image file {empty}: empty file")):
        vision.load_gray(str(empty))
    truncated = tmp_path / "truncated.png"
    truncated.write_bytes(TAG36_11.read_bytes()[:200])
    with pytest.raises(ValueError, match=re.escape(f"image file {truncated}: cannot decode")):
        vision.load_gray(str(truncated))
    zero = tmp_path / "zero.pgm"
    zero.write_bytes(b"P5\n0 4\n255\n")
    with pytest.raises(ValueError, match=re.escape(f"image file {zero}: zero-size image")):
        vision.load_gray(str(zero))
    with pytest.raises(OSError, match=re.escape(f"image file {tmp_path}: cannot read")):
        vision.load_gray(str(tmp_path))


def test_tag_pose_matches_visps_ground_truth(benchmark_image):
    """ids 0–2 are 0.2 m tag36h11 squares, ids 3–4 0.1 m; camera 700, 700, 320, 240 in
    libapriltag's pixel convention (ViSP's computation), 319.5, 239.5 in vigil's."""
    u0, v0 = 320.0 + vision.LIBAPRILTAG_TO_PIXEL_CENTRE, 240.0 + vision.LIBAPRILTAG_TO_PIXEL_CENTRE
    for d in vision.detect_apriltags(benchmark_image):
        size = 0.2 if d["id"] < 3 else 0.1
        best, other = vision.estimate_tag_pose(d["corners"], size, 700.0, 700.0, u0, v0)
        truth = np.loadtxt(BENCH / f"cMo_{d['id']}.txt")
        c_m_o = np.asarray(best["cMo"])
        assert np.allclose(c_m_o[3], [0, 0, 0, 1])
        assert np.linalg.norm(c_m_o[:3, 3] - truth[:3, 3]) < 0.025
        rotation_error = np.arccos(
            np.clip((np.trace(c_m_o[:3, :3].T @ truth[:3, :3]) - 1) / 2, -1, 1)
        )
        assert rotation_error < 0.02
        assert best["error"] < 0.2 < other["error"]


def test_tag_pose_rejects_a_bad_size():
    corners = [[100.0, 100.0], [200.0, 100.0], [200.0, 200.0], [100.0, 200.0]]
    with pytest.raises(ValueError, match="tag size -1 m must be a positive finite number"):
        vision.estimate_tag_pose(corners, -1.0, 700.0, 700.0, 320.0, 240.0)


def test_both_pose_solutions_match_opencvs_ippe_refined_by_lm():
    """An independent oracle: OpenCV's IPPE_SQUARE (whose object points are libapriltag's tag
    frame) refined with solvePnPRefineLM, on noisy projections of random poses. Each of our
    solutions sits at one of OpenCV's (to 1e-3: the error is flat along depth for a small tag),
    with a reprojection error no larger (OpenCV's LM stops a little earlier)."""
    import cv2

    rng = np.random.default_rng(3)
    k = np.array([[700.0, 0, 320], [0, 700.0, 240], [0, 0, 1]])
    size = 0.15
    h = size / 2
    apriltag_frame = np.array([[-h, h, 0], [h, h, 0], [h, -h, 0], [-h, -h, 0]])
    flip = np.diag([1.0, -1.0, -1.0])
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_COUNT, 200, 1e-15)

    def rms_error(r, t, corners):
        reprojected, _ = cv2.projectPoints(apriltag_frame, r, t, k, None)
        return np.sqrt(np.mean(np.sum((reprojected.reshape(4, 2) - corners) ** 2, axis=1)))

    for _ in range(20):
        rvec = rng.normal(size=3) * 0.5 + np.array([np.pi, 0, 0])
        tvec = np.array([rng.uniform(-0.3, 0.3), rng.uniform(-0.2, 0.2), rng.uniform(0.8, 3.0)])
        pixels, _ = cv2.projectPoints(apriltag_frame, rvec, tvec, k, None)
        corners = pixels.reshape(4, 2) + rng.normal(scale=0.3, size=(4, 2))
        ours = vision.estimate_tag_pose(corners.tolist(), size, 700.0, 700.0, 320.0, 240.0)
        _, rvecs, tvecs, _ = cv2.solvePnPGeneric(
            apriltag_frame, corners, k, None, flags=cv2.SOLVEPNP_IPPE_SQUARE
        )
        refined = [
            cv2.solvePnPRefineLM(apriltag_frame, corners, k, None, r.copy(), t.copy(), criteria)
            for r, t in zip(rvecs, tvecs, strict=True)
        ]
        for solution in ours:
            c_m_o = np.asarray(solution["cMo"])
            distances = [
                np.abs(cv2.Rodrigues(r)[0] @ flip - c_m_o[:3, :3]).max()
                + np.abs(t.ravel() - c_m_o[:3, 3]).max()
                for r, t in refined
            ]
            nearest = int(np.argmin(distances))
            assert distances[nearest] < 1e-3, distances
            assert solution["error"] <= rms_error(*refined[nearest], corners) + 1e-9


def test_concurrent_calls_from_python_threads_agree(benchmark_image):
    """The GIL is released during detection; the shared detector is locked, not raced."""
    from concurrent.futures import ThreadPoolExecutor

    expected = vision.detect_apriltags(benchmark_image)
    options = [{}, {"decimate": 2.0}, {}, {"family": "tag25h9"}] * 3
    with ThreadPoolExecutor(max_workers=4) as pool:
        results = list(pool.map(lambda kw: vision.detect_apriltags(benchmark_image, **kw), options))
    for kw, found in zip(options, results, strict=True):
        if kw == {}:
            assert found == expected
        elif "family" in kw:
            assert found == []
        else:
            assert [d["id"] for d in found] == [0, 1, 2, 3, 4]
