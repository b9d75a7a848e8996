"""One stack-of-tasks control step on hrp2c: vigil (Rust) against the same stack written with
Pinocchio + NumPy, in the same run.

The stack (both sides): (1) ``left_foot``/``right_foot`` 6-D poses + 3-D CoM, rate 10 /s,
damping 1e-3; (2) 5 image points seen by ``head_camera`` (10 rows, point interaction matrices
times the optical-frame camera Jacobian), 5 /s, 1e-2; (3) joint limits (buffer 0.05 rad, rows
active inside the buffer only), 10 /s, 1e-2; (4) the half-sitting posture, 1 /s, 1e-2 — solved
by eq. (7) (damped inverse for the velocity, exact rank-truncated projector; the last level by
the damped normal equations). A step is forward kinematics + every error and Jacobian + the
solve, at a fixed configuration.

First both sides are checked to give the same q̇ (Pinocchio's free-flyer velocity is in the base
frame; it is rotated into MuJoCo's world-frame layout for the comparison), then timed: Rust in a
loop inside Rust (``SotBenchmark.time_steps``), Rust called from Python once per step, and
Pinocchio + NumPy, in alternating rounds; medians are reported.

    .venv/bin/python bench/sot_vs_pinocchio.py [--rounds 5] [--json OUT.json]
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin

from vigil._core import walk as core

REPO = Path(__file__).resolve().parent.parent
MJCF = REPO / "datasets/robots/hrp2c/hrp2c.xml"
MODEL_JSON = REPO / "datasets/robots/hrp2c/hrp2c.model.json"
RANK_TOLERANCE = 1e-6
LEVELS = ((10.0, 1e-3), (5.0, 1e-2), (10.0, 1e-2), (1.0, 1e-2))  # (rate, damping)
MARGIN = 0.05


def pinocchio_model(mj: mujoco.MjModel) -> tuple[pin.Model, int]:
    """Pinocchio's model of the MJCF with MuJoCo's compiled inertias (Pinocchio's parser does
    not derive them from the geoms) and a frame for the head camera's OpenCV/ViSP optical
    frame; returns it and that frame's id."""
    model = pin.buildModelFromMJCF(str(MJCF))
    for j in range(1, model.njoints):
        body = mj.jnt_bodyid[j - 1]
        frame = model.frames[model.getFrameId(mj.body(body).name, pin.FrameType.BODY)]
        assert frame.parentJoint == j
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, mj.body_iquat[body])
        r = frame.placement.rotation @ rot.reshape(3, 3)
        lever = frame.placement.act(mj.body_ipos[body])
        model.inertias[j] = pin.Inertia(
            float(mj.body_mass[body]), lever, r @ np.diag(mj.body_inertia[body]) @ r.T
        )
    cam = mj.camera("head_camera")
    head = model.frames[model.getFrameId(mj.body(cam.bodyid[0]).name, pin.FrameType.BODY)]
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, cam.quat)
    body_camera = pin.SE3(rot.reshape(3, 3) @ np.diag([1.0, -1.0, -1.0]), cam.pos.copy())
    frame = pin.Frame(
        "head_camera_optical",
        head.parentJoint,
        head.placement * body_camera,
        pin.FrameType.OP_FRAME,
    )
    return model, model.addFrame(frame)


def to_pinocchio(q: np.ndarray) -> np.ndarray:
    """MuJoCo qpos (free-joint quaternion w, x, y, z) → Pinocchio q (x, y, z, w)."""
    out = q.copy()
    out[3:7] = q[[4, 5, 6, 3]]
    return out


def interaction_rows(p: np.ndarray) -> np.ndarray:
    x, y, iz = p[0] / p[2], p[1] / p[2], 1.0 / p[2]
    return np.array(
        [[-iz, 0.0, x * iz, x * y, -(1 + x * x), y], [0.0, -iz, y * iz, 1 + y * y, -x * y, -x]]
    )


