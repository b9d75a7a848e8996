"""Whole-body walking: footprints → ZMP pattern → stack-of-tasks tracking (Rust,
``vigil._core.walk``), then the multibody ZMP of the motion (MuJoCo inverse dynamics), a ZMP/CoM
figure and a kinematic replay video.

World frame, z up, ground at z = 0; metres, radians, seconds; quaternions (w, x, y, z); ``q`` in
MuJoCo's qpos order of the MJCF model.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from vigil import data
from vigil.errors import UserError
from vigil.footprints import (
    COORDINATE_LIMIT,  # noqa: F401 (callers name vigil.walk.COORDINATE_LIMIT)
    sole_corners,
)
from vigil.footprints import read as read_footprints


def _differentiate(model, mujoco, q: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Joint velocities and accelerations (N×nv) of the configurations ``q`` (N×nq) sampled every
    ``dt``: central differences on the configuration manifold (``mj_differentiatePos``), zero at
    both ends (the pattern starts and ends at rest)."""
    n, nv = len(q), model.nv
    half = np.zeros((max(n - 1, 0), nv))  # velocity between samples k and k + 1
    for k in range(n - 1):
        mujoco.mj_differentiatePos(model, half[k], dt, q[k], q[k + 1])
    qvel, qacc = np.zeros((n, nv)), np.zeros((n, nv))
    if n >= 3:
        qvel[1:-1] = 0.5 * (half[:-1] + half[1:])
        qacc[1:-1] = (half[1:] - half[:-1]) / dt
    return qvel, qacc


def multibody_zmp(
    mjcf: str | Path, q: np.ndarray, dt: float, velocities: bool = True
) -> dict[str, np.ndarray]:
    """The ZMP of the whole-body motion ``q`` (N×nq) from full rigid-body dynamics.

    For each sample, ``mj_inverse`` (contacts and other constraints disabled) gives the
    generalized force that produces the finite-difference ``qacc``; its free-joint rows are the
    external wrench the ground must apply, moved to the root: force ``F`` (world frame) and
    moment ``τ`` about the root body's origin ``p`` (root body frame, so ``τ_w = R τ``). About
    the world origin the moment is ``M = τ_w + p × F``; the ZMP is the ground point ``z = 0``
    where the horizontal moment vanishes: ``M − z_mp × F`` has zero x, y components, i.e.
    ``x = −M_y / F_z``, ``y = M_x / F_z``. Returns ``zmp`` (N×2), ``force`` and ``moment``
    (N×3, world, about the origin). With ``velocities=False`` the motion is taken as static
    (the ZMP is then the CoM's ground projection)."""
    import mujoco

    model = mujoco.MjModel.from_xml_path(str(mjcf))
    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
    data = mujoco.MjData(model)
    free = [j for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
    if len(free) != 1:
        raise ValueError(f"{mjcf}: expected one free joint, found {len(free)}")
    qa, va = model.jnt_qposadr[free[0]], model.jnt_dofadr[free[0]]
    body = model.jnt_bodyid[free[0]]
    q = np.asarray(q, dtype=float)
    if q.ndim != 2 or q.shape[1] != model.nq:
        raise ValueError(f"q: expected shape (N, {model.nq}), got {q.shape}")
    if velocities:
        qvel, qacc = _differentiate(model, mujoco, q, dt)
    else:
        qvel = qacc = np.zeros((len(q), model.nv))
    force, moment = np.zeros((len(q), 3)), np.zeros((len(q), 3))
    for k in range(len(q)):
        data.qpos[:], data.qvel[:], data.qacc[:] = q[k], qvel[k], qacc[k]
        mujoco.mj_inverse(model, data)
        f = data.qfrc_inverse[va : va + 3]
        tau = data.xmat[body].reshape(3, 3) @ data.qfrc_inverse[va + 3 : va + 6]
        p = q[k, qa : qa + 3]
        force[k] = f
        moment[k] = tau + np.cross(p, f)
    zmp = np.column_stack((-moment[:, 1] / force[:, 2], moment[:, 0] / force[:, 2]))
    return {"zmp": zmp, "force": force, "moment": moment}


def momentum_zmp(mjcf: str | Path, q: np.ndarray, dt: float) -> np.ndarray:
    """An independent ZMP of the motion ``q`` (N×nq) from the rate of change of the robot's
    momenta: with mass m, CoM c, linear momentum P = m ċ and angular momentum L about the
    world origin (``mj_subtreeVel``: L = c × P + L_c), the ground wrench is F = Ṗ − m g and
    M = L̇ − c × m g, both differentiated numerically; ZMP as in :func:`multibody_zmp`."""
    import mujoco

    model = mujoco.MjModel.from_xml_path(str(mjcf))
    data = mujoco.MjData(model)
    qvel, _ = _differentiate(model, mujoco, np.asarray(q, dtype=float), dt)
    root = next(b for b in range(model.nbody) if model.body_parentid[b] == 0 and b != 0)
    mass = model.body_subtreemass[root]
    gravity = model.opt.gravity.copy()
    n = len(q)
    com, momentum, angular = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3))
    for k in range(n):
        data.qpos[:], data.qvel[:] = q[k], qvel[k]
        mujoco.mj_forward(model, data)
        mujoco.mj_subtreeVel(model, data)
        com[k] = data.subtree_com[root]
        momentum[k] = mass * data.subtree_linvel[root]
        angular[k] = np.cross(com[k], momentum[k]) + data.subtree_angmom[root]
    force = np.gradient(momentum, dt, axis=0) - mass * gravity
    moment = np.gradient(angular, dt, axis=0) - np.cross(com, mass * gravity)
    return np.column_stack((-moment[:, 1] / force[:, 2], moment[:, 0] / force[:, 2]))


