"""``vigil servo``: offline visual servoing of recorded sequences, checked against independent
NumPy oracles (the projection of the model points through the desired pose, the classic point
interaction matrix and the law written out with NumPy's pseudo-inverse) and against the ground
truth of a sequence rendered by ``vigil simulate --frames``; the model path on ViSP's cube; bad
input exits 2 naming the file and writes nothing."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest
from servo_oracle import point_interaction

from vigil.video import probe

REPO = Path(__file__).resolve().parent.parent
MBT = Path("/usr/share/visp-images-data/ViSP-images/mbt")
SIZE = 0.8  # the tag of datasets/scenes/obstacles.toml
TARGET = 1
DESIRED = "0,0,3,3.14159265358979,0,0"  # the tag 3 m ahead, facing the camera


@pytest.fixture(scope="module")
def sequence(tmp_path_factory) -> Path:
    """3 s of the closed loop on the obstacle scene, its frames written as a sequence."""
    out = tmp_path_factory.mktemp("sim") / "run"
    subprocess.run(
        [sys.executable, "-m", "vigil", "simulate", "datasets/scenes/obstacles.toml", "-o",
         str(out), "--seconds", "3", "--frames", "--no-video", "--no-rerun", "--quiet"],
        cwd=REPO, check=True, capture_output=True, timeout=600,
    )  # fmt: skip
    return out / "sequence"


def tag_args(seq: Path) -> list[str]:
    return [str(seq), "--camera", str(seq / "camera.xml"), "--tags", "tag36h11",
            "--tag-size", str(SIZE), "--target", str(TARGET)]  # fmt: skip


def corners(size: float) -> np.ndarray:
    """The tag's corners in ViSP's tag frame (x right, y up, z towards the viewer), in
    libapriltag's detection order — written out here, not taken from vigil."""
    h = size / 2
    return np.array([[-h, -h, 0], [h, -h, 0], [h, h, 0], [-h, h, 0]], float)


def pose(x, y, z, rx, ry, rz) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = cv2.Rodrigues(np.array([rx, ry, rz], float))[0]
    m[:3, 3] = x, y, z
    return m


def law(f: dict, gain: float, which: str, inverse: str) -> np.ndarray:
    s, s_star = np.array(f["s"]), np.array(f["s_star"])
    lc = point_interaction(s, np.array(f["depths"]))
    ld = point_interaction(s_star, np.array(f["depths_star"]))
    lhat = {"current": lc, "desired": ld, "mean": 0.5 * (lc + ld)}[which]
    e = (s - s_star).reshape(-1)
    inv = np.linalg.pinv(lhat, rcond=1e-6) if inverse == "pinv" else lhat.T
    return -gain * inv @ e


def run(vigil, *args):
    proc = vigil("servo", *args, "--quiet")
    assert proc.returncode == 0, proc.stderr
    return proc


@pytest.mark.parametrize(
    "which,inverse", [("current", "pinv"), ("desired", "pinv"), ("mean", "pinv"),
                      ("current", "transpose")]
)  # fmt: skip
def test_the_velocity_is_the_law_written_out_with_numpy(vigil, sequence, tmp_path, which, inverse):
    out = tmp_path / "servo.json"
    run(vigil, *tag_args(sequence), "--desired-pose", DESIRED, "--law", which,
        "--inverse", inverse, "--gain", "0.7", "-o", str(out))  # fmt: skip
    doc = json.loads(out.read_text())
    frames = [f for f in doc["frames"] if f["state"] == "servoed"]
    assert len(frames) >= 0.9 * len(doc["frames"]) > 0
    # s* is the tag's corners projected through cdMo
    c = corners(SIZE) @ pose(0, 0, 3, np.pi, 0, 0)[:3, :3].T + [0, 0, 3]
    worst_star = max(np.abs(np.array(f["s_star"]) - c[:, :2] / c[:, 2:]).max() for f in frames)
    assert worst_star < 1e-9, worst_star
    worst = 0.0
    for f in frames:
        v = law(f, 0.7, which, inverse)
        worst = max(worst, np.abs(np.array(f["velocity"]) - v).max() / max(1.0, np.abs(v).max()))
        assert abs(f["error_norm"] - np.linalg.norm(np.array(f["error"]))) < 1e-12
    print(f"{which}/{inverse}: {len(frames)} frames, largest relative deviation {worst:.2e}")
    assert worst < 1e-9, worst


