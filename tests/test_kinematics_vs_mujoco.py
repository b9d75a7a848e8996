"""Rust kinematics (vigil._core.wholebody) against MuJoCo, the oracle, on the hrp2c model.

At 200 random configurations (random free-joint position, uniformly random unit quaternion,
every hinge uniformly within its limits): body, site and camera positions and orientations
(``mj_kinematics``, ``mj_camlight`` for cameras), site/body/camera Jacobians (``mj_jacSite``,
``mj_jacBody``, ``mj_jac``), the robot's CoM (``subtree_com`` of the root body after ``mj_comPos``) and its Jacobian
(``mj_jacSubtreeCom`` on the root body) agree to 1e-9. Run with ``-s`` to see the max errors.
The same holds at 50 configurations of a variant of the model whose joints leave the
axis-aligned hinges' fast road (skew, negated and offset hinge axes, a slide joint).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

from vigil import robot
from vigil._core import wholebody

MJCF = Path(__file__).resolve().parent.parent / "datasets/robots/hrp2c/hrp2c.xml"
CONFIGS = 200
TOL = 1e-9


@pytest.fixture(scope="module")
def paths():
    return MJCF, robot.json_path(MJCF)


@pytest.fixture(scope="module")
def models(paths):
    mjcf, exported = paths
    return mujoco.MjModel.from_xml_path(str(mjcf)), wholebody.Model.load(str(exported))


def random_configuration(m: mujoco.MjModel, rng: np.random.Generator) -> np.ndarray:
    q = m.qpos0.copy()
    for j in range(m.njnt):
        a = m.jnt_qposadr[j]
        if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
            q[a : a + 3] = rng.uniform(-1.0, 1.0, 3)
            quat = rng.normal(size=4)
            q[a + 3 : a + 7] = quat / np.linalg.norm(quat)
        else:
            q[a] = rng.uniform(*m.jnt_range[j])
    return q


def kinematic_errors(m: mujoco.MjModel, ours, configs: int, seed: int) -> dict[str, float]:
    """Largest absolute difference per quantity over ``configs`` random configurations."""
    d = mujoco.MjData(m)
    root = m.body(ours.root_body).id
    rng = np.random.default_rng(seed)
    errors: dict[str, float] = {}

    def record(name: str, a, b) -> None:
        errors[name] = max(errors.get(name, 0.0), float(np.max(np.abs(np.asarray(a) - b))))

    jacp, jacr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
    for _ in range(configs):
        q = random_configuration(m, rng)
        d.qpos[:] = q
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_camlight(m, d)
        fk = ours.fk(q)
        record("body position", fk["xpos"], d.xpos)
        record("body rotation", fk["xmat"], d.xmat.reshape(-1, 3, 3))
        record("body quaternion", fk["xquat"], d.xquat)
        record("body CoM", fk["xipos"], d.xipos)
        record("site position", fk["site_xpos"], d.site_xpos)
        record("site rotation", fk["site_xmat"], d.site_xmat.reshape(-1, 3, 3))
        record("camera position", fk["cam_xpos"], d.cam_xpos)
        record("camera rotation", fk["cam_xmat"], d.cam_xmat.reshape(-1, 3, 3))
        record("robot CoM", fk["com"], d.subtree_com[root])
        record("robot CoM", ours.com(q), d.subtree_com[root])
        for s in range(m.nsite):
            mujoco.mj_jacSite(m, d, jacp, jacr, s)
            record("site Jacobian", ours.jac_site(q, m.site(s).name), np.vstack([jacp, jacr]))
        for b in (root, m.body("head").id, m.body("left_foot_link").id):
            mujoco.mj_jacBody(m, d, jacp, jacr, b)
            record("body Jacobian", ours.jac_body(q, m.body(b).name), np.vstack([jacp, jacr]))
        for c in range(m.ncam):
            mujoco.mj_jac(m, d, jacp, jacr, d.cam_xpos[c], m.cam_bodyid[c])
            record("camera Jacobian", ours.jac_camera(q, m.cam(c).name), np.vstack([jacp, jacr]))
            optical = d.cam_xmat[c].reshape(3, 3) @ np.diag([1.0, -1.0, -1.0])
            record(
                "camera Jacobian",
                ours.jac_camera_optical(q, m.cam(c).name),
                np.vstack([optical.T @ jacp, optical.T @ jacr]),
            )
        jac_com = np.zeros((3, m.nv))
        mujoco.mj_jacSubtreeCom(m, d, jac_com, root)
        record("CoM Jacobian", ours.jac_com(q), jac_com)
    return errors


@pytest.fixture(scope="module")
def max_errors(models):
    """Largest absolute difference per quantity over all configurations."""
    m, ours = models
    errors = kinematic_errors(m, ours, CONFIGS, 2026)
    print("\nmax |Rust - MuJoCo| over", CONFIGS, "random configurations:")
    for name, value in errors.items():
        print(f"  {name:16s} {value:.2e}")
    return errors


def test_joints_off_the_axis_aligned_road_match_mujoco(tmp_path):
    """hrp2c's hinges all sit at their body's origin about a coordinate axis, which the Rust
    forward kinematics handles by turning rotation matrices directly; every other joint takes
    MuJoCo's road. A variant of the model exercises that road: skew and negated hinge axes,
    hinges off their body's origin, and a second (slide) joint in the head."""
    spec = mujoco.MjSpec.from_file(str(MJCF))
    skew = np.array([1.0, 0.3, -0.2]) / np.linalg.norm([1.0, 0.3, -0.2])
    for k, joint in enumerate(j for j in spec.joints if j.type == mujoco.mjtJoint.mjJNT_HINGE):
        if k % 3 == 0:
            joint.axis = np.roll(skew, k)
        elif k % 3 == 1:
            joint.axis = -np.asarray(joint.axis)
        if k % 4 == 0:
            joint.pos = [0.01, -0.02, 0.015]
    head = spec.body("head")
    head.add_joint(
        name="head_slide",
        type=mujoco.mjtJoint.mjJNT_SLIDE,
        axis=[0.0, 0.6, 0.8],
        range=[-0.05, 0.05],
    )
    m = spec.compile()
    path = tmp_path / "variant.model.json"
    path.write_text(robot.to_json(robot.export_model(m, source=str(MJCF), name="variant")))
    errors = kinematic_errors(m, wholebody.Model.load(str(path)), 50, 7)
    worst = {name: value for name, value in errors.items() if value >= TOL}
    assert not worst, worst


