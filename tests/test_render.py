"""``vigil.render``: the OpenGL backend chosen (and refused) as documented, one GL context per
image size kept across frames, AprilTag panels that libapriltag finds again with the right id
and corner order, and camera poses in the optical frame that agree with MuJoCo and with where
MuJoCo draws things."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

from vigil import render, world
from vigil._core import vision

REPO = Path(__file__).resolve().parent.parent
MJCF = REPO / "datasets/robots/hrp2c/hrp2c.xml"
HEAD = "head_camera"


def run_python(code: str, **env_changes: str | None) -> subprocess.CompletedProcess:
    """Runs ``code`` in a fresh interpreter with the environment changed (None unsets)."""
    env = dict(os.environ)
    for key, value in env_changes.items():
        if value is None:
            env.pop(key, None)
        else:
            env[key] = value
    return subprocess.run(
        [sys.executable, "-c", code],
        check=False,
        capture_output=True,
        text=True,
        env=env,
        timeout=180,
    )


# A tag scene rendered and detected in a fresh interpreter; prints the backend as JSON.
_RENDER_A_TAG = """
import json
from vigil import render
info = render.gl_info()
import mujoco
from vigil._core import vision
spec = mujoco.MjSpec.from_string(
    '<mujoco><worldbody><camera name="eye" pos="0 0 0.6" fovy="60"/></worldbody></mujoco>'
)
render.add_tag(spec, name="tag", family="tag36h11", tag_id=5, size=0.16)
model = spec.compile()
with render.Renderer(model) as r:
    r.set_configuration(model.qpos0)
    image = r.camera("eye", size=(320, 240), gray=True).image
