"""Image degradations of ``vigil simulate`` (``vigil.degrade``): the exposure gain scales a
render's intensities as a clipped gain does, motion blur lowers the gradient energy (most across
the blur's direction), the closed loop still detects its tag in a blurred, darkened run, the
degraded frames are what ``--frames`` writes, and bad values exit 2 naming the option."""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path

import cv2
import numpy as np
import pytest

from vigil import degrade

REPO = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def render_at_home():
    from vigil import render, world

    w = world.build(REPO / "datasets/scenes/obstacles.toml")
    with render.Renderer(w.model, offsamples=0) as r:
        r.set_configuration(w.home_qpos())
        frame = r.camera("head_camera", size=(320, 240), gray=True)
    w.close()
    return frame.image


def _gradient_energy(image: np.ndarray) -> tuple[float, float]:
    img = image.astype(np.float64)
    gx = cv2.Sobel(img, cv2.CV_64F, 1, 0, ksize=3)
    gy = cv2.Sobel(img, cv2.CV_64F, 0, 1, ksize=3)
    return float(np.mean(gx**2)), float(np.mean(gy**2))


@pytest.mark.parametrize("gain", [0.5, 0.7, 1.6])
def test_exposure_scales_the_mean_intensity_of_a_render(render_at_home, gain):
    img = render_at_home
    out = degrade.exposure(img, gain)
    assert out.dtype == np.uint8 and out.shape == img.shape
    expected = np.minimum(255.0, gain * img.astype(np.float64))
    # per pixel: the gain rounded and clipped
    assert np.max(np.abs(out - expected)) <= 0.5 + 1e-9
    # the mean: the gain's mean, clipped where the gain saturates
    assert abs(out.mean() - expected.mean()) <= 0.5
    if gain < 1:
        assert out.mean() == pytest.approx(gain * img.mean(), abs=0.5)
    else:
        assert out.mean() < gain * img.mean(), "the bright parts saturate at 255"
        assert np.any(out == 255)
    assert degrade.exposure(img, 1.0) is img


def test_motion_blur_lowers_the_gradient_energy(render_at_home):
    img = render_at_home
    gx0, gy0 = _gradient_energy(img)
    energies = [gx0 + gy0]
    for px in (2.0, 3.0, 6.0):
        out = degrade.motion_blur(img, px, 0.0)
        assert out.shape == img.shape and out.dtype == np.uint8
        assert abs(out.mean() - img.mean()) < 0.5, "the kernel is normalised"
        gx, gy = _gradient_energy(out)
        energies.append(gx + gy)
    assert all(b < a for a, b in itertools.pairwise(energies)), energies
    # a horizontal blur smooths across vertical edges: the x gradients lose most
    gx, gy = _gradient_energy(degrade.motion_blur(img, 6.0, 0.0))
    assert gx / gx0 < gy / gy0
    gx, gy = _gradient_energy(degrade.motion_blur(img, 6.0, math.pi / 2))
    assert gy / gy0 < gx / gx0
    assert degrade.motion_blur(img, 0.0) is img


@pytest.mark.parametrize("length", [1.5, 3.0, 4.2, 7.0])
@pytest.mark.parametrize("angle", [0.0, 0.4, math.pi / 2, 2.5])
def test_the_line_kernel_is_centred_and_normalised(length, angle):
    k = degrade.line_kernel(length, angle).astype(np.float64)
    assert k.shape[0] == k.shape[1] and k.shape[0] % 2 == 1
    assert k.sum() == pytest.approx(1.0, abs=1e-6)
    r = k.shape[0] // 2
    ys, xs = np.mgrid[-r : r + 1, -r : r + 1]
    assert (k * xs).sum() == pytest.approx(0.0, abs=1e-6)
    assert (k * ys).sum() == pytest.approx(0.0, abs=1e-6)
    # spread along the direction: the second moment along it is a line's, L²/12, plus what the
    # bilinear splat of each sample adds (f (1 − f) ≤ 1/4 px² per axis); across it, the splat's
    along = xs * math.cos(angle) + ys * math.sin(angle)
    across = -xs * math.sin(angle) + ys * math.cos(angle)
    line = length**2 / 12
    assert line - 1e-3 <= (k * along**2).sum() <= line * 1.01 + 0.5
    assert (k * across**2).sum() <= 0.5