class PinocchioStack:
    """The benchmark stack with Pinocchio's kinematics and NumPy's linear algebra."""

    def __init__(self, mj, feet, com, points, desired):
        self.model, self.camera = pinocchio_model(mj)
        self.data = self.model.createData()
        self.feet = [self.model.getFrameId(n) for n in ("left_foot", "right_foot")]
        self.targets = [pin.XYZQUATToSE3(np.r_[f[:3], f[4:7], f[3]]) for f in feet]
        self.com, self.points, self.desired = com, points, desired
        self.home = to_pinocchio(mj.key("home").qpos)
        self.joints = []  # (idx_q, idx_v, lo, hi)
        for j in range(2, self.model.njoints):
            jm = self.model.joints[j]
            lo, hi = mj.jnt_range[j - 1]
            self.joints.append((jm.idx_q, jm.idx_v, lo, hi))
        self.nv = self.model.nv

    def levels(self, q: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        model, data = self.model, self.data
        pin.computeJointJacobians(model, data, q)  # also the forward kinematics
        pin.updateFramePlacements(model, data)
        rows_e, rows_j = [], []
        for fid, target in zip(self.feet, self.targets, strict=True):
            pose = data.oMf[fid]
            rows_e.append(
                np.r_[
                    pose.translation - target.translation,
                    pin.log3(pose.rotation @ target.rotation.T),
                ]
            )
            rows_j.append(pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED))
        c = pin.centerOfMass(model, data, q, False)
        rows_e.append(c - self.com)
        rows_j.append(pin.jacobianCenterOfMass(model, data, q, False))
        top = (np.concatenate(rows_e), np.vstack(rows_j))

        cam = data.oMf[self.camera]
        jc = pin.getFrameJacobian(model, data, self.camera, pin.LOCAL)
        ge, gj = np.empty(10), np.empty((10, self.nv))
        for i, (point, want) in enumerate(zip(self.points, self.desired, strict=True)):
            p = cam.actInv(point)
            ge[2 * i : 2 * i + 2] = p[:2] / p[2] - want
            gj[2 * i : 2 * i + 2] = interaction_rows(p) @ jc

        n = len(self.joints)
        le, lj = np.zeros(n), np.zeros((n, self.nv))
        pe, pj = np.empty(n), np.zeros((n, self.nv))
        for r, (iq, iv, lo, hi) in enumerate(self.joints):
            m = min(MARGIN, 0.5 * (hi - lo))
            if q[iq] > hi - m:
                le[r], lj[r, iv] = q[iq] - (hi - m), 1.0
            elif q[iq] < lo + m:
                le[r], lj[r, iv] = q[iq] - (lo + m), 1.0
            pe[r], pj[r, iv] = q[iq] - self.home[iq], 1.0
        return [top, (ge, gj), (le, lj), (pe, pj)]

    def solve(self, q: np.ndarray) -> np.ndarray:
        """q̇ in Pinocchio's velocity layout (eq. 7, as ``vigil_wholebody::sot::Stack``)."""
        levels = self.levels(q)
        qdot = np.zeros(self.nv)
        projector = np.eye(self.nv)
        last = len(levels) - 1
        for i, ((e, jac), (rate, damping)) in enumerate(zip(levels, LEVELS, strict=True)):
            active = np.any(jac != 0.0, axis=1)
            if not active.any():
                continue
            e, jac = e[active], jac[active]
            residual = -rate * e - jac @ qdot
            projected = jac @ projector
            if i == last:
                gram = projected @ projected.T + damping**2 * np.eye(len(e))
                step = projected.T @ np.linalg.solve(gram, residual)
            else:
                u, s, vt = np.linalg.svd(projected, full_matrices=False)
                keep = s > RANK_TOLERANCE * s[0]
                u, s, vt = u[:, keep], s[keep], vt[keep]
                step = vt.T @ ((s / (s * s + damping**2)) * (u.T @ residual))
                projector = projector - projector @ (vt.T @ vt)
            qdot = qdot + step
        return qdot


def configuration(mj: mujoco.MjModel) -> np.ndarray:
    """The half-sitting pose, shifted and turned, with arm and neck joints moved so that a few
    sit inside the joint-limit buffer (the limit level has active rows)."""
    q = mj.key("home").qpos.copy()
    q[:3] += [0.1, -0.05, 0.01]
    turn = np.zeros(4)
    mujoco.mju_axisAngle2Quat(
        turn, np.array([0.1, 0.2, 1.0]) / np.linalg.norm([0.1, 0.2, 1.0]), 0.3
    )
    q[3:7] = turn
    rng = np.random.default_rng(3)
    for j in range(1, mj.njnt):
        lo, hi = mj.jnt_range[j]
        a = mj.jnt_qposadr[j]
        q[a] = np.clip(q[a] + rng.uniform(-0.1, 0.1), lo, hi)
    for name, side in (("right_elbow", 1), ("neck_pitch", 1), ("left_wrist_roll", -1)):
        j = mj.joint(name).id
        lo, hi = mj.jnt_range[j]
        q[mj.jnt_qposadr[j]] = hi - 0.02 if side > 0 else lo + 0.02
    return q