ids = [d["id"] for d in vision.detect_apriltags(image, family="tag36h11")]
print(json.dumps({"backend": info.backend, "by": info.chosen_by, "gl": info.renderer, "ids": ids}))
"""


def rendered_tag(**env) -> dict:
    out = run_python(_RENDER_A_TAG, **env)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_without_mujoco_gl_the_probe_picks_egl_here():
    got = rendered_tag(MUJOCO_GL=None, PYOPENGL_PLATFORM=None)
    assert (got["backend"], got["by"], got["ids"]) == ("egl", "probe", [5])
    assert got["gl"]


def test_osmesa_renders_when_forced():
    got = rendered_tag(MUJOCO_GL="osmesa", PYOPENGL_PLATFORM=None)
    assert (got["backend"], got["by"], got["ids"]) == ("osmesa", "MUJOCO_GL", [5])
    assert got["gl"]


def test_when_egl_is_broken_the_probe_falls_back_to_osmesa(tmp_path):
    # glvnd finds EGL drivers through vendor files; pointing it at none makes EGL fail.
    missing = str(tmp_path / "no-such-vendor.json")
    egl = run_python(
        "from vigil import render; print(render.probe('egl'))",
        __EGL_VENDOR_LIBRARY_FILENAMES=missing,
    )
    assert egl.returncode == 0, egl.stderr
    assert egl.stdout.startswith("(False,"), egl.stdout
    got = rendered_tag(
        MUJOCO_GL=None, PYOPENGL_PLATFORM=None, __EGL_VENDOR_LIBRARY_FILENAMES=missing
    )
    assert (got["backend"], got["by"], got["ids"]) == ("osmesa", "probe", [5])


@pytest.mark.parametrize(
    ("env", "message"),
    [
        ({"MUJOCO_GL": "vulkan"}, "MUJOCO_GL='vulkan' is not a backend vigil renders with"),
        ({"MUJOCO_GL": "disable"}, "MUJOCO_GL='disable' is not a backend vigil renders with"),
        (
            {"MUJOCO_GL": "egl", "PYOPENGL_PLATFORM": "osmesa"},
            "MUJOCO_GL='egl' but PYOPENGL_PLATFORM='osmesa'",
        ),
    ],
)
def test_a_backend_vigil_cannot_render_with_is_refused_by_name(env, message):
    out = run_python(
        "from vigil import render\nrender.select_backend()",
        **{"PYOPENGL_PLATFORM": None, **env},
    )
    assert out.returncode != 0
    assert "RenderError" in out.stderr and message in out.stderr, out.stderr


def test_a_mujoco_imported_first_keeps_its_backend():
    out = run_python(
        "import mujoco\nfrom vigil import render\ninfo = render.gl_info()\n"
        "print(info.backend, info.chosen_by)",
        MUJOCO_GL="osmesa",
        PYOPENGL_PLATFORM=None,
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["osmesa", "import"]


@pytest.fixture(scope="module")
def robot():
    """hrp2c with a mocap marker sphere and a tag panel 1.2 m ahead of the home-pose head
    camera, facing it, rolled 20° and turned 25° away."""
    # the robot on the floor and under the light of an empty world (its MJCF has neither)
    spec = world.build(None, robot=MJCF, start=(0.0, 0.0, 0.0), observer=False).spec
    marker = spec.worldbody.add_body(name="marker", mocap=True, pos=[5, 5, -5])
    marker.add_geom(
        type=mujoco.mjtGeom.mjGEOM_SPHERE,
        size=[0.012, 0, 0],
        rgba=[1, 0, 0, 1],
        contype=0,
        conaffinity=0,
    )
    home = mujoco.MjModel.from_xml_path(str(MJCF))
    data = mujoco.MjData(home)
    mujoco.mj_resetDataKeyframe(home, data, home.key("home").id)
    mujoco.mj_forward(home, data)
    cam = home.cam(HEAD).id
    eye = data.cam_xpos[cam]
    # tag frame (x right, y up as printed, z out of the face) facing the camera, which looks
    # along world +x: x = −y_world, y = +z_world, z = −x_world; then roll and turn it.
    facing = np.array([[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    roll, turn = np.radians(20.0), np.radians(25.0)
    rz = np.array([[np.cos(roll), -np.sin(roll), 0], [np.sin(roll), np.cos(roll), 0], [0, 0, 1]])
    ry = np.array([[np.cos(turn), 0, np.sin(turn)], [0, 1, 0], [-np.sin(turn), 0, np.cos(turn)]])
    rotation = facing @ ry @ rz
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, rotation.ravel())
    tags = {
        "tag36h11": (7, [1.2, 0.0, 0.0], 0.20),
        "tagStandard41h12": (12, [1.2, 0.30, 0.05], 0.12),
        "tag25h9": (3, [1.2, -0.30, -0.05], 0.14),
    }
    for family, (tag_id, offset, size) in tags.items():
        render.add_tag(
            spec,
            name=family,
            family=family,
            tag_id=tag_id,
            size=size,
            pos=(eye + offset).tolist(),
            quat=quat.tolist(),
        )
    model = world.compile_spec(spec)
    renderer = render.Renderer(model)
    mujoco.mj_resetDataKeyframe(model, renderer.data, model.key("home").id)
    renderer.set_configuration(renderer.data.qpos.copy())
    yield model, renderer, tags
    renderer.close()


def world_to_pixels(frame: render.CameraFrame, points: np.ndarray) -> np.ndarray:
    camera = frame.intrinsics()
    optical = (points - frame.position) @ frame.rotation  # rows: Rᵀ (p − t)
    return np.array([camera.project(p.tolist()) for p in optical])


@pytest.mark.parametrize("family", ["tag36h11", "tagStandard41h12", "tag25h9"])
def test_a_tag_panel_is_detected_with_its_id_and_corner_order(robot, family):
    model, renderer, tags = robot
    tag_id, _, size = tags[family]
    frame = renderer.camera(HEAD, gray=True)
    assert frame.image.shape == (240, 320) and frame.image.dtype == np.uint8
    found = [d for d in vision.detect_apriltags(frame.image, family=family)]
    assert [d["id"] for d in found] == [tag_id]
    geom = model.geom(family).id
    local = render.tag_corners(size)
    world = renderer.data.geom_xpos[geom] + local @ renderer.data.geom_xmat[geom].reshape(3, 3).T
    truth = world_to_pixels(frame, world)
    detected = np.asarray(found[0]["corners"], float)
    distance = np.linalg.norm(detected[:, None, :] - truth[None, :, :], axis=2)
    # corner i of the detection is the panel's corner i (libapriltag's order), not a rotation
    assert list(distance.argmin(axis=1)) == [0, 1, 2, 3], distance.round(1)
    # within a pixel whichever pixel convention the raw corners use (they differ by 0.5 px)
    worst = float(np.max(np.diag(distance)))
    print(f"\n{family} id {tag_id}: worst corner {worst:.2f} px from the projected panel")
    assert worst < 1.0


def test_a_tag_texture_written_to_a_file_survives_to_xml(tmp_path):
    spec = mujoco.MjSpec.from_string(
        '<mujoco><worldbody><camera name="eye" pos="0 0 0.5" fovy="60"/></worldbody></mujoco>'
    )
    render.add_tag(
        spec,
        name="panel",
        family="tag16h5",
        tag_id=9,
        size=0.12,
        texture_file=tmp_path / "panel.png",
    )
    world = tmp_path / "world.xml"
    world.write_text(spec.to_xml())
    model = mujoco.MjModel.from_xml_path(str(world))
    with render.Renderer(model) as r:
        r.set_configuration(model.qpos0)
        image = r.camera("eye", size=(320, 240), gray=True).image
    assert [d["id"] for d in vision.detect_apriltags(image, family="tag16h5")] == [9]


def test_tag_textures_are_libapriltags_images_scaled_by_whole_cells():
    cells = vision.tag_image("tag36h11", 7)
    texture = render.tag_texture("tag36h11", 7, cell_px=5)
    assert texture.shape == (50, 50, 3) and texture.dtype == np.uint8
    np.testing.assert_array_equal(texture[2::5, 2::5, 0], cells)
    np.testing.assert_array_equal(texture[..., 0], texture[..., 2])
    with pytest.raises(ValueError, match="tag36h11"):
        render.tag_texture("tag36h11", 100000)
    with pytest.raises(ValueError):
        render.tag_texture("tag99h99", 0)


def test_frames_reuse_one_gl_context_per_size(robot):
    model, renderer, _ = robot
    q0 = renderer.data.qpos.copy()
    neck = model.jnt_qposadr[model.joint("neck_yaw").id]
    images, contexts = [], []
    try:
        for angle in (0.0, 0.2, 0.4):
            q = q0.copy()
            q[neck] = angle
            renderer.set_configuration(q)
            images.append(renderer.camera(HEAD).image)
            contexts.append(renderer.contexts[(320, 240)])
        assert list(renderer.contexts) == [(320, 240)]
        assert contexts[0] is contexts[1] is contexts[2]
        assert images[0].shape == (240, 320, 3)
        assert np.abs(images[0].astype(int) - images[2]).mean() > 1.0  # the head turned
        small = renderer.camera(HEAD, size=(160, 120))
        assert small.image.shape == (120, 160, 3)
        assert set(renderer.contexts) == {(320, 240), (160, 120)}
        assert renderer.contexts[(320, 240)] is contexts[0]
    finally:
        renderer.set_configuration(q0)


def test_shadows_are_off_unless_asked_and_the_model_keeps_its_buffer_settings():
    model = mujoco.MjModel.from_xml_path(str(MJCF))
    before = (model.vis.global_.offwidth, model.vis.global_.offheight, model.vis.quality.offsamples)
    shadow = mujoco.mjtRndFlag.mjRND_SHADOW
    with render.Renderer(model, offsamples=0) as plain, render.Renderer(model, shadows=True) as lit:
        plain.set_configuration(model.qpos0)
        lit.set_configuration(model.qpos0)
        plain.camera(HEAD, size=(64, 48))
        lit.camera(HEAD, size=(64, 48))
        assert plain.contexts[(64, 48)].scene.flags[shadow] == 0
        assert lit.contexts[(64, 48)].scene.flags[shadow] == 1
    after = (model.vis.global_.offwidth, model.vis.global_.offheight, model.vis.quality.offsamples)
    assert after == before
    with pytest.raises(ValueError, match="offsamples"):
        render.Renderer(model, offsamples=-1)


def test_unknown_cameras_and_sizes_are_refused_by_name(robot):
    _, renderer, _ = robot
    with pytest.raises(render.RenderError, match="no camera named 'nose'.*head_camera"):
        renderer.camera("nose")
    with pytest.raises(render.RenderError, match="0x240"):
        renderer.camera(HEAD, size=(0, 240))
    with pytest.raises(ValueError, match=r"q: expected shape \(37,\)"):
        renderer.set_configuration(np.zeros(30))


def test_the_head_camera_pose_is_mujocos_in_the_optical_convention(robot):
    model, renderer, _ = robot
    q0 = renderer.data.qpos.copy()
    q = q0.copy()
    q[:3] += [0.3, -0.2, 0.0]
    for joint, angle in (("neck_yaw", 0.4), ("neck_pitch", 0.3), ("chest_yaw", -0.2)):
        q[model.jnt_qposadr[model.joint(joint).id]] = angle
    try:
        renderer.set_configuration(q)
        frame = renderer.camera(HEAD)
        check = mujoco.MjData(model)
        check.qpos[:] = q
        check.mocap_pos[:] = renderer.data.mocap_pos
        mujoco.mj_forward(model, check)
        cam = model.cam(HEAD).id
        xmat = check.cam_xmat[cam].reshape(3, 3)
        np.testing.assert_allclose(frame.position, check.cam_xpos[cam], atol=1e-12)
        # optical x = MuJoCo camera x (right); y = −MuJoCo y (MuJoCo's is up); z = −MuJoCo z
        # (a MuJoCo camera looks along its −z)
        np.testing.assert_allclose(frame.rotation[:, 0], xmat[:, 0], atol=1e-12)
        np.testing.assert_allclose(frame.rotation[:, 1], -xmat[:, 1], atol=1e-12)
        np.testing.assert_allclose(frame.rotation[:, 2], -xmat[:, 2], atol=1e-12)
        np.testing.assert_allclose(frame.rotation.T @ frame.rotation, np.eye(3), atol=1e-12)
        assert np.linalg.det(frame.rotation) == pytest.approx(1.0, abs=1e-12)
        np.testing.assert_allclose(frame.pose()[:3, 3], frame.position)
        assert (frame.width, frame.height) == (320, 240)
        assert frame.fovy == pytest.approx(np.radians(model.cam_fovy[cam]), abs=0)
        # where MuJoCo draws a marker placed in the optical frame is where the camera model
        # projects it: x right, y down, z forward, seen in the image
        worst = 0.0
        for point in ([0.0, 0.0, 1.0], [0.25, -0.15, 1.2], [-0.3, 0.2, 0.9]):
            renderer.data.mocap_pos[0] = frame.position + frame.rotation @ np.array(point)
            renderer.set_configuration(q)
            image = renderer.camera(HEAD).image
            red = (image[..., 0] > 150) & (image[..., 1] < 80) & (image[..., 2] < 80)
            rows, cols = np.nonzero(red)
            assert red.sum() > 10
            u, v = frame.intrinsics().project(point)
            worst = max(worst, abs(cols.mean() - u), abs(rows.mean() - v))
        print(
            f"\nhead camera marker centroids vs the optical-frame projection: worst {worst:.3f} px"
        )
        assert worst < 0.5
    finally:
        renderer.data.mocap_pos[0] = [5, 5, -5]
        renderer.set_configuration(q0)
