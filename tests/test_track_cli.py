"""``vigil track``: CAD-model and AprilTag tracking through sequences, with clear errors and no
half-written output."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import cv2
import numpy as np
import pytest

from vigil.video import probe

REPO = Path(__file__).resolve().parent.parent
VISP = Path("/usr/share/visp-images-data/ViSP-images")
MBT = VISP / "mbt"
BENCH = VISP / "AprilTag/benchmark/640x480"
BENCH_CAMERA = REPO / "tests/data/cameras/apriltag_benchmark.xml"


@pytest.fixture(scope="module")
def cube_run(tmp_path_factory):
    import subprocess
    import sys

    out = tmp_path_factory.mktemp("cube")
    args = [
        sys.executable, "-m", "vigil", "track", str(MBT / "cube/image%04d.pgm"),
        "--camera", str(MBT / "cube.xml"), "--model", str(MBT / "cube.cao"),
        "--init", str(MBT / "cube.0.pos"), "-o", str(out / "track.json"),
        "--video", str(out / "cube.mp4"), "--quiet",
    ]  # fmt: skip
    proc = subprocess.run(args, capture_output=True, text=True, check=False, timeout=300)
    return proc, out


def test_the_cube_is_tracked_through_every_frame(cube_run):
    proc, out = cube_run
    assert proc.returncode == 0, proc.stderr
    frames = json.loads((out / "track.json").read_text())["frames"]
    assert len(frames) == len(list((MBT / "cube").glob("image*.pgm")))
    assert not any(f["model"]["lost"] for f in frames)
    errors = [f["model"]["projection_error"] for f in frames]
    assert all(np.isfinite(errors))
    poses = np.array([f["model"]["cMo"] for f in frames])
    steps = np.linalg.norm(np.diff(poses[:, :3, 3], axis=0), axis=1)
    assert steps.max() < 0.02, f"largest frame-to-frame translation {steps.max():.4f} m"


def test_the_overlay_video_has_one_frame_per_image(cube_run):
    _, out = cube_run
    info = probe(out / "cube.mp4")
    assert info["codec"] == "h264" and info["pix_fmt"] == "yuv420p"
    assert (info["width"], info["height"]) == (640, 480)
    assert info["frames"] == len(list((MBT / "cube").glob("image*.pgm")))
    assert not list(out.glob(".*partial*"))


def read_cmo(path: Path) -> np.ndarray:
    return np.array([[float(x) for x in line.split()] for line in path.read_text().splitlines()])


def test_tag_poses_match_visps_ground_truth(vigil, tmp_path):
    out = tmp_path / "tags.json"
    proc = vigil(
        "track", str(BENCH / "tag36_11_640x480.png"), "--camera", str(BENCH_CAMERA),
        "--tags", "tag36h11", "--tag-size", "0.2", "-o", str(out), "--quiet",
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    [frame] = json.loads(out.read_text())["frames"]
    dets = {d["id"]: d for d in frame["detections"]}
    assert sorted(dets) == [0, 1, 2, 3, 4]
    for tag_id in (0, 1, 2):  # the 0.2 m tags; ids 3 and 4 are 0.1 m
        ours = np.array(dets[tag_id]["cMo"])
        truth = read_cmo(BENCH / f"cMo_{tag_id}.txt")
        assert np.linalg.norm(ours[:3, 3] - truth[:3, 3]) < 0.03
        cos = (np.trace(ours[:3, :3].T @ truth[:3, :3]) - 1) / 2
        assert np.degrees(np.arccos(np.clip(cos, -1, 1))) < 3.0
        assert dets[tag_id]["verdict"] == "detected" and dets[tag_id]["error"] < 0.5


def test_corners_are_reported_in_the_pixel_centre_convention(vigil, tmp_path):
    from vigil._core import vision

    out = tmp_path / "tags.json"
    vigil(
        "track", str(BENCH / "tag36_11_640x480.png"), "--camera", str(BENCH_CAMERA),
        "--tags", "tag36h11", "--tag-size", "0.2", "-o", str(out), "--quiet",
    )  # fmt: skip
    [frame] = json.loads(out.read_text())["frames"]
    raw = vision.detect_apriltags(vision.load_gray(str(BENCH / "tag36_11_640x480.png")))
    raw0 = np.asarray(next(d for d in raw if d["id"] == 0)["corners"])
    ours0 = np.asarray(next(d for d in frame["detections"] if d["id"] == 0)["corners"])
    assert np.abs(ours0 - raw0).max() < 1e-9, "the detector's corners, already pixel-centred"


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ([], "give either --tags FAMILY"),
        (["--tags", "tag36h11"], "--tags needs --tag-size"),
        (["--tags", "tag99h1", "--tag-size", "0.1"], "tag99h1"),
        (["--model", str(MBT / "cube.cao"), "--init", str(MBT / "cube.init")], ".pos"),
    ],
)
def test_bad_arguments_exit_2_with_a_message(vigil, tmp_path, extra, message):
    out = tmp_path / "t.json"
    proc = vigil("track", str(BENCH), "--camera", str(MBT / "cube.xml"), "-o", str(out), *extra)
    assert proc.returncode == 2
    assert message in proc.stderr
    assert not out.exists()


def test_a_missing_camera_file_is_named(vigil, tmp_path):
    proc = vigil(
        "track", str(BENCH), "--camera", str(tmp_path / "nope.xml"), "--tags", "tag36h11",
        "--tag-size", "0.2", "-o", str(tmp_path / "t.json"),
    )  # fmt: skip
    assert proc.returncode == 2
    assert "nope.xml" in proc.stderr and "cannot read" in proc.stderr


def test_a_corrupt_frame_stops_the_run_and_leaves_no_output(vigil, tmp_path):
    seq = tmp_path / "seq"
    seq.mkdir()
    for k in range(3):
        shutil.copy(MBT / f"cube/image{k:04d}.pgm", seq / f"f{k}.pgm")
    (seq / "f3.pgm").write_bytes((MBT / "cube/image0003.pgm").read_bytes()[:500])
    out = tmp_path / "out" / "track.json"
    proc = vigil(
        "track", str(seq), "--camera", str(MBT / "cube.xml"), "--model", str(MBT / "cube.cao"),
        "--init", str(MBT / "cube.0.pos"), "-o", str(out), "--video", str(tmp_path / "v.mp4"),
    )  # fmt: skip
    assert proc.returncode == 2
    assert "f3.pgm" in proc.stderr
    assert not out.exists()
    assert not (tmp_path / "v.mp4").exists()
    assert not list(tmp_path.rglob(".*partial*"))


def _cube_with_blank_gap(tmp_path: Path, frames: int = 40, gap: range = range(20, 24)) -> Path:
    seq = tmp_path / "gap"
    seq.mkdir()
    for k in range(frames):
        target = seq / f"f{k:03d}.pgm"
        if k in gap:
            shape = cv2.imread(str(MBT / "cube/image0000.pgm"), cv2.IMREAD_GRAYSCALE).shape
            cv2.imwrite(str(target), np.full(shape, 128, np.uint8))
        else:
            shutil.copy(MBT / f"cube/image{k:04d}.pgm", target)
    return seq


@pytest.mark.parametrize("reinit", [True, False])
def test_a_lost_model_is_reinitialised_at_its_last_good_pose(vigil, tmp_path, reinit):
    seq = _cube_with_blank_gap(tmp_path)
    out = tmp_path / "t.json"
    args = ["track", str(seq), "--camera", str(MBT / "cube.xml"), "--model", str(MBT / "cube.cao")]
    args += ["--init", str(MBT / "cube.0.pos"), "-o", str(out), "--quiet"]
    proc = vigil(*args, *([] if reinit else ["--no-reinit"]))
    assert proc.returncode == 0, proc.stderr
    frames = json.loads(out.read_text())["frames"]
    assert all(frames[k]["model"]["lost"] for k in range(20, 24)), "blank frames are lost"
    assert any(f["model"]["reinitialised"] for f in frames) == reinit
    before = np.array(frames[19]["model"]["cMo"])[:3, 3]
    after = [np.array(f["model"]["cMo"])[:3, 3] for f in frames[25:]]
    recovered = not any(f["model"]["lost"] for f in frames[25:]) and all(
        np.linalg.norm(a - before) < 0.02 for a in after[:3]
    )
    # Without re-initialisation ViSP's tracker stays failed after the blank frames.
    assert recovered == reinit
