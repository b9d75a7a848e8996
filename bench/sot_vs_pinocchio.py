"""One stack-of-tasks control step on hrp2c: vigil (Rust) against the same stack in C++
(Pinocchio's C++ API + Eigen, ``bench/sot_cpp/sot_pinocchio.cpp``) and with Pinocchio + NumPy,
in the same run.

The stack (every side): (1) ``left_foot``/``right_foot`` 6-D poses + 3-D CoM, rate 10 /s,
damping 1e-3; (2) 5 image points seen by ``head_camera`` (10 rows, point interaction matrices
times the optical-frame camera Jacobian), 5 /s, 1e-2; (3) joint limits (one-sided velocity
bounds −λ(q − lo') ≤ q̇ ≤ λ(hi' − q), lo', hi' 0.05 rad inside the range, a row active only
where the solution without it violates its bound: an active set rebuilt each step), 10 /s, 1e-2; (4) the half-sitting posture, 1 /s, 1e-2 — solved
by eq. (7) (damped inverse for the velocity, exact rank-truncated projector; the last level by
the damped normal equations). A step is forward kinematics + every error and Jacobian + the
solve, at a fixed configuration. Pinocchio's model is the MJCF with MuJoCo's compiled inertias;
the C++ side gets them, the configuration and the targets from a problem file this script
writes (``write_problem``).

First every side is checked to give vigil's task errors and q̇ (Pinocchio's free-flyer velocity
is in the base frame; it is rotated into MuJoCo's world-frame layout for the comparison), then
timed in alternating rounds: vigil in a loop inside Rust (``SotBenchmark.time_steps``), the C++
baseline in a loop inside C++ (built with and without ``-march=native``, QR and SVD variants),
vigil called from Python once per step, and Pinocchio + NumPy; medians are reported.

    bench/sot_cpp/build.sh                  # once (make bench does both)
    .venv/bin/python bench/sot_vs_pinocchio.py [--rounds 5] [--json OUT.json]
"""

from __future__ import annotations

import argparse
import json
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin

from vigil._core import walk as core

REPO = Path(__file__).resolve().parent.parent
MJCF = REPO / "datasets/robots/hrp2c/hrp2c.xml"
MODEL_JSON = REPO / "datasets/robots/hrp2c/hrp2c.model.json"
CPP_BUILD = REPO / "target/sot_cpp"
CPP_VARIANTS = ("native", "generic")  # -O3 -march=native, -O3 (see bench/sot_cpp/build.sh)
RANK_TOLERANCE = 1e-6
LEVELS = ((10.0, 1e-3), (5.0, 1e-2), (10.0, 1e-2), (1.0, 1e-2))  # (rate, damping)
MARGIN = 0.05
BOUND_TOLERANCE = 1e-9  # rad/s: a velocity this close to its bound is on it