def test_features_and_depths_match_the_rendered_ground_truth(vigil, sequence, tmp_path):
    out = tmp_path / "servo.json"
    run(vigil, *tag_args(sequence), "--desired-pose", DESIRED, "-o", str(out))
    frames = json.loads(out.read_text())["frames"]
    truth = json.loads((sequence / "ground_truth.json").read_text())
    truth = truth["frames"] if isinstance(truth, dict) else truth
    from vigil._core import camera as _camera

    cam = _camera.Camera.load(sequence / "camera.xml")
    f_px = cam.to_dict()["px"]
    worst_px, worst_depth, n = 0.0, 0.0, 0
    for f, t in zip(frames, truth, strict=True):
        face = next(
            face
            for lm in t["landmarks"]
            for face in lm.get("faces", [])
            if face.get("id") == TARGET
        )
        if f["s"] is None or not face["visible"]:
            continue
        s_true = np.asarray(cam.unproject(np.array(face["corners"], float)))[:, :2]
        worst_px = max(worst_px, np.abs(np.array(f["s"]) - s_true).max() * f_px)
        # depth of the tag's centre from the true camera pose
        w_c = np.array(t["camera_pose"])
        lm = next(lm for lm in t["landmarks"] if any(x.get("id") == TARGET for x in lm["faces"]))
        centre = np.linalg.inv(w_c) @ np.r_[np.array(lm["pose"])[:3, 3], 1]
        worst_depth = max(worst_depth, abs(np.mean(f["depths"]) / centre[2] - 1))
        n += 1
    print(f"{n} frames: corners within {worst_px:.3f} px, mean depth within {worst_depth:.2%}")
    assert n > 50
    assert worst_px < 0.5
    assert worst_depth < 0.03


def test_a_desired_image_from_the_sequence_zeroes_the_error_there(vigil, sequence, tmp_path):
    out = tmp_path / "servo.json"
    k = 40
    image = sequence / f"frame{k:05d}.png"
    run(vigil, *tag_args(sequence), "--desired-image", str(image), "-o", str(out))
    frames = json.loads(out.read_text())["frames"]
    at = next(f for f in frames if Path(f["file"]).name == image.name)
    others = [f["error_norm"] for f in frames if f["error_norm"] is not None]
    # the measured corners against the corners reprojected through the same image's pose
    # estimate: the pose's reprojection residual (< 0.3 px at f ≈ 208 px)
    assert at["error_norm"] < 0.3 / 208 * 2, at["error_norm"]
    assert max(others) > 20 * at["error_norm"]


def test_the_overlay_video_has_one_frame_per_image(vigil, sequence, tmp_path):
    out, video = tmp_path / "servo.json", tmp_path / "servo.mp4"
    run(vigil, *tag_args(sequence), "--desired-pose", DESIRED, "-o", str(out),
        "--video", str(video))  # fmt: skip
    info = probe(video)
    assert info["codec"] == "h264"
    assert info["frames"] == len(list(sequence.glob("frame*.png")))


@pytest.mark.skipif(not MBT.is_dir(), reason="ViSP's image data (visp-images-data) missing")
def test_the_model_path_servos_on_the_cube(vigil, tmp_path):
    out = tmp_path / "servo.json"
    run(vigil, str(MBT / "cube/image%04d.pgm"), "--camera", str(MBT / "cube.xml"),
        "--model", str(MBT / "cube.cao"), "--init", str(MBT / "cube.0.pos"),
        "--desired-image", str(MBT / "cube/image0000.pgm"), "-o", str(out))  # fmt: skip
    doc = json.loads(out.read_text())
    frames = doc["frames"]
    assert len(doc["model_points"]) == 8, "the cube's eight vertices"
    assert all(f["state"] == "servoed" for f in frames)
    # frame 0 is the desired image, tracked from the same initial pose: zero error
    assert frames[0]["error_norm"] < 1e-9, frames[0]["error_norm"]
    assert max(f["error_norm"] for f in frames) > 1e-2
    worst = max(
        np.abs(np.array(f["velocity"]) - law(f, 0.5, "current", "pinv")).max() for f in frames
    )
    assert worst < 1e-9, worst


def test_a_corrupt_frame_exits_2_naming_it_and_writes_nothing(vigil, sequence, tmp_path):
    seq = tmp_path / "seq"
    shutil.copytree(sequence, seq)
    bad = seq / "frame00005.png"
    bad.write_bytes(bad.read_bytes()[:200])
    out, video = tmp_path / "servo.json", tmp_path / "v.mp4"
    proc = vigil("servo", *tag_args(seq), "--desired-pose", DESIRED, "-o", str(out),
                 "--video", str(video), "--quiet")  # fmt: skip
    assert proc.returncode == 2, proc.stderr
    assert "frame00005.png" in proc.stderr
    assert not out.exists() and not video.exists()
    assert not list(tmp_path.glob(".servo.json*")) and not list(tmp_path.glob("*.mp4*"))


@pytest.mark.parametrize(
    "change,message",
    [
        (["--camera", "/nonexistent/camera.xml"], "/nonexistent/camera.xml"),
        (["--desired-pose", "0,0,-3,3.14159265358979,0,0"], "behind"),
        (["--desired-pose", "0,0,3"], "six finite numbers"),
        (["--target", None], "--target"),
        (["--depth", "far"], "--depth"),
        (["--gain", "-1"], "gain"),
    ],
)
def test_bad_arguments_exit_2_with_a_message(vigil, sequence, tmp_path, change, message):
    args = tag_args(sequence) + ["--desired-pose", DESIRED]
    flag, value = change
    if flag in args:
        i = args.index(flag)
        del args[i : i + 2]
    if value is not None:
        args += [flag, value]
    out = tmp_path / "servo.json"
    proc = vigil("servo", *args, "-o", str(out), "--quiet")
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert message in proc.stderr, proc.stderr
    assert not out.exists()
