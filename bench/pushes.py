"""The push table of dynamic mode: the largest impulse the walking robot survives, per direction
(sagittal forward/backward, lateral left/right, in the robot's frame) and support phase (single,
double), found by bisection on the force of a 0.1 s push on the pelvis.

    .venv/bin/python bench/pushes.py [--scene datasets/scenes/two_landmarks.toml] [--at 4]
        [--duration 0.1] [--max-force 1000] [--steps 6] [--after 2] [-o bench/out/pushes.json]

A trial is ``vigil simulate --dynamics`` (no videos, no Rerun) up to ``after`` seconds past the
push; it survives when its status is ``completed``. The push times are the middle of the first
single- and double-support phases after ``--at`` seconds, read from the soles' heights in a
kinematic run of the same plan. The anchor is the ankle strategy's bound J = m ω d (m the mass,
ω = sqrt(g / z_c), d the distance from the ZMP to the support polygon's edge in the push's
direction): printed beside each measured impulse.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent


def _phases(scene: str, seconds: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """t, sole heights (left, right), headings and CoM heights of a kinematic run."""
    import mujoco

    from vigil import simulate

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "kin"
        simulate.run(
            scene,
            out,
            simulate.Options(seconds=seconds, videos=False, rerun=False, quiet=True),
        )
        tr = np.load(out / "trajectory.npz")
        model = mujoco.MjModel.from_xml_path(str(out / "world.xml"))
    data = mujoco.MjData(model)
    feet = [model.site("left_foot").id, model.site("right_foot").id]
    heights, headings = [], []
    for q in tr["q"]:
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        heights.append([data.site_xpos[s][2] for s in feet])
        w, x, y, z = q[3:7]
        headings.append(math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))
    return tr["t"], np.array(heights), np.array(headings), tr["com"][:, 2]


def _middle(t: np.ndarray, mask: np.ndarray, after: float) -> float:
    """The middle of the first run of ``mask`` that starts after ``after`` seconds."""
    i = int(np.searchsorted(t, after))
    while i < len(t) and mask[i]:
        i += 1  # skip a phase already under way
    while i < len(t) and not mask[i]:
        i += 1
    j = i
    while j < len(t) and mask[j]:
        j += 1
    if i >= len(t):
        raise SystemExit(f"no such phase after {after} s in the run")
    return float(0.5 * (t[i] + t[j - 1]))


def _survives(scene: str, t: float, force: np.ndarray, duration: float, after: float) -> bool:
    from vigil import plant, simulate

    push = plant.Push(t, tuple(float(f) for f in force), duration)
    opt = simulate.Options(
        dynamics=True,
        pushes=(push,),
        seconds=t + duration + after,
        videos=False,
        rerun=False,
        quiet=True,
    )
    with tempfile.TemporaryDirectory() as tmp:
        m = simulate.run(scene, Path(tmp) / "run", opt)
    return m["status"] == "completed"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scene", default=str(REPO / "datasets/scenes/two_landmarks.toml"))
    ap.add_argument("--at", type=float, default=4.0, help="pushes after this time, s")
    ap.add_argument("--duration", type=float, default=0.1)
    ap.add_argument("--max-force", type=float, default=1000.0)
    ap.add_argument("--steps", type=int, default=6, help="bisection steps")
    ap.add_argument("--after", type=float, default=2.0, help="seconds watched after the push")
    ap.add_argument("-o", "--output", default=str(REPO / "bench/out/pushes.json"))
    args = ap.parse_args(argv)
    from vigil import render

    render.select_backend()  # before anything imports mujoco

    t, heights, headings, com_z = _phases(args.scene, args.at + 4.0)
    lifted = heights.max(axis=1) > 0.002
    times = {
        "single": _middle(t, lifted, args.at),
        "double": _middle(t, ~lifted, args.at),
    }
    mass, g = 58.0, 9.81
    omega = math.sqrt(g / float(np.median(com_z)))
    # the sole's half length and half width: the ankle strategy's reach in each direction
    reach = {"sagittal": 0.12, "lateral": 0.07}
    rows = []
    for phase, tp in times.items():
        k = int(np.searchsorted(t, tp))
        c, s = math.cos(headings[k]), math.sin(headings[k])
        for name, axis, sign in (
            ("forward", "sagittal", 1.0),
            ("backward", "sagittal", -1.0),
            ("left", "lateral", 1.0),
            ("right", "lateral", -1.0),
        ):
            unit = np.array([c, s, 0.0]) if axis == "sagittal" else np.array([-s, c, 0.0])
            unit *= sign
            lo, hi = 0.0, args.max_force
            for _ in range(args.steps):
                mid = 0.5 * (lo + hi)
                ok = _survives(args.scene, tp, mid * unit, args.duration, args.after)
                lo, hi = (mid, hi) if ok else (lo, mid)
                print(
                    f"  {phase:6} {name:8} {mid:7.1f} N: {'survived' if ok else 'fell'}",
                    file=sys.stderr,
                )
            row = {
                "phase": phase,
                "t": tp,
                "direction": name,
                "force_survived_n": lo,
                "impulse_survived_ns": lo * args.duration,
                "ankle_bound_ns": mass * omega * reach[axis],
            }
            rows.append(row)
            print(
                f"{phase:6} {name:8} t={tp:5.2f} s: survived {lo * args.duration:5.1f} N·s "
                f"(ankle-strategy bound {row['ankle_bound_ns']:.1f} N·s)"
            )
    out = Path(args.output)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".partial")
    tmp.write_text(
        json.dumps({"scene": args.scene, "duration": args.duration, "rows": rows}, indent=1)
    )
    tmp.rename(out)
    print(f"-> {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