def test_the_blur_follows_the_image_motion():
    from vigil._core.camera import Camera

    cam = Camera.from_fovy(320, 240, math.radians(60))
    a = np.eye(4)
    # the camera turns about its own y (down) axis: the image moves horizontally
    b = np.eye(4)
    c, s = math.cos(0.01), math.sin(0.01)
    b[:3, :3] = [[c, 0, s], [0, 1, 0], [-s, 0, c]]
    angle = degrade.image_motion(a, b, cam, 3.0)
    assert abs(math.sin(angle)) < 1e-6
    # about its x axis: vertically
    b[:3, :3] = [[1, 0, 0], [0, c, -s], [0, s, c]]
    angle = degrade.image_motion(a, b, cam, 3.0)
    assert abs(math.cos(angle)) < 1e-6
    assert degrade.image_motion(None, b, cam, 3.0) is None
    assert degrade.image_motion(a, a, cam, 3.0) is None


def test_a_blurred_dark_closed_loop_still_detects_its_tag(vigil, tmp_path):
    out = tmp_path / "run"
    res = vigil(
        "simulate",
        "datasets/scenes/obstacles.toml",
        "-o",
        str(out),
        "--seconds",
        "5",
        "--blur",
        "3",
        "--exposure",
        "0.7",
        "--frames",
        "--no-video",
        "--no-rerun",
        "--quiet",
        timeout=900,
    )
    assert res.returncode == 0, res.stderr
    m = json.loads((out / "metrics.json").read_text())
    assert m["options"]["blur"] == 3.0 and m["options"]["exposure"] == 0.7
    assert m["frames_visible"] >= 0.9 * m["frames"]
    assert m["detection_ratio"] >= 0.99, (m["frames_detected_of_visible"], m["frames_visible"])
    print(
        f"\nblur 3 px, exposure 0.7: {m['frames_detected_of_visible']}/{m['frames_visible']} "
        f"visible frames detected, max error {m['visual_error']['max']:.4f}"
    )
    frames = json.loads((out / "frames.json").read_text())["frames"]
    assert frames[0]["blur_angle"] == 0.0, "no motion before the first frame: horizontal"
    assert all(f["blur_angle"] is not None for f in frames)
    # the sequence holds the degraded frame: frame 0 re-rendered and degraded is that PNG
    from vigil import render, world

    w = world.build(REPO / "datasets/scenes/obstacles.toml")
    q0 = np.load(out / "trajectory.npz")["q"][0]
    with render.Renderer(w.model, offsamples=0) as r:
        r.set_configuration(q0)
        frame = r.camera("head_camera", size=(320, 240), gray=True)
    w.close()
    expected = degrade.exposure(degrade.motion_blur(frame.image, 3.0, 0.0), 0.7)
    written = cv2.imread(str(out / "sequence/frame00000.png"), cv2.IMREAD_GRAYSCALE)
    assert np.array_equal(written, expected)
    assert written.mean() == pytest.approx(0.7 * frame.image.mean(), abs=0.5)


@pytest.mark.parametrize(
    ("args", "option"),
    [
        (["--blur", "-1"], "--blur"),
        (["--blur", "nan"], "--blur"),
        (["--blur", "inf"], "--blur"),
        (["--exposure", "0"], "--exposure"),
        (["--exposure", "-0.5"], "--exposure"),
        (["--exposure", "nan"], "--exposure"),
    ],
)
def test_bad_degradations_exit_2_naming_the_option(vigil, tmp_path, args, option):
    out = tmp_path / "run"
    res = vigil("simulate", "datasets/scenes/obstacles.toml", "-o", str(out), *args, "--quiet")
    assert res.returncode == 2, res.stderr
    assert res.stderr.startswith(f"vigil simulate: error: {option}: "), res.stderr
    assert list(tmp_path.iterdir()) == [], "nothing written"
