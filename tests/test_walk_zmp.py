"""The multibody ZMP of ``vigil.walk``: exact on static poses (the CoM's ground projection) and
equal, along a walk, to the ZMP from the rate of change of the robot's momenta."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from vigil import walk

REPO = Path(__file__).resolve().parent.parent
MJCF = REPO / "datasets/robots/hrp2c/hrp2c.xml"
MODEL_JSON = REPO / "datasets/robots/hrp2c/hrp2c.model.json"


def com_ground_projection(q: np.ndarray) -> np.ndarray:
    model = mujoco.MjModel.from_xml_path(str(MJCF))
    data = mujoco.MjData(model)
    out = []
    for qq in q:
        data.qpos[:] = qq
        mujoco.mj_forward(model, data)
        out.append(data.subtree_com[1][:2].copy())
    return np.array(out)


def random_poses(n: int, seed: int) -> np.ndarray:
    """The home pose with every hinge moved randomly within its range and the pelvis moved,
    turned and tilted."""
    model = mujoco.MjModel.from_xml_path(str(MJCF))
    rng = np.random.default_rng(seed)
    home = model.key("home").qpos.copy()
    poses = []
    for _ in range(n):
        q = home.copy()
        q[:3] += rng.uniform(-1, 1, 3)
        axis = rng.normal(size=3)
        quat = np.zeros(4)
        mujoco.mju_axisAngle2Quat(quat, axis / np.linalg.norm(axis), rng.uniform(0, 0.5))
        q[3:7] = quat
        for j in range(1, model.njnt):
            lo, hi = model.jnt_range[j]
            q[model.jnt_qposadr[j]] = rng.uniform(lo, hi)
        poses.append(q)
    return np.array(poses)


def test_on_static_poses_the_zmp_is_the_com_ground_projection():
    q = random_poses(50, seed=4)
    result = walk.multibody_zmp(MJCF, q, 0.005, velocities=False)
    np.testing.assert_allclose(result["zmp"], com_ground_projection(q), atol=1e-9)
    model = mujoco.MjModel.from_xml_path(str(MJCF))
    weight = model.body_subtreemass[1] * -model.opt.gravity[2]
    np.testing.assert_allclose(result["force"], np.tile([0, 0, weight], (50, 1)), atol=1e-9)


def test_along_a_walk_inverse_dynamics_and_momentum_rates_give_the_same_zmp():
    from vigil._core import walk as core

    prints = [("left", 0.0, 0.095, 0.0), ("right", 0.0, -0.095, 0.0)]
    for i in range(4):
        prints.append(
            (
                "left" if i % 2 == 0 else "right",
                0.2 * (i + 1),
                0.095 * (1 if i % 2 == 0 else -1),
                0.0,
            )
        )
    w = core.track(prints, str(MODEL_JSON))
    q = w.arrays()["q"]
    by_inverse = walk.multibody_zmp(MJCF, q, 0.005)["zmp"]
    by_momentum = walk.momentum_zmp(MJCF, q, 0.005)
    gap = np.hypot(*(by_inverse - by_momentum)[2:-2].T)
    print(
        f"inverse dynamics vs momentum rates: max {gap.max() * 1e3:.3f} mm, median {np.median(gap) * 1e3:.4f} mm"
    )
    # both differentiate q numerically (second differences vs differences of first differences)
    assert np.median(gap) < 1e-4
    assert gap.max() < 5e-3
    # the multibody ZMP really differs from the cart-table one (legs and arms carry momentum)
    cart = w.arrays()["zmp"]
    assert np.abs(by_inverse - cart).max() > 0.01
