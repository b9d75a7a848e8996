"""One camera and pixel convention at every entry point that hands out corners.

Tags are rendered by MuJoCo at known poses; their true corners are the black square's corners
projected by :class:`vigil._core.camera.Camera` (``from_fovy``, vigil's pixel-centre
convention: pixel (0, 0) is the centre of the top-left pixel). Each entry point is checked
against them: raw detection (``vision.detect_apriltags``), tracking (``track.TagTracker``), the
``vigil track`` JSON and the overlay drawn on the frames (``overlay.draw_frame``), plus the
``.cao`` wireframe drawn from ViSP's own parsing of the model. Run with ``-s`` to see the pixel
errors per entry point.
"""

from __future__ import annotations

import json
import tempfile
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pytest

from vigil._core import camera as _camera
from vigil._core import vision

WIDTH, HEIGHT, FOVY_DEG = 320, 240, 60.0
FAMILY, TAG_ID, HALF = "tag36h11", 7, 0.1  # the textured board spans ±HALF metres
MBT = Path("/usr/share/visp-images-data/ViSP-images/mbt")

#: Camera positions (world, metres) looking at the tag's centre, from straight above to 35°
#: off its normal.
VIEWS = [
    (0.03, -0.02, 0.6),
    (0.15, 0.05, 0.55),
    (-0.2, -0.1, 0.5),
    (0.05, -0.3, 0.45),
]

#: MuJoCo's camera frame (x right, y up, looking along −z) to the optical frame.
OPTICAL_FROM_MUJOCO = np.diag([1.0, -1.0, -1.0])

SCENE = """
<mujoco model="tag">
  <visual>
    <global offwidth="{w}" offheight="{h}"/>
    <quality shadowsize="0"/>
    <headlight ambient="0.6 0.6 0.6" diffuse="0.4 0.4 0.4" specular="0 0 0"/>
  </visual>
  <asset>
    <texture name="tag" type="2d" file="{texture}"/>
    <material name="tag" texture="tag" rgba="1 1 1 1" specular="0" shininess="0"/>
  </asset>
  <worldbody>
    <geom name="tag" type="box" size="{half} {half} 0.001" material="tag" rgba="1 1 1 1"/>
    {cameras}
  </worldbody>
</mujoco>
"""


@dataclass
class View:
    gray: np.ndarray  # (H, W) uint8
    truth: np.ndarray  # (4, 2) true corners, pixels
    c_m_o: np.ndarray  # 4×4 true pose of the tag (ViSP tag frame) in the optical frame