@pytest.mark.parametrize(
    "quantity",
    [
        "body position",
        "body rotation",
        "body quaternion",
        "body CoM",
        "site position",
        "site rotation",
        "camera position",
        "camera rotation",
    ],
)
def test_frame_poses_match_mj_kinematics(max_errors, quantity):
    assert max_errors[quantity] < TOL


@pytest.mark.parametrize("quantity", ["site Jacobian", "body Jacobian", "camera Jacobian"])
def test_frame_jacobians_match_mujoco(max_errors, quantity):
    assert max_errors[quantity] < TOL


def test_robot_com_matches_the_root_subtree_com(max_errors):
    assert max_errors["robot CoM"] < TOL


def test_com_jacobian_matches_mj_jacsubtreecom_on_the_root_body(max_errors):
    assert max_errors["CoM Jacobian"] < TOL


def test_optical_frame_is_the_mujoco_camera_frame_turned_about_x(models):
    m, ours = models
    fk = ours.fk(ours.keyframe("home"))
    c = m.cam("head_camera").id
    np.testing.assert_allclose(
        fk["cam_optical_xmat"][c], fk["cam_xmat"][c] @ np.diag([1.0, -1.0, -1.0]), atol=1e-15
    )
    # In the home pose the head camera looks ahead (+x) with image "down" towards the floor.
    np.testing.assert_allclose(fk["cam_optical_xmat"][c][:, 2], [1.0, 0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(fk["cam_optical_xmat"][c][:, 1], [0.0, 0.0, -1.0], atol=1e-9)


def test_a_non_unit_free_joint_quaternion_is_normalised_as_mujoco_does(models):
    m, ours = models
    d = mujoco.MjData(m)
    q = random_configuration(m, np.random.default_rng(7))
    q[3:7] *= 3.7
    d.qpos[:] = q
    mujoco.mj_kinematics(m, d)
    np.testing.assert_allclose(ours.fk(q)["site_xpos"], d.site_xpos, rtol=0, atol=TOL)


_RENDER_MARKER = """
import json, sys
from vigil.render import select_backend
select_backend()
import mujoco
import numpy as np
from vigil import world
mjcf, qpos, marker = sys.argv[1], json.loads(sys.argv[2]), json.loads(sys.argv[3])
# the robot on the floor and under the light of an empty world (its MJCF has neither)
spec = world.build(None, robot=mjcf, start=(0.0, 0.0, 0.0), observer=False).spec
spec.worldbody.add_geom(
    type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.015, 0, 0], pos=marker, rgba=[1, 0, 0, 1]
)
m = world.compile_spec(spec)
d = mujoco.MjData(m)
d.qpos[:] = qpos
mujoco.mj_forward(m, d)
renderer = mujoco.Renderer(m, 240, 320)
renderer.update_scene(d, camera="head_camera")
image = renderer.render()
renderer.close()
red = (image[..., 0] > 150) & (image[..., 1] < 80) & (image[..., 2] < 80)
rows, cols = np.nonzero(red)
print(json.dumps([float(cols.mean()), float(rows.mean()), int(red.sum())]))
"""


def test_head_camera_optical_frame_projects_where_mujoco_renders(models):
    """A small red sphere placed from the Rust optical frame lands, in MuJoCo's 320x240 render
    of head_camera, at the pinhole projection u = cx + f x/z, v = cy + f y/z with
    f = (H/2)/tan(fovy/2) and (cx, cy) = ((W-1)/2, (H-1)/2) (pixel-centre convention)."""
    m, ours = models
    q = ours.keyframe("home")
    q[:3] += [0.3, -0.2, 0.0]
    for name, angle in [("neck_yaw", 0.4), ("neck_pitch", 0.3), ("chest_yaw", -0.2)]:
        q[m.jnt_qposadr[m.joint(name).id]] = angle
    fk = ours.fk(q)
    c = m.cam("head_camera").id
    rotation, centre = fk["cam_optical_xmat"][c], fk["cam_xpos"][c]
    f = 120.0 / np.tan(np.radians(30.0))
    worst = 0.0
    for point in ([0.0, 0.0, 1.0], [0.25, -0.15, 1.2], [-0.3, 0.2, 0.9]):
        marker = centre + rotation @ np.array(point)
        out = subprocess.run(
            [
                sys.executable,
                "-c",
                _RENDER_MARKER,
                str(MJCF),
                json.dumps(q.tolist()),
                json.dumps(marker.tolist()),
            ],
            check=True,
            capture_output=True,
            text=True,
            timeout=120,
        )
        u, v, pixels = json.loads(out.stdout.strip().splitlines()[-1])
        expected = (159.5 + f * point[0] / point[2], 119.5 + f * point[1] / point[2])
        assert pixels > 10
        worst = max(worst, abs(u - expected[0]), abs(v - expected[1]))
    print(f"\nhead camera: marker centroid vs pinhole projection, worst {worst:.3f} px")
    assert worst < 0.5


def test_committed_json_is_what_the_exporter_writes_now(paths):
    mjcf, exported = paths
    assert json.loads(exported.read_text()) == robot.export(mjcf), (
        f"{exported} is stale: run `.venv/bin/python -m vigil.robot export {mjcf}`"
    )


def test_model_summary_matches_mujoco(models):
    m, ours = models
    assert (ours.nq, ours.nv) == (m.nq, m.nv)
    assert ours.root_body == "pelvis"
    assert ours.mass == pytest.approx(m.body_subtreemass[m.body("pelvis").id], abs=1e-12)
    assert ours.sole == (0.24, 0.14)
    assert ours.site_names == [m.site(s).name for s in range(m.nsite)]


def test_a_missing_model_file_raises_oserror_naming_it(tmp_path):
    with pytest.raises(OSError, match="nowhere.json: cannot read"):
        wholebody.Model.load(str(tmp_path / "nowhere.json"))


def test_a_configuration_of_the_wrong_length_is_refused(models):
    _, ours = models
    with pytest.raises(ValueError, match="q: expected 37, got 30"):
        ours.fk(np.zeros(30))


def test_an_unknown_site_is_named(models):
    _, ours = models
    with pytest.raises(ValueError, match='no site named "nose"'):
        ours.jac_site(ours.keyframe("home"), "nose")