def plot(path: Path, arrays: dict[str, np.ndarray], walk: Any, sole: tuple[float, float]) -> None:
    """The ZMP/CoM figure: x and y against time (reference, cart-table and multibody ZMP, CoM;
    grey bands: single support), the signed margins, and the ground plane with the soles and
    the double-support polygons."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon

    t = arrays["t"]
    fig = plt.figure(figsize=(12, 10), dpi=100)
    grid = fig.add_gridspec(4, 1, height_ratios=(1, 1, 0.8, 1.3))
    single = arrays["support"] != 0
    edges = np.flatnonzero(np.diff(np.r_[0, single.astype(int), 0]))
    for row, (axis, name) in enumerate(((0, "x"), (1, "y"))):
        ax = fig.add_subplot(grid[row])
        for a, b in zip(edges[::2], edges[1::2], strict=True):
            ax.axvspan(t[a], t[min(b, len(t) - 1)], color="0.92", lw=0)
        ax.plot(t, arrays["zmp_ref"][:, axis], color="0.5", lw=1.2, label="ZMP reference")
        ax.plot(t, arrays["zmp"][:, axis], color="tab:red", lw=1.0, label="ZMP cart-table")
        ax.plot(
            t, arrays["zmp_multibody"][:, axis], color="tab:purple", lw=0.8, label="ZMP multibody"
        )
        ax.plot(t, arrays["com"][:, axis], color="tab:blue", lw=1.2, label="CoM")
        ax.set_ylabel(f"{name} (m)")
        ax.grid(alpha=0.3)
        if row == 0:
            ax.legend(loc="best", fontsize=8)
    ax = fig.add_subplot(grid[2])
    ax.plot(t, 1e3 * arrays["zmp_margin"], color="tab:red", lw=1.0, label="cart-table")
    ax.plot(t, 1e3 * arrays["zmp_multibody_margin"], color="tab:purple", lw=0.8, label="multibody")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("margin to support\npolygon (mm)")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)

    ax = fig.add_subplot(grid[3])
    for foot, x, y, theta in walk.footprints():
        corners = sole_corners(x, y, theta, sole)
        colour = "tab:green" if foot == "left" else "tab:orange"
        ax.add_patch(Polygon(corners, closed=True, fill=False, ec=colour, lw=1.0))
    double = np.flatnonzero(np.diff(np.r_[1, single.astype(int)]) == -1)
    for k in double[::1]:
        ax.add_patch(
            Polygon(
                walk.support_polygon(int(k)), closed=True, fc="0.85", ec="none", alpha=0.5, zorder=0
            )
        )
    ax.plot(arrays["zmp_ref"][:, 0], arrays["zmp_ref"][:, 1], color="0.5", lw=1.0)
    ax.plot(arrays["zmp"][:, 0], arrays["zmp"][:, 1], color="tab:red", lw=1.0)
    ax.plot(
        arrays["zmp_multibody"][:, 0], arrays["zmp_multibody"][:, 1], color="tab:purple", lw=0.7
    )
    ax.plot(arrays["com"][:, 0], arrays["com"][:, 1], color="tab:blue", lw=1.2)
    ax.set_aspect("equal")
    ax.autoscale()
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(
        "ground plane (green: left sole, orange: right; grey: double-support polygons)", fontsize=8
    )
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def replay(
    mjcf: str | Path,
    q: np.ndarray,
    dt: float,
    video: Path,
    frame: Path,
    *,
    every: int,
    size: tuple[int, int],
    quiet: bool,
) -> int:
    """Renders the motion with MuJoCo from an outside camera following the pelvis (every
    ``every``-th sample, ``size`` = (width, height), shadows off) into ``video`` (MP4) and the
    middle frame into ``frame`` (PNG); returns the number of frames. The robot stands in an
    empty :mod:`vigil.world` (floor and light; the robot MJCF has neither)."""
    import cv2

    from vigil import world
    from vigil.progress import bar
    from vigil.render import Renderer
    from vigil.video import VideoWriter

    # The robot MJCF holds only the robot: it walks on the floor of an empty world, placed at
    # the world origin so that q (the robot's qpos order, which the world keeps) is unchanged.
    stage = world.build(None, robot=mjcf, start=(0.0, 0.0, 0.0), observer=False)
    model = stage.model
    stage.close()
    indices = list(range(0, len(q), every))
    middle = indices[len(indices) // 2]
    with (
        Renderer(model, shadows=False) as renderer,
        VideoWriter(video, fps=1.0 / (every * dt), order="bgr") as writer,
        bar(len(indices), "replay", quiet=quiet) as progress,
    ):
        for k in indices:
            renderer.set_configuration(q[k])
            rgb = renderer.view(
                lookat=[q[k, 0], q[k, 1], 0.6],
                distance=3.0,
                azimuth=135.0,
                elevation=-15.0,
                size=size,
            )
            bgr = cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)
            cv2.putText(
                bgr,
                f"t = {k * dt:5.2f} s",
                (8, 20),
                cv2.FONT_HERSHEY_SIMPLEX,
                0.5,
                (255, 255, 255),
                1,
            )
            writer.write(bgr)
            if k == middle and not cv2.imwrite(str(frame), bgr):
                raise OSError(f"{frame}: cannot write PNG")
            progress.update()
    return len(indices)


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def run(
    input_path: str | Path,
    out_dir: str | Path,
    *,
    mjcf: str | Path | None = None,
    step_period: float | None = None,
    step_height: float | None = None,
    planar_com: bool = False,
    video: bool = True,
    every: int = 8,
    size: tuple[int, int] = (320, 240),
    quiet: bool = False,
) -> dict[str, Any]:
    """``vigil walk``: tracks the footprints of ``input_path`` with the whole body and writes
    ``trajectory.npz``, ``summary.json``, ``zmp.png`` and (with ``video``) ``replay.mp4`` and
    ``replay.png`` into ``out_dir``. Everything is written into a temporary folder beside
    ``out_dir`` first and moved in only when complete. Returns the summary."""
    from vigil import render, robot
    from vigil._core import walk as core

    footprints = read_footprints(input_path)
    if video:
        try:
            render.select_backend()  # before MuJoCo is first imported
        except render.RenderError as e:
            raise UserError(f"replay video: {e} (or pass --no-video)") from e
    mjcf = Path(mjcf) if mjcf is not None else data.robot_mjcf()
    model_json = robot.json_path(mjcf)
    if not mjcf.is_file():
        raise UserError(f"{mjcf}: no such MJCF model")
    if not model_json.is_file():
        raise UserError(
            f"{model_json}: no exported model (run `python -m vigil.robot export {mjcf}`)"
        )
    options = {"planar_com": planar_com}
    if step_period is not None:
        options["step_period"] = step_period
    if step_height is not None:
        options["step_height"] = step_height
    try:
        walk = core.track(footprints, str(model_json), **options)
    except ValueError as e:
        raise UserError(f"{input_path}: {e}") from e
    arrays = walk.arrays()
    info = walk.summary()
    dt = info["sample_period"]
    q = arrays["q"]
    dynamics = multibody_zmp(mjcf, q, dt)
    arrays["zmp_multibody"] = dynamics["zmp"]
    arrays["zmp_multibody_margin"] = walk.margins(dynamics["zmp"])
    t = arrays["t"]
    mb = arrays["zmp_multibody_margin"]
    worst_mb = int(np.argmin(mb))
    gap = np.hypot(*(arrays["zmp_multibody"] - arrays["zmp"]).T)
    summary: dict[str, Any] = {
        "input": str(input_path),
        "mjcf": str(mjcf),
        "model": str(model_json),
        "root_body": info["root_body"],
        "sole": info["sole"],
        "timestep": dt,
        "samples": info["samples"],
        "duration": float(t[-1]),
        "footprints": info["footprints"],
        "com_task": info["com_task"],
        "margins": {
            "cart_table": {
                "worst": info["cart_table_margin"],
                "sample": info["cart_table_margin_sample"],
                "time": float(t[info["cart_table_margin_sample"]]),
            },
            "multibody": {
                "worst": float(mb[worst_mb]),
                "sample": worst_mb,
                "time": float(t[worst_mb]),
                "negative_samples": int(np.sum(mb < 0)),
            },
        },
        "zmp_tracking_error": info["zmp_tracking_error"],
        "zmp_multibody_vs_cart_table": {
            "max": float(gap.max()),
            "rms": float(np.sqrt(np.mean(gap**2))),
        },
        "tolerance": info["tolerance"],
        "max_tracking_error": info["max_tracking_error"],
        "tracking_ok": not info["misses"],
        "misses": len(info["misses"]),
        "worst_misses": sorted(info["misses"], key=lambda m: -m["position"])[:20],
        "joint_limits": info["joint_limits"],
        "max_joint_speed": info["max_joint_speed"],
        "speed_limited_samples": info["speed_limited_samples"],
        "settle_iterations": info["settle_iterations"],
    }
    out_dir = Path(out_dir)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.partial-", dir=out_dir.parent))
    try:
        names = ["trajectory.npz", "summary.json", "zmp.png"]
        np.savez(
            staging / "trajectory.npz",
            **{
                k: arrays[k]
                for k in (
                    "t",
                    "com",
                    "com_achieved",
                    "zmp_ref",
                    "zmp",
                    "zmp_multibody",
                    "left_foot",
                    "right_foot",
                    "left_foot_ref",
                    "right_foot_ref",
                    "support",
                    "q",
                    "foot_position_error",
                    "foot_rotation_error",
                    "com_error",
                    "zmp_margin",
                    "zmp_multibody_margin",
                )
            },
        )
        plot(staging / "zmp.png", arrays, walk, tuple(info["sole"]))
        if video:
            frames = replay(
                mjcf,
                q,
                dt,
                staging / "replay.mp4",
                staging / "replay.png",
                every=every,
                size=size,
                quiet=quiet,
            )
            summary["replay"] = {"frames": frames, "every": every, "size": list(size)}
            names += ["replay.mp4", "replay.png"]
        with open(staging / "summary.json", "w") as f:
            json.dump(summary, f, indent=1)
            f.write("\n")
        out_dir.mkdir(parents=True, exist_ok=True)
        for name in names:
            os.replace(staging / name, out_dir / name)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return summary