def look_at(position: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """MuJoCo ``xyaxes`` of a camera at ``position`` looking at the origin, image up ≈ +y."""
    forward = -position / np.linalg.norm(position)
    right = np.cross(forward, [0.0, 1.0, 0.0])
    right /= np.linalg.norm(right)
    return right, np.cross(right, forward)


def render_views(views) -> tuple[list[np.ndarray], list[tuple[np.ndarray, np.ndarray]]]:
    """The rendering fixture's one MuJoCo call: gray frames of the tag seen from ``views``, and
    each camera's world pose (position, rotation of the optical frame). To be switched to
    ``vigil.render`` when it lands."""
    from vigil.render import select_backend

    select_backend()
    import mujoco

    tag = vision.tag_image(FAMILY, TAG_ID)
    cells = tag.shape[0]
    cameras = "\n    ".join(
        f'<camera name="c{k}" pos="{" ".join(map(str, p))}" '
        f'xyaxes="{" ".join(f"{v:.12f}" for v in np.concatenate(look_at(np.asarray(p))))}" '
        f'fovy="{FOVY_DEG}"/>'
        for k, p in enumerate(views)
    )
    with tempfile.TemporaryDirectory() as tmp:
        texture = Path(tmp) / "tag.png"
        big = cv2.resize(tag, (cells * 32, cells * 32), interpolation=cv2.INTER_NEAREST)
        cv2.imwrite(str(texture), cv2.cvtColor(big, cv2.COLOR_GRAY2RGB))
        xml = SCENE.format(w=WIDTH, h=HEIGHT, texture=texture, half=HALF, cameras=cameras)
        model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    renderer = mujoco.Renderer(model, height=HEIGHT, width=WIDTH)
    frames, poses = [], []
    try:
        for k in range(len(views)):
            renderer.update_scene(data, camera=f"c{k}")
            frames.append(np.ascontiguousarray(cv2.cvtColor(renderer.render(), cv2.COLOR_RGB2GRAY)))
            rotation = data.cam_xmat[k].reshape(3, 3) @ OPTICAL_FROM_MUJOCO
            poses.append((data.cam_xpos[k].copy(), rotation))
    finally:
        renderer.close()
    return frames, poses


@pytest.fixture(scope="module")
def camera():
    return _camera.Camera.from_fovy(WIDTH, HEIGHT, np.radians(FOVY_DEG))


@pytest.fixture(scope="module")
def rendered(camera) -> list[View]:
    grid = vision.family_grid(FAMILY)
    b = HALF * grid["width_at_border"] / grid["total_width"]
    top = 0.001  # the textured face of the box
    corners = np.array([[-b, -b, top], [b, -b, top], [b, b, top], [-b, b, top]])
    frames, poses = render_views(VIEWS)
    out = []
    for gray, (position, rotation) in zip(frames, poses, strict=True):
        in_camera = (corners - position) @ rotation
        # ViSP's tag frame: x right, y up on the printed tag, z out of it (world +z here).
        c_m_o = np.eye(4)
        c_m_o[:3, :3] = rotation.T
        c_m_o[:3, 3] = rotation.T @ (np.array([0.0, 0.0, top]) - position)
        out.append(View(gray, camera.project(in_camera), c_m_o))
    return out


def nearest_errors(found: np.ndarray, truth: np.ndarray) -> np.ndarray:
    """Per true corner, the distance (px) to the nearest found corner (the texture's
    orientation on MuJoCo's box does not matter here; corner order is checked elsewhere)."""
    d = np.linalg.norm(np.asarray(found, float)[:, None, :] - truth[None, :, :], axis=2)
    assert sorted(d.argmin(axis=0)) == [0, 1, 2, 3], "one found corner per true corner"
    return d.min(axis=0)


def report(name: str, errors) -> tuple[float, float]:
    errors = np.concatenate([np.ravel(e) for e in errors])
    mean, worst = float(errors.mean()), float(errors.max())
    print(f"\n{name}: corner error mean {mean:.3f} px, max {worst:.3f} px over {errors.size}")
    return mean, worst


def test_every_view_sees_the_whole_tag(rendered):
    for view in rendered:
        assert (view.truth > 5).all() and (view.truth[:, 0] < WIDTH - 5).all()
        assert (view.truth[:, 1] < HEIGHT - 5).all()
        side = np.linalg.norm(view.truth - np.roll(view.truth, 1, axis=0), axis=1)
        assert side.min() > 40, "at least 40 px across"


def test_raw_detection_corners_are_in_the_pixel_centre_convention(rendered):
    errors = []
    for view in rendered:
        found = vision.detect_apriltags(view.gray, family=FAMILY)
        assert [d["id"] for d in found] == [TAG_ID]
        errors.append(nearest_errors(found[0]["corners"], view.truth))
    mean, worst = report("raw detection (vision.detect_apriltags)", errors)
    # Uncorrected, libapriltag's convention would put every corner ~0.7 px off (0.5 √2).
    assert mean < 0.3 and worst < 0.5


def test_tracked_corners_and_poses_are_in_the_same_convention(rendered, camera):
    from vigil._core import track

    grid = vision.family_grid(FAMILY)
    size = 2 * HALF * grid["width_at_border"] / grid["total_width"]
    tracker = track.TagTracker(FAMILY, size, camera)
    errors, reprojection, translation = [], [], []
    b = size / 2
    square = np.array([[-b, -b, 0], [b, -b, 0], [b, b, 0], [-b, b, 0]])
    for view in rendered:
        [obs] = tracker.process(view.gray)
        assert obs["id"] == TAG_ID and obs["verdict"] == "detected", obs
        errors.append(nearest_errors(obs["corners"], view.truth))
        c_m_o = np.asarray(obs["cMo"])
        projected = camera.project(square @ c_m_o[:3, :3].T + c_m_o[:3, 3])
        reprojection.append(nearest_errors(projected, view.truth))
        translation.append(np.linalg.norm(c_m_o[:3, 3] - view.c_m_o[:3, 3]))
    report("tracking (track.TagTracker) corners", errors)
    mean, worst = report("tracking (track.TagTracker) pose reprojected", reprojection)
    print(f"tracking: tag position error max {1000 * max(translation):.2f} mm")
    assert mean < 0.3 and worst < 0.5
    assert max(translation) < 0.005


@pytest.fixture(scope="module")
def tracked_sequence(rendered, camera, tmp_path_factory):
    """``vigil track`` run on the rendered frames (PNG files plus an OpenCV camera file)."""
    import subprocess
    import sys

    folder = tmp_path_factory.mktemp("rendered")
    for k, view in enumerate(rendered):
        cv2.imwrite(str(folder / f"frame{k:02d}.png"), view.gray)
    c = camera.to_dict()
    (folder / "camera.yml").write_text(
        "%YAML:1.0\n---\n"
        f"image_width: {WIDTH}\nimage_height: {HEIGHT}\n"
        "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
        f"   data: [ {c['px']!r}, 0., {c['u0']!r}, 0., {c['py']!r}, {c['v0']!r}, 0., 0., 1. ]\n"
        "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n"
        "   data: [ 0., 0., 0., 0., 0. ]\n"
    )
    grid = vision.family_grid(FAMILY)
    size = 2 * HALF * grid["width_at_border"] / grid["total_width"]
    out = folder / "out"
    args = [
        sys.executable, "-m", "vigil", "track", str(folder / "frame*.png"),
        "--camera", str(folder / "camera.yml"), "--tags", FAMILY, "--tag-size", str(size),
        "-o", str(out / "track.json"), "--quiet",
    ]  # fmt: skip
    proc = subprocess.run(args, capture_output=True, text=True, check=False, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return json.loads((out / "track.json").read_text())


def test_vigil_track_json_corners_are_in_the_pixel_centre_convention(rendered, tracked_sequence):
    frames = tracked_sequence["frames"]
    assert len(frames) == len(rendered)
    camera = tracked_sequence["camera"]
    assert (camera["u0"], camera["v0"]) == (WIDTH / 2 - 0.5, HEIGHT / 2 - 0.5)
    errors = []
    for frame, view in zip(frames, rendered, strict=True):
        [det] = frame["detections"]
        errors.append(nearest_errors(det["corners"], view.truth))
    mean, worst = report("vigil track JSON", errors)
    assert mean < 0.3 and worst < 0.5


def line_offsets(drawn: np.ndarray, segments: np.ndarray, reach: float = 3.0) -> np.ndarray:
    """Where drawn lines are, relative to the true ``segments`` (M×2×2 pixels): along each
    segment (its middle 70 %), every half pixel, the centroid of the drawn intensity ``drawn``
    (H×W float, 0 where nothing is drawn) on the perpendicular within ±``reach`` px; returns
    the signed centroid offsets (px). Samples where nothing is drawn are ``nan``."""
    offsets = []
    steps = np.linspace(-reach, reach, int(8 * reach) + 1)
    for a, b in segments:
        length = np.linalg.norm(b - a)
        along = (b - a) / length
        normal = np.array([-along[1], along[0]])
        for t in np.arange(0.15 * length, 0.85 * length, 0.5):
            points = a + t * along + steps[:, None] * normal
            xy = points.astype(np.float32).reshape(1, -1, 2)
            weights = cv2.remap(drawn.astype(np.float32), xy[..., 0], xy[..., 1], cv2.INTER_LINEAR)
            weights = weights.ravel()
            total = weights.sum()
            offsets.append(float(weights @ steps / total) if total > 0 else np.nan)
    return np.asarray(offsets)


def green_ink(before_gray: np.ndarray, after_bgr: np.ndarray) -> np.ndarray:
    """How much of the overlay's green was drawn on each pixel (0 where nothing changed)."""
    before = cv2.cvtColor(before_gray, cv2.COLOR_GRAY2BGR).astype(float)
    diff = after_bgr.astype(float) - before
    return np.clip(diff[..., 1] - np.maximum(diff[..., 0], diff[..., 2]), 0, None)


def polygon_segments(corners: np.ndarray) -> np.ndarray:
    return np.stack([corners, np.roll(corners, -1, axis=0)], axis=1)


def test_overlay_draws_the_tag_where_the_truth_projects(rendered, tracked_sequence, camera):
    from vigil import overlay

    offsets = []
    for frame, view in zip(tracked_sequence["frames"], rendered, strict=True):
        # tag_size None: the outline only, without the pose's axes (the y axis is green too).
        drawn = overlay.draw_frame(view.gray, frame, camera, None)
        ink = green_ink(view.gray, drawn)
        o = line_offsets(ink, polygon_segments(view.truth))
        assert not np.isnan(o).any(), "every true edge has a drawn line along it"
        offsets.append(np.abs(o))
    mean, _ = report("overlay (overlay.draw_frame) tag outline, line offset", offsets)
    p95 = float(np.percentile(np.concatenate(offsets), 95))
    print(f"overlay tag outline: 95th percentile {p95:.3f} px")
    # The label drawn over the line near one corner skews a few samples (max ~0.7 px even
    # when the true corners themselves are drawn): the mean and the 95th percentile are the test.
    assert mean < 0.15 and p95 < 0.3


def test_overlay_draws_the_cao_wireframe_where_a_pinhole_projects_it():
    """The cube of ``mbt/cube.cao`` drawn at the pose of ``cube.0.pos`` through ViSP's parsing
    of the model: each true edge (the cube's 12 edges, projected here by a pinhole written out
    independently) has the drawn line on it."""
    from vigil import overlay
    from vigil._core import visp

    lines = overlay.load_model_lines(MBT / "cube.cao")
    assert lines.shape == (12, 2, 3)
    side = np.linalg.norm(lines[:, 1] - lines[:, 0], axis=1)
    assert np.allclose(side, 0.084)
    tracker = visp.ModelTracker(str(MBT / "cube.xml"), str(MBT / "cube.cao"), klt=False)
    gray = vision.load_gray(str(MBT / "cube/image0000.pgm"))
    tracker.init_from_pose_file(str(MBT / "cube.0.pos"), gray)
    c_m_o = np.asarray(tracker.pose())
    k = tracker.intrinsics()
    cam = _camera.Camera.from_visp(k["px"], k["py"], k["u0"], k["v0"])
    # The cube's edges from its side alone: corners differing in exactly one coordinate.
    s = 0.084
    corners = np.array([[-s * (i & 1), s * (i >> 1 & 1), s * (i >> 2 & 1)] for i in range(8)])
    edges = [(i, j) for i in range(8) for j in range(i + 1, 8) if (i ^ j).bit_count() == 1]
    pc = corners @ c_m_o[:3, :3].T + c_m_o[:3, 3]
    u = k["u0"] + k["px"] * pc[:, 0] / pc[:, 2]
    v = k["v0"] + k["py"] * pc[:, 1] / pc[:, 2]
    uv = np.stack([u, v], axis=1)
    truth = np.array([[uv[i], uv[j]] for i, j in edges])
    model = {"cMo": c_m_o, "lost": False, "projection_error": 0.0}
    record = {"index": 0, "detections": [], "lost": [], "model": model}
    blank = np.zeros_like(gray)
    drawn = overlay.draw_frame(blank, record, cam, None, cam, lines)
    ink = green_ink(blank, drawn)
    # The model's axes are drawn too (red, green, blue from the origin): skip the edges along
    # which the y axis (green) and the z axis (blue, drawn over it) run.
    along_axis = [n for n, (i, j) in enumerate(edges) if {i, j} in ({0, 2}, {0, 4})]
    o = line_offsets(ink, np.delete(truth, along_axis, axis=0))
    assert not np.isnan(o).any(), "every true edge has a drawn line along it"
    mean, _ = report("overlay (overlay.draw_frame) cube.cao wireframe, line offset", [np.abs(o)])
    p95 = float(np.percentile(np.abs(o), 95))
    print(f"overlay cube.cao wireframe: 95th percentile {p95:.3f} px")
    # Projected edges cross each other (hidden lines are drawn too), which skews the samples
    # near the crossings: the mean and the 95th percentile are the test.
    assert mean < 0.15 and p95 < 0.3