def pinocchio_model(mj: mujoco.MjModel) -> tuple[pin.Model, int]:
    """Pinocchio's model of the MJCF with MuJoCo's compiled inertias (Pinocchio's parser does
    not derive them from the geoms) and a frame for the head camera's OpenCV/ViSP optical
    frame; returns it and that frame's id."""
    model = pin.buildModelFromMJCF(str(MJCF))
    for j in range(1, model.njoints):
        body = mj.jnt_bodyid[j - 1]
        frame = model.frames[model.getFrameId(mj.body(body).name, pin.FrameType.BODY)]
        assert frame.parentJoint == j
        model.inertias[j] = pin.Inertia.Zero()
    # each body's inertia, in the frame of the joint that moves it (a body welded to its parent,
    # such as a sole plate under its ankle, adds to its parent's joint)
    for body in range(1, mj.nbody):
        frame = model.frames[model.getFrameId(mj.body(body).name, pin.FrameType.BODY)]
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, mj.body_iquat[body])
        r = frame.placement.rotation @ rot.reshape(3, 3)
        lever = frame.placement.act(mj.body_ipos[body])
        model.inertias[frame.parentJoint] += pin.Inertia(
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

    def levels(self, q: np.ndarray, bounds=None) -> list[tuple[np.ndarray, np.ndarray]]:
        """Each level's error and Jacobian at q; ``bounds`` maps a joint-limit row to the side
        active on it (-1 lower, +1 upper); the other limit rows are zero."""
        bounds = {} if bounds is None else bounds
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
            if bounds.get(r) == 1:
                le[r], lj[r, iv] = q[iq] - (hi - m), 1.0
            elif bounds.get(r) == -1:
                le[r], lj[r, iv] = q[iq] - (lo + m), 1.0
            pe[r], pj[r, iv] = q[iq] - self.home[iq], 1.0
        return [top, (ge, gj), (le, lj), (pe, pj)]

    def solve(self, q: np.ndarray) -> np.ndarray:
        """q̇ in Pinocchio's velocity layout (eq. 7, as ``vigil_wholebody::sot::Stack``): the
        stack solved with no joint-limit row active, then again with the rows whose bound the
        velocity violates, until none is added; the active rows are left in ``self.bounds``."""
        rate = LEVELS[2][0]
        self.bounds: dict[int, int] = {}
        while True:
            qdot = self._pass(self.levels(q, self.bounds))
            added = 0
            for r, (iq, iv, lo, hi) in enumerate(self.joints):
                m = min(MARGIN, 0.5 * (hi - lo))
                if r in self.bounds:
                    continue
                if qdot[iv] < -rate * (q[iq] - (lo + m)) - BOUND_TOLERANCE:
                    self.bounds[r], added = -1, added + 1
                elif qdot[iv] > rate * ((hi - m) - q[iq]) + BOUND_TOLERANCE:
                    self.bounds[r], added = 1, added + 1
            if added == 0:
                return qdot

    def _pass(self, levels) -> np.ndarray:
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
                # Projected once more (eq. 7's P J̃ᵀ): the solution's components along
                # directions higher levels fixed are ≈ residual/damping², which P's rounding
                # would otherwise carry into q̇ (1e-16 in J moves q̇ by 4e-9 without it).
                step = projector @ (projected.T @ np.linalg.solve(gram, residual))
            else:
                u, s, vt = np.linalg.svd(projected, full_matrices=False)
                keep = s > RANK_TOLERANCE * s[0]
                u, s, vt = u[:, keep], s[keep], vt[keep]
                step = vt.T @ ((s / (s * s + damping**2)) * (u.T @ residual))
                projector = projector - projector @ (vt.T @ vt)
            qdot = qdot + step
        return qdot


def write_problem(path: Path, mj, q, feet, com, points, desired) -> None:
    """The stack's inputs for ``bench/sot_cpp/sot_pinocchio.cpp``: the MJCF, q and the home
    pose (MuJoCo layout), targets, and MuJoCo's compiled body inertias, head-camera placement
    and joint ranges, which the C++ side applies to Pinocchio's model as ``pinocchio_model``
    does here."""

    def row(*values) -> str:
        return " ".join(repr(float(v)) for v in np.concatenate([np.ravel(v) for v in values]))

    lines = [f"mjcf {MJCF}", f"q {row(q)}", f"home {row(mj.key('home').qpos)}"]
    lines += [f"foot {s} {row(f)}" for s, f in zip(("left_foot", "right_foot"), feet, strict=True)]
    lines.append(f"com {row(com)}")
    cam = mj.camera("head_camera")
    lines.append(f"camera {mj.body(cam.bodyid[0]).name} {row(cam.pos, cam.quat)}")
    lines += [f"point {row(p, d)}" for p, d in zip(points, desired, strict=True)]
    for b in range(1, mj.nbody):  # every body: the welded ones add to their parent's joint
        lines.append(
            f"inertia {mj.body(b).name} "
            f"{row(mj.body_mass[b], mj.body_ipos[b], mj.body_iquat[b], mj.body_inertia[b])}"
        )
    for j in range(1, mj.njnt):
        lines.append(f"range {mj.joint(j).name} {row(mj.jnt_range[j])}")
    path.write_text("\n".join(lines) + "\n")


class CppStack:
    """The same stack in C++ (Pinocchio's C++ API + Eigen), driven over a pipe."""

    def __init__(self, binary: Path, problem: Path, solver: str):
        self.proc = subprocess.Popen(
            [str(binary), str(problem), "--solver", solver],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )

    def _ask(self, command: str, answers: int = 1) -> list[list[str]]:
        self.proc.stdin.write(command + "\n")
        self.proc.stdin.flush()
        out = [self.proc.stdout.readline().split() for _ in range(answers)]
        if any(not line for line in out):
            raise RuntimeError(f"sot_pinocchio exited on `{command}` (code {self.proc.poll()})")
        return out

    def solve(self) -> np.ndarray:
        """q̇ in MuJoCo's velocity layout."""
        return np.array(self._ask("solve")[0][1:], dtype=float)

    def errors(self) -> list[np.ndarray]:
        return [np.array(line[2:], dtype=float) for line in self._ask("errors", 4)]

    def time_steps(self, iterations: int, tasks_only: bool = False) -> float:
        command = "time-tasks" if tasks_only else "time"
        return float(self._ask(f"{command} {iterations}")[0][1])

    def close(self) -> None:
        self.proc.stdin.close()
        self.proc.wait()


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


def compare(label: str, qdot: np.ndarray, reference: np.ndarray, tolerance: float) -> bool:
    """Prints the largest absolute and relative difference of two q̇; True within tolerance
    (relative to max(|q̇|max, 1))."""
    gap = float(np.abs(qdot - reference).max())
    scale = float(np.abs(reference).max())
    ok = gap <= tolerance * max(scale, 1.0)
    print(
        f"q̇ {label}: max abs difference {gap:.2e}, relative {gap / scale:.2e}"
        f" (|q̇|max {scale:.3f}){'' if ok else '  > ' + format(tolerance, '.0e')}"
    )
    return ok


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--json", type=Path, help="write the numbers here too")
    p.add_argument(
        "--cpp-dir",
        type=Path,
        default=CPP_BUILD,
        help="where bench/sot_cpp/build.sh put sot_pinocchio_native / _generic (default %(default)s)",
    )
    p.add_argument(
        "--variants",
        default=",".join(CPP_VARIANTS),
        help="C++ builds to run, comma-separated (default %(default)s)",
    )
    args = p.parse_args(argv)
    variants = [v for v in args.variants.split(",") if v]
    if not variants or any(v not in CPP_VARIANTS for v in variants):
        p.error(f"--variants: expected some of {','.join(CPP_VARIANTS)}, got {args.variants!r}")

    mj = mujoco.MjModel.from_xml_path(str(MJCF))
    q = configuration(mj)
    feet, com, points, desired = targets(mj, q)
    rust = core.SotBenchmark(str(MODEL_JSON), feet, com, points, desired)
    stack = PinocchioStack(mj, feet, com, points, desired)
    qp = to_pinocchio(q)

    binaries = {v: args.cpp_dir / f"sot_pinocchio_{v}" for v in variants}
    missing = [str(b) for b in binaries.values() if not b.is_file()]
    if missing:
        print(
            f"C++ baseline not built ({', '.join(missing)}): run bench/sot_cpp/build.sh",
            file=sys.stderr,
        )
        return 1
    workdir = tempfile.TemporaryDirectory(prefix="vigil-sot-")
    problem = Path(workdir.name) / "problem.txt"
    write_problem(problem, mj, q, feet, com, points, desired)
    cpp = {
        (variant, solver): CppStack(binary, problem, solver)
        for variant, binary in binaries.items()
        for solver in ("qr", "svd")
    }

    # Same model, same tasks: errors, then q̇.
    qdot_rust = rust.solve(q)
    qdot_pin = stack.solve(qp)
    levels = stack.levels(qp, stack.bounds)
    rust_errors = [rust.error(i) for i in range(len(levels))]
    error_gap = max(np.abs(r - e).max() for r, (e, _) in zip(rust_errors, levels, strict=True))
    cpp_error_gap = max(
        np.abs(r - e).max()
        for c in cpp.values()
        for r, e in zip(rust_errors, c.errors(), strict=True)
    )
    active_limits = int(np.count_nonzero(np.any(levels[2][1] != 0, axis=1)))
    rotation = np.zeros(9)
    mujoco.mju_quat2Mat(rotation, q[3:7])
    qdot_pin_mj = qdot_pin.copy()
    qdot_pin_mj[:3] = rotation.reshape(3, 3) @ qdot_pin[:3]
    print(f"{active_limits} joint-limit rows active")
    print(
        f"task errors: Pinocchio + NumPy vs vigil {error_gap:.2e}, C++ vs vigil {cpp_error_gap:.2e}"
    )
    ok = compare("Pinocchio + NumPy vs vigil", qdot_pin_mj, qdot_rust, 1e-9)
    qdot_cpp = {key: c.solve() for key, c in cpp.items()}
    gaps = {}
    for (variant, solver), qd in qdot_cpp.items():
        ok &= compare(f"C++ {variant} {solver} vs vigil", qd, qdot_rust, 1e-9)
        gaps[f"{variant}_{solver}"] = float(np.abs(qd - qdot_rust).max())
    first = variants[0]
    compare(f"C++ {first} qr vs Pinocchio + NumPy", qdot_cpp[first, "qr"], qdot_pin_mj, 1e-9)
    if not ok:
        print("the implementations disagree: not timing", file=sys.stderr)
        return 1

    inner = 20000
    rounds: dict[str, list[float]] = {"rust_in_rust": [], "rust_from_python": []}
    for variant, solver in cpp:
        rounds[f"cpp_{variant}_{solver}"] = []
    rounds |= {"cpp_tasks": [], "pinocchio_numpy": [], "pinocchio_kinematics": []}
    for _ in range(args.rounds):
        rounds["rust_in_rust"].append(rust.time_steps(q, inner))
        for (variant, solver), c in cpp.items():
            rounds[f"cpp_{variant}_{solver}"].append(c.time_steps(inner))
        rounds["cpp_tasks"].append(cpp[first, "qr"].time_steps(inner, tasks_only=True))
        rounds["rust_from_python"].append(timed(lambda: rust.solve(q), 5000))
        rounds["pinocchio_numpy"].append(timed(lambda: stack.solve(qp), 500))
        rounds["pinocchio_kinematics"].append(timed(lambda: stack.levels(qp), 500))
    for c in cpp.values():
        c.close()
    workdir.cleanup()
    med = {k: float(np.median(v)) for k, v in rounds.items()}
    mins = {k: float(np.min(v)) for k, v in rounds.items()}
    labels = {
        "rust_in_rust": "vigil, loop inside Rust",
        "rust_from_python": "vigil, one Python call per step",
        "cpp_native_qr": "C++ Pinocchio + Eigen QR, -march=native",
        "cpp_native_svd": "C++ Pinocchio + Eigen SVD, -march=native",
        "cpp_generic_qr": "C++ Pinocchio + Eigen QR, no -march",
        "cpp_generic_svd": "C++ Pinocchio + Eigen SVD, no -march",
        "cpp_tasks": f"  of which kinematics + task rows ({first})",
        "pinocchio_numpy": "Pinocchio + NumPy",
        "pinocchio_kinematics": "  of which Pinocchio kinematics + task rows",
    }
    print(f"\nper step, median (min) of {args.rounds} alternating rounds:")
    for key, label in labels.items():
        if key not in med:
            continue
        ratio = med[key] / med["rust_in_rust"]
        print(
            f"  {label:45s} {1e6 * med[key]:9.2f} µs ({1e6 * mins[key]:.2f})  {ratio:6.2f}× vigil"
        )
    best_cpp = min((f"cpp_{v}_{s}" for v, s in cpp), key=med.get)
    print(
        f"fastest C++ baseline ({labels[best_cpp]}) / vigil: {med[best_cpp] / med['rust_in_rust']:.2f}×"
    )
    if args.json:
        args.json.write_text(
            json.dumps(
                {
                    "machine": platform.processor() or platform.machine(),
                    "pinocchio": pin.__version__,
                    "qdot_gap_numpy": float(np.abs(qdot_pin_mj - qdot_rust).max()),
                    "qdot_gap_cpp": gaps,
                    "median_s": med,
                    "min_s": mins,
                },
                indent=1,
            )
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