def targets(mj: mujoco.MjModel, q: np.ndarray):
    """Feet and CoM targets a few mm and mrad from the pose; 5 points 2 m ahead of the camera
    and desired image points 0.02 (normalised) from where they project."""
    data = mujoco.MjData(mj)
    data.qpos[:] = q
    mujoco.mj_forward(mj, data)
    feet = []
    for i, site in enumerate(("left_foot", "right_foot")):
        quat, turn, out = np.zeros(4), np.zeros(4), np.zeros(4)
        mujoco.mju_mat2Quat(quat, data.site(site).xmat)
        mujoco.mju_axisAngle2Quat(turn, np.array([1.0, -1.0, 0.5]) / 1.5, 0.01 * (i + 1))
        mujoco.mju_mulQuat(out, turn, quat)
        feet.append(np.r_[data.site(site).xpos + [0.004, -0.003 * (i + 1), 0.002], out])
    com = data.subtree_com[1] + [0.005, 0.003, -0.004]
    cam = data.cam("head_camera")
    r_optical = cam.xmat.reshape(3, 3) @ np.diag([1.0, -1.0, -1.0])
    offsets = np.array([[0, 0], [0.3, 0.2], [-0.3, 0.2], [0.3, -0.2], [-0.3, -0.25]])
    points = np.array(
        [cam.xpos + r_optical @ np.r_[2.0 * o, 2.0 + 0.1 * k] for k, o in enumerate(offsets)]
    )
    seen = np.array([r_optical.T @ (p - cam.xpos) for p in points])
    desired = seen[:, :2] / seen[:, 2:] + [0.02, -0.015]
    return np.array(feet), com, points, desired


def timed(fn, iterations: int) -> float:
    start = time.perf_counter()
    for _ in range(iterations):
        fn()
    return (time.perf_counter() - start) / iterations


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--json", type=Path, help="write the numbers here too")
    args = p.parse_args(argv)

    mj = mujoco.MjModel.from_xml_path(str(MJCF))
    q = configuration(mj)
    feet, com, points, desired = targets(mj, q)
    rust = core.SotBenchmark(str(MODEL_JSON), feet, com, points, desired)
    stack = PinocchioStack(mj, feet, com, points, desired)
    qp = to_pinocchio(q)

    # Same model, same tasks: errors, then q̇.
    qdot_rust = rust.solve(q)
    levels = stack.levels(qp)
    error_gap = max(np.abs(rust.error(i) - e).max() for i, (e, _) in enumerate(levels))
    active_limits = int(np.count_nonzero(np.any(levels[2][1] != 0, axis=1)))
    qdot_pin = stack.solve(qp)
    rotation = np.zeros(9)
    mujoco.mju_quat2Mat(rotation, q[3:7])
    qdot_pin_mj = qdot_pin.copy()
    qdot_pin_mj[:3] = rotation.reshape(3, 3) @ qdot_pin[:3]
    gap = np.abs(qdot_rust - qdot_pin_mj).max()
    scale = np.abs(qdot_rust).max()
    print(f"task errors agree to {error_gap:.2e}; {active_limits} joint-limit rows active")
    print(f"q̇ agrees to {gap:.2e} (|q̇|max {scale:.3f}, relative {gap / scale:.2e})")
    if not gap <= 1e-8 * max(scale, 1.0):
        print("vigil and Pinocchio disagree: not timing", file=sys.stderr)
        return 1

    inner = 20000
    rounds = {
        "rust_in_rust": [],
        "rust_from_python": [],
        "pinocchio_numpy": [],
        "pinocchio_kinematics": [],
    }
    for _ in range(args.rounds):
        rounds["rust_in_rust"].append(rust.time_steps(q, inner))
        rounds["rust_from_python"].append(timed(lambda: rust.solve(q), 5000))
        rounds["pinocchio_numpy"].append(timed(lambda: stack.solve(qp), 500))
        rounds["pinocchio_kinematics"].append(timed(lambda: stack.levels(qp), 500))
    med = {k: float(np.median(v)) for k, v in rounds.items()}
    mins = {k: float(np.min(v)) for k, v in rounds.items()}
    print(f"\nper step, median (min) of {args.rounds} alternating rounds:")
    for key, label in (
        ("rust_in_rust", "vigil, loop inside Rust"),
        ("rust_from_python", "vigil, one Python call per step"),
        ("pinocchio_numpy", "Pinocchio + NumPy"),
        ("pinocchio_kinematics", "  of which Pinocchio kinematics + task rows"),
    ):
        print(f"  {label:45s} {1e6 * med[key]:9.1f} µs ({1e6 * mins[key]:.1f})")
    ratio = med["pinocchio_numpy"] / med["rust_in_rust"]
    ratio_py = med["pinocchio_numpy"] / med["rust_from_python"]
    print(
        f"Pinocchio + NumPy / vigil: {ratio:.1f}× (loop in Rust), {ratio_py:.1f}× (called from Python)"
    )
    if args.json:
        args.json.write_text(
            json.dumps(
                {
                    "machine": platform.processor() or platform.machine(),
                    "pinocchio": pin.__version__,
                    "qdot_gap": float(gap),
                    "median_s": med,
                    "min_s": mins,
                    "ratio": ratio,
                    "ratio_from_python": ratio_py,
                },
                indent=1,
            )
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
