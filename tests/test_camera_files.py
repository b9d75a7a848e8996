"""Camera files: ViSP XML, OpenCV YAML and ROS camera_info YAML read into the one camera
model and written back; ``vigil camera convert`` between every pair, round trips exact;
distortion converted where the models agree and refused where they do not."""

from __future__ import annotations

import itertools
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vigil import camera_files, cli
from vigil._core.camera import Camera
from vigil.errors import UserError

REPO = Path(__file__).resolve().parent.parent
DATA = REPO / "tests/data/cameras"
EXT = {"visp": "xml", "opencv": "yml", "ros": "yaml"}


def cameras():
    """A pinhole without distortion, one with ViSP's kud/kdu and one with plumb_bob terms."""
    plain = Camera.from_opencv(207.84609690826528, 207.8461, 159.5, 119.5, [0] * 5, (320, 240))
    visp = Camera.load(DATA / "visp_camera.xml")
    opencv = Camera.load(DATA / "opencv_calib.yml")
    return {"plain": plain, "visp": visp, "opencv": opencv}


def run(*args):
    return subprocess.run([sys.executable, "-m", "vigil", *map(str, args)], cwd=REPO,
                          capture_output=True, text=True, timeout=60, check=False)  # fmt: skip


@pytest.mark.parametrize("fmt", list(EXT))
@pytest.mark.parametrize("name", ["plain", "visp", "opencv"])
def test_a_camera_written_in_its_own_format_reads_back_equal(tmp_path, fmt, name):
    cam = cameras()[name]
    if name == "opencv" and fmt == "visp":
        with pytest.raises(UserError, match="cannot be written as ViSP XML"):
            camera_files.write(cam, tmp_path / "c.xml")
        return
    path = tmp_path / f"c.{EXT[fmt]}"
    assert camera_files.write(cam, path) == fmt
    back = camera_files.read(path)
    if name == "visp" and fmt != "visp":
        # kud is k1 alone: the same projection; kdu is ViSP's only
        assert back.to_dict()["distortion"] == {
            "k1": -0.0526,
            "k2": 0.0,
            "p1": 0.0,
            "p2": 0.0,
            "k3": 0.0,
        }
        pts = np.random.default_rng(1).uniform([-0.6, -0.4, 1], [0.6, 0.4, 2], (50, 3))
        np.testing.assert_allclose(back.project(pts), cam.project(pts), atol=1e-12)
        return
    assert back.to_dict() == cam.to_dict()


@pytest.mark.parametrize("a,b", list(itertools.permutations(EXT, 2)))
def test_convert_round_trips_between_every_pair_of_formats(tmp_path, a, b):
    """IN (format a) → OUT (b) → IN' (a): the same camera, bit for bit, for a camera without
    distortion and for one with k1 alone."""
    for cam in (
        cameras()["plain"],
        Camera.from_opencv(520.0, 515.0, 318.0, 245.0, [-0.21, 0, 0, 0, 0], (640, 480)),
    ):
        first = tmp_path / f"in.{EXT[a]}"
        camera_files.write(cam, first)
        mid, back = tmp_path / f"mid.{EXT[b]}", tmp_path / f"back.{EXT[a]}"
        for src, dst in ((first, mid), (mid, back)):
            assert cli.main(["camera", "convert", str(src), str(dst), "--quiet"]) == 0
        # a k1 through ViSP XML is its kud (exact), with kdu fitted the same way each time
        assert camera_files.read(back).to_dict() == camera_files.read(first).to_dict()


def test_kdu_is_fitted_to_the_exact_inverse_when_writing_visp(tmp_path):
    cam = Camera.from_opencv(600.0, 600.0, 319.5, 239.5, [-0.2, 0, 0, 0, 0], (640, 480))
    camera_files.write(cam, tmp_path / "c.xml")
    d = camera_files.read(tmp_path / "c.xml").to_dict()["distortion"]
    assert d["kud"] == -0.2
    # ViSP's kdu approximates the inverse of kud: of the opposite sign, about as large
    assert 0.15 < d["kdu"] < 0.3


def test_ros_camera_info_yaml_reads_with_its_fields(tmp_path):
    cam = camera_files.read(DATA / "ros_camera_info.yaml")
    d = cam.to_dict()
    assert (d["width"], d["height"], d["px"], d["py"], d["u0"], d["v0"]) == (
        640,
        480,
        520.5,
        515.75,
        318.25,
        245.5,
    )
    assert d["distortion"] == {"k1": -0.28, "k2": 0.07, "p1": 0.001, "p2": -0.0005, "k3": 0.01}
    text = camera_files.to_ros_yaml(cam, "head")
    assert "distortion_model: plumb_bob" in text and "camera_name: head" in text


def test_bad_conversions_exit_2_and_write_nothing(tmp_path):
    out = tmp_path / "out.xml"
    res = run("camera", "convert", DATA / "opencv_calib.yml", out)
    assert res.returncode == 2 and "cannot be written as ViSP XML" in res.stderr
    assert not out.exists() and not list(tmp_path.iterdir())
    res = run("camera", "convert", DATA / "opencv_calib.yml", tmp_path / "out.txt")
    assert res.returncode == 2 and "cannot tell the camera format" in res.stderr
    res = run("camera", "convert", tmp_path / "missing.yaml", tmp_path / "o.yaml")
    assert res.returncode == 2 and "missing.yaml" in res.stderr
    fisheye = tmp_path / "f.yaml"
    fisheye.write_text(
        (DATA / "ros_camera_info.yaml").read_text().replace("plumb_bob", "equidistant")
    )
    res = run("camera", "convert", fisheye, tmp_path / "o.xml")
    assert res.returncode == 2 and "equidistant" in res.stderr
    res = run("camera", "convert", DATA / "opencv_calib.yml", tmp_path / "o.txt", "--format", "ros")
    assert res.returncode == 0 and "image_width: 640" in (tmp_path / "o.txt").read_text()
