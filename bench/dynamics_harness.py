"""The dynamic-mode harness: a `vigil simulate` run's world in MuJoCo physics, driven by the
Rust controller (`GazeWalk.step_sensed`) from the sensors only (docs/dynamics.md).

    .venv/bin/python bench/dynamics_harness.py RUN_DIR [--seconds S] [--open-loop]
        [--push T,FX,FY,FZ,DURATION ...] [--gains K] [--out FILE.npz]

RUN_DIR is a kinematic `vigil simulate` run (its world.xml, robot.model.json, plan.json).
Physics: 1 ms steps, implicitfast, elliptic cone, impratio 10 (as `vigil simulate --dynamics`); the joint servos are the model's position
actuators with ctrl = q_ref + (kv/kp)·q̇_ref (so kp(q_ref − q) + kv(q̇_ref − q̇)), q_ref
interpolated linearly over the substeps of each 5 ms control tick. The gaze servo is off (no
camera is rendered); the controller sees only encoders, the IMU and the two F/T sensors.
MuJoCo's state is read only to record the truth. A fall: pelvis below 0.45 m or trunk tilt
above 45°.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import mujoco
import numpy as np

from vigil import footprints as footprint_reader
from vigil._core import gaze
from vigil._core.camera import Camera


def sensor_slices(m):
    out = {}
    for i in range(m.nsensor):
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_SENSOR, i)
        a, d = m.sensor_adr[i], m.sensor_dim[i]
        out[name] = slice(a, a + d)
    return out


def tilt_deg(quat):
    _, x, y, _ = quat
    zz = 1 - 2 * (x * x + y * y)
    return float(np.degrees(np.arccos(np.clip(zz, -1, 1))))


def yaw(quat):
    w, x, y, z = quat
    return float(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


def run(
    run_dir: Path,
    seconds=None,
    stabilize=True,
    pushes=(),
    gains=1.0,
    quiet=False,
    params=None,
    deflection=True,
    deflection_tc=0.5,
    body_pushes=False,
    impratio=10.0,
):
    heading = {}
    doc = json.loads((run_dir / "plan.json").read_text())
    footprints = footprint_reader.of_document(doc, "plan.json")
    schedule = [(s["x"], s["y"], s["theta"], 0) for s in doc["samples"]]
    walk = gaze.GazeWalk(
        footprints,
        str(run_dir / "robot.model.json"),
        schedule,
        [np.eye(4)],
        Camera.from_fovy(320, 240, np.radians(60)),
        servo=False,
    )
    spec = mujoco.MjSpec.from_file(str(run_dir / "world.xml"))
    spec.option.timestep = 0.001
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = impratio
    m = spec.compile()
    d = mujoco.MjData(m)
    m.actuator_gainprm[:, 0] *= gains
    m.actuator_biasprm[:, 1] *= gains
    s = sensor_slices(m)
    pos_idx = np.concatenate([np.arange(s[n].start, s[n].stop) for n in s if n.endswith("_pos")])
    vel_idx = np.concatenate([np.arange(s[n].start, s[n].stop) for n in s if n.endswith("_vel")])
    ft_r = np.r_[
        np.arange(s["right_ft_force"].start, s["right_ft_force"].stop),
        np.arange(s["right_ft_torque"].start, s["right_ft_torque"].stop),
    ]
    ft_l = np.r_[
        np.arange(s["left_ft_force"].start, s["left_ft_force"].stop),
        np.arange(s["left_ft_torque"].start, s["left_ft_torque"].stop),
    ]
    qadr = np.array([m.jnt_qposadr[m.actuator_trnid[i, 0]] for i in range(m.nu)])
    dadr = np.array([m.jnt_dofadr[m.actuator_trnid[i, 0]] for i in range(m.nu)])
    kp = m.actuator_gainprm[:, 0].copy()
    kv = -m.actuator_biasprm[:, 2].copy()
    params = params or {}
    est_keys = {
        "tilt_time_constant",
        "yaw_time_constant",
        "gravity_band",
        "contact_on",
        "contact_off",
        "sensor_height",
        "zmp_min_force",
        "pivot_odometry",
    }
    walk.set_dynamics(
        {k: v for k, v in params.items() if k in est_keys},
        {k: v for k, v in params.items() if k not in est_keys},
    )
    if deflection:
        # The servos' stiffness, as the controller knows its own servos (kp per dof).
        stiffness = np.zeros(m.nv)
        stiffness[dadr] = kp
        walk.set_servo_stiffness(stiffness, deflection_tc)
    pelvis = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "pelvis")
    root_adr = m.jnt_qposadr[m.body_jntadr[pelvis]]
    feet = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, n) for n in ("left_foot", "right_foot")]

    q_ref = np.asarray(walk.q).copy()
    d.qpos[:] = q_ref
    d.qvel[:] = 0
    mujoco.mj_forward(m, d)
    dt = walk.dt
    sub = round(dt / m.opt.timestep)
    n = len(walk) - 1
    if seconds is not None:
        n = min(n, round(seconds / dt))
    qdot_ref = np.zeros(m.nv)
    rec = {
        k: []
        for k in (
            "t",
            "base_true",
            "base_est",
            "com_true",
            "com_est",
            "zmp_meas",
            "dcm_error",
            "tilt",
            "contacts",
            "q_ref_base",
            "feet_true",
        )
    }
    fell = None
    t0 = time.perf_counter()
    for k in range(n):
        t = k * dt
        sd = d.sensordata
        q_new, qd_new, _ = walk.step_sensed(
            sd[pos_idx].copy(),
            sd[vel_idx].copy(),
            sd[s["imu_gyro"]].copy(),
            sd[s["imu_accel"]].copy(),
            sd[ft_r].copy(),
            sd[ft_l].copy(),
            stabilize=stabilize,
        )
        est = walk.estimate()
        rec["t"].append(t)
        rec["base_true"].append(d.qpos[root_adr : root_adr + 7].copy())
        rec["base_est"].append(est["base"])
        rec["com_true"].append(d.subtree_com[pelvis].copy())
        rec["com_est"].append(est["com"])
        z = est["zmp_measured"]
        rec["zmp_meas"].append(z if z is not None else [np.nan, np.nan])
        rec["dcm_error"].append(est["dcm_error"])
        rec["tilt"].append(tilt_deg(d.qpos[root_adr + 3 : root_adr + 7]))
        rec["contacts"].append(est["contacts"])
        rec["q_ref_base"].append(q_ref[:7].copy())
        rec["feet_true"].append(np.r_[d.site_xpos[feet[0]], d.site_xpos[feet[1]]])
        q_old = q_ref
        q_ref = np.asarray(q_new)
        qdot_ref = np.asarray(qd_new)
        for j in range(sub):
            a = (j + 1) / sub
            qr = (1 - a) * q_old + a * q_ref
            d.ctrl[:] = qr[qadr] + kv / kp * qdot_ref[dadr]
            tt = t + j * m.opt.timestep
            d.xfrc_applied[pelvis] = 0
            for i, (pt, fx, fy, fz, dur) in enumerate(pushes):
                if pt <= tt < pt + dur:
                    if body_pushes:
                        # (forward, left) in the pelvis's heading at the push's start.
                        if i not in heading:
                            heading[i] = yaw(d.qpos[root_adr + 3 : root_adr + 7])
                        c, s_ = np.cos(heading[i]), np.sin(heading[i])
                        fx, fy = c * fx - s_ * fy, s_ * fx + c * fy
                    d.xfrc_applied[pelvis, :3] += (fx, fy, fz)
            mujoco.mj_step(m, d)
        if not np.all(np.isfinite(d.qpos)):
            fell = ("diverged", t)
            break
        if d.qpos[root_adr + 2] < 0.45 or rec["tilt"][-1] > 45:
            fell = ("fell", t)
            break
        if not quiet and k % 400 == 0:
            bt, be = rec["base_true"][-1], rec["base_est"][-1]
            print(
                f"t={t:6.2f} tilt {rec['tilt'][-1]:5.2f}° est err "
                f"{1000 * np.linalg.norm(bt[:3] - be[:3]):6.1f} mm yaw "
                f"{np.degrees(yaw(bt[3:]) - yaw(be[3:])):6.2f}° dcm err "
                f"{1000 * np.linalg.norm(est['dcm_error']):5.1f} mm drift "
                f"{1000 * np.linalg.norm(bt[:2] - q_ref[:2]):5.1f} mm",
                flush=True,
            )
    wall = time.perf_counter() - t0
    arr = {k: np.asarray(v, float) for k, v in rec.items()}
    bt, be = arr["base_true"], arr["base_est"]
    pos_err = np.linalg.norm(bt[:, :3] - be[:, :3], axis=1)
    yaw_err = np.degrees(
        np.abs(
            np.angle(
                np.exp(
                    1j
                    * (
                        np.array([yaw(q) for q in bt[:, 3:]])
                        - np.array([yaw(q) for q in be[:, 3:]])
                    )
                )
            )
        )
    )
    last_ref = doc["footprints"][-2:]
    goal = np.mean([[f["x"], f["y"]] for f in last_ref], axis=0)
    summary = {
        "status": fell[0] if fell else "ok",
        "t_end": float(arr["t"][-1]) if len(arr["t"]) else 0.0,
        "seconds_planned": n * dt,
        "stabilize": stabilize,
        "max_tilt_deg": float(arr["tilt"].max()),
        "estimate_position_error_max_mm": float(1000 * pos_err.max()),
        "estimate_position_error_rms_mm": float(1000 * np.sqrt(np.mean(pos_err**2))),
        "estimate_xy_error_end_mm": float(1000 * np.linalg.norm(bt[-1, :2] - be[-1, :2])),
        "estimate_yaw_error_max_deg": float(yaw_err.max()),
        "com_estimate_error_max_mm": float(
            1000 * np.linalg.norm(arr["com_true"] - arr["com_est"], axis=1).max()
        ),
        "dcm_error_max_mm": float(1000 * np.linalg.norm(arr["dcm_error"], axis=1).max()),
        "base_vs_reference_end_mm": float(
            1000 * np.linalg.norm(bt[-1, :2] - arr["q_ref_base"][-1, :2])
        ),
        "base_yaw_vs_reference_end_deg": float(
            np.degrees(yaw(bt[-1, 3:]) - yaw(arr["q_ref_base"][-1, 3:]))
        ),
        "goal_error_mm": float(1000 * np.linalg.norm(bt[-1, :2] - goal))
        if not fell and n == len(walk) - 1
        else None,
        "wall_s": wall,
        "pushes": [list(p) for p in pushes],
        "after_pushes": [
            {
                "t": p[0],
                "max_tilt_deg": float(
                    arr["tilt"][(arr["t"] >= p[0]) & (arr["t"] < p[0] + 3)].max()
                ),
                "max_dcm_error_mm": float(
                    1000
                    * np.linalg.norm(
                        arr["dcm_error"][(arr["t"] >= p[0]) & (arr["t"] < p[0] + 3)], axis=1
                    ).max()
                ),
                "impulse_Ns": float(np.linalg.norm(p[1:4]) * p[4]),
            }
            for p in pushes
            if (arr["t"] >= p[0]).any()
        ],
    }
    return summary, arr


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run", type=Path)
    ap.add_argument("--seconds", type=float)
    ap.add_argument("--open-loop", action="store_true")
    ap.add_argument("--gains", type=float, default=1.0)
    ap.add_argument("--push", action="append", default=[], help="T,FX,FY,FZ,DURATION (s, N, s)")
    ap.add_argument(
        "--body-frame",
        action="store_true",
        help="push forces are (forward, left, up) in the pelvis's heading",
    )
    ap.add_argument("--out", type=Path)
    ap.add_argument(
        "--param", action="append", default=[], help="NAME=VALUE (estimator or stabiliser)"
    )
    ap.add_argument("--no-deflection", action="store_true", help="no deflection compensation")
    ap.add_argument("--deflection-tc", type=float, default=0.5)
    ap.add_argument("--impratio", type=float, default=10.0)
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args(argv)
    pushes = [tuple(float(x) for x in p.split(",")) for p in a.push]
    params = {k: float(v) for k, v in (p.split("=") for p in a.param)}
    summary, arr = run(
        a.run,
        a.seconds,
        not a.open_loop,
        pushes,
        a.gains,
        a.quiet,
        params,
        not a.no_deflection,
        a.deflection_tc,
        a.body_frame,
        a.impratio,
    )
    print(json.dumps(summary, indent=1))
    if a.out:
        np.savez(a.out, **arr)
    return 0 if summary["status"] == "ok" else 1


if __name__ == "__main__":
    sys.exit(main())
