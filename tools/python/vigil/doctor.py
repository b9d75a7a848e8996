"""``vigil doctor``: prove that each real component of the stack works on this machine.

Every check performs a real operation on real data (Debian's ``visp-images-data``) and is
timed. A check returns a :class:`Result`; :func:`run_all` runs them in order.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

VISP_IMAGES = Path("/usr/share/visp-images-data/ViSP-images")
APRILTAG_BENCH = VISP_IMAGES / "AprilTag" / "benchmark" / "640x480"
MBT = VISP_IMAGES / "mbt"
FIX_SETUP = "run `make setup` (installs the Debian and PyPI packages and rebuilds vigil._core)"


@dataclass
class Result:
    name: str
    ok: bool
    detail: str
    seconds: float
    fix: str = ""


def read_corners(path: Path) -> dict[int, np.ndarray]:
    """Ground-truth corners of ViSP's AprilTag benchmark: an id line, then four ``u v`` lines,
    in libapriltag's pixel convention, returned in vigil's."""
    from vigil._core import vision

    lines = [ln.split() for ln in path.read_text().splitlines() if ln.strip()]
    out: dict[int, np.ndarray] = {}
    for k in range(0, len(lines), 5):
        tag_id = int(lines[k][0])
        corners = np.array([[float(u), float(v)] for u, v in lines[k + 1 : k + 5]])
        out[tag_id] = corners + vision.LIBAPRILTAG_TO_PIXEL_CENTRE
    return out


def corner_error(detected: np.ndarray, truth: np.ndarray) -> float:
    """Mean distance, pixels, from each detected corner to the nearest true corner."""
    d = np.linalg.norm(detected[:, None, :] - truth[None, :, :], axis=2)
    return float(d.min(axis=1).mean())


def check_apriltag() -> Result:
    from vigil._core import vision

    image_path = APRILTAG_BENCH / "tag36_11_640x480.png"
    truth = read_corners(APRILTAG_BENCH / "corners_tag36_11.txt")
    t0 = time.perf_counter()
    image = vision.load_gray(str(image_path))
    detections = vision.detect_apriltags(image, family="tag36h11", decimate=1.0)
    seconds = time.perf_counter() - t0
    found = {d["id"]: np.asarray(d["corners"], dtype=float) for d in detections}
    name = "libapriltag (Rust FFI)"
    if sorted(found) != sorted(truth):
        return Result(
            name,
            False,
            f"found ids {sorted(found)} in {image_path.name}, expected {sorted(truth)}",
            seconds,
            FIX_SETUP,
        )
    errors = [corner_error(found[i], truth[i]) for i in truth]
    worst = max(errors)
    ok = worst < 0.01
    return Result(
        name,
        ok,
        f"{len(found)} tag36h11 tags in {image_path.name}, corner error mean "
        f"{np.mean(errors):.4f} px, worst tag {worst:.4f} px (limit 0.01)",
        seconds,
        ""
        if ok
        else "the detector disagrees with ViSP's ground truth: a regression in vigil-vision",
    )


def check_visp() -> Result:
    from vigil._core import visp

    t0 = time.perf_counter()
    tracker = visp.ModelTracker(str(MBT / "cube.xml"), str(MBT / "cube.cao"))
    tracker.init_from_pose_file(str(MBT / "cube.0.pos"))
    from vigil._core import vision

    errors = []
    lost = 0
    for i in range(10):
        image = vision.load_gray(str(MBT / "cube" / f"image{i:04d}.pgm"))
        result = tracker.track(image)
        errors.append(result["projection_error"])
        lost += bool(result["lost"])
    seconds = time.perf_counter() - t0
    ok = lost == 0
    return Result(
        "ViSP model-based tracker (cxx bridge)",
        ok,
        f"cube.cao tracked over 10 frames of mbt/cube, {lost} lost, projection error "
        f"mean {np.mean(errors):.2f}°, max {np.max(errors):.2f}°",
        seconds,
        "" if ok else "the tracker lost the cube: a regression in vigil-visp",
    )


TAG_SCENE = """
<mujoco model="doctor-tag">
  <visual>
    <headlight ambient="0.6 0.6 0.6" diffuse="0.4 0.4 0.4" specular="0 0 0"/>
  </visual>
  <worldbody>
    <camera name="eye" pos="0.03 -0.02 {distance}" fovy="{fovy}"/>
  </worldbody>
</mujoco>
"""


def check_mujoco() -> Result:
    from vigil import render

    t0 = time.perf_counter()
    info = render.gl_info()
    backend, renderer_name = info.backend, info.renderer
    import mujoco

    from vigil._core import vision

    width, height, size, distance = 320, 240, 0.16, 0.6
    spec = mujoco.MjSpec.from_string(TAG_SCENE.format(distance=distance, fovy=60))
    render.add_tag(spec, name="tag", family="tag36h11", tag_id=7, size=size)
    model = spec.compile()
    with render.Renderer(model, offsamples=4) as renderer:
        renderer.set_configuration(model.qpos0)
        renderer.camera("eye", size=(width, height))  # makes the GL context; not timed
        t1 = time.perf_counter()
        frame = renderer.camera("eye", size=(width, height), gray=True)
        gray = frame.image
        render_ms = (time.perf_counter() - t1) * 1e3
    detections = vision.detect_apriltags(gray, family="tag36h11")
    seconds = time.perf_counter() - t0
    truth = frame.project(render.tag_corners(size))  # the panel sits at the world origin
    name = f"MuJoCo {mujoco.__version__} headless render ({backend}: {renderer_name})"
    ids = [d["id"] for d in detections]
    if ids != [7]:
        return Result(
            name,
            False,
            f"rendered a {width}x{height} frame of tag36h11 id 7 but the detector found ids {ids}",
            seconds,
            "check the texture mapping and lighting of the doctor scene",
        )
    # Both in vigil's pixel-centre convention: the detector converts libapriltag's.
    detected = np.asarray(detections[0]["corners"], dtype=float)
    err = corner_error(detected, truth)
    ok = err < 0.5
    return Result(
        name,
        ok,
        f"{width}x{height} frame in {render_ms:.1f} ms; tag36h11 id 7 detected, corner error "
        f"vs projected ground truth {err:.3f} px (limit 0.5 px)",
        seconds,
        "" if ok else "rendering or projection conventions changed",
    )


def check_opencv() -> Result:
    t0 = time.perf_counter()
    import cv2

    image = np.zeros((64, 64), np.uint8)
    cv2.rectangle(image, (16, 16), (47, 47), 255, -1)
    corners = cv2.goodFeaturesToTrack(image, 4, 0.1, 10)
    seconds = time.perf_counter() - t0
    ok = corners is not None and len(corners) == 4
    return Result(
        f"OpenCV {cv2.__version__}",
        ok,
        "imported; found the 4 corners of a synthetic square"
        if ok
        else "goodFeaturesToTrack did not find the square's corners",
        seconds,
        "" if ok else FIX_SETUP,
    )


CHECKS: list[Callable[[], Result]] = [check_apriltag, check_visp, check_mujoco, check_opencv]


def run_all() -> list[Result]:
    results = []
    for check in CHECKS:
        t0 = time.perf_counter()
        try:
            results.append(check())
        except Exception as err:  # noqa: BLE001 — a failed check is reported, never raised
            name = check.__name__.removeprefix("check_")
            results.append(
                Result(
                    name,
                    False,
                    f"{type(err).__name__}: {err}",
                    time.perf_counter() - t0,
                    FIX_SETUP,
                )
            )
    return results
