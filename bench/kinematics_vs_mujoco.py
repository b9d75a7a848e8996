"""Kinematics per control step on hrp2c: MuJoCo's own calls vs vigil's Rust kinematics.

One unit of work = forward kinematics + the Jacobian of every site + the CoM Jacobian (root body
subtree). MuJoCo needs one Python call per function (``mj_kinematics``, ``mj_comPos``,
``mj_jacSite`` per site, ``mj_jacSubtreeCom``); vigil does it in one call
(``Model.all_jacobians``, which also allocates its NumPy outputs). Both sides pay Python's call
overhead, so the script also times a near-no-op call on each side (``mujoco.mj_isPyramidal(m)``,
which converts a model argument like the real calls; the ``Model.nv`` getter) and reports the
ratio with that overhead subtracted. The subtraction underestimates MuJoCo's overhead a little:
its real calls also convert ``MjData`` and NumPy arguments. The pure-Rust time is
``cargo bench -p vigil-wholebody --bench kinematics``.

    .venv/bin/python bench/kinematics_vs_mujoco.py [--repeat 20000]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import mujoco
import numpy as np

from vigil import robot
from vigil._core import wholebody

MJCF = Path(__file__).resolve().parent.parent / "datasets/robots/hrp2c/hrp2c.xml"


def best_of(fn, repeat: int, rounds: int = 5) -> float:
    """Smallest mean time per call (seconds) over ``rounds`` loops of ``repeat`` calls."""
    best = float("inf")
    for _ in range(rounds):
        start = time.perf_counter()
        for _ in range(repeat):
            fn()
        best = min(best, (time.perf_counter() - start) / repeat)
    return best


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=20000)
    args = parser.parse_args()

    m = mujoco.MjModel.from_xml_path(str(MJCF))
    d = mujoco.MjData(m)
    ours = wholebody.Model.load(str(robot.json_path(MJCF)))
    q = ours.keyframe("home")
    root = m.body(ours.root_body).id
    jacp, jacr, jac_com = np.zeros((3, m.nv)), np.zeros((3, m.nv)), np.zeros((3, m.nv))
    sites = range(m.nsite)

    def mujoco_step() -> None:
        d.qpos[:] = q
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        for s in sites:
            mujoco.mj_jacSite(m, d, jacp, jacr, s)
        mujoco.mj_jacSubtreeCom(m, d, jac_com, root)

    calls = 3 + m.nsite  # qpos assignment, two passes, nsite Jacobians, one CoM Jacobian
    t_mujoco = best_of(mujoco_step, args.repeat)
    t_mujoco_noop = best_of(lambda: mujoco.mj_isPyramidal(m), args.repeat)
    t_ours = best_of(lambda: ours.all_jacobians(q), args.repeat)
    t_ours_noop = best_of(lambda: ours.nv, args.repeat)

    us = 1e6
    mujoco_net = t_mujoco - calls * t_mujoco_noop
    ours_net = t_ours - t_ours_noop
    print(f"hrp2c: nbody {m.nbody}, nv {m.nv}, nsite {m.nsite}; best of 5 x {args.repeat} calls")
    print(f"MuJoCo {mujoco.__version__}, {calls} Python calls/step: {t_mujoco * us:8.2f} us/step")
    print(f"  no-op call (mj_isPyramidal(m)):       {t_mujoco_noop * us:8.3f} us")
    print(f"  minus {calls} no-op calls:                  {mujoco_net * us:8.2f} us/step")
    print(f"vigil (Rust), 1 Python call/step:       {t_ours * us:8.2f} us/step")
    print(f"  no-op call (Model.nv):                {t_ours_noop * us:8.3f} us")
    print(f"  minus 1 no-op call:                   {ours_net * us:8.2f} us/step")
    print(f"ratio MuJoCo / vigil, as called from Python: {t_mujoco / t_ours:5.2f}")
    print(f"ratio MuJoCo / vigil, call overhead removed: {mujoco_net / ours_net:5.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
