"""The benchmark's two stacks of tasks compute the same thing: vigil's Rust stack
(``vigil._core.walk.SotBenchmark``) and the same four levels written with Pinocchio + NumPy in
``bench/sot_vs_pinocchio.py`` give the same task errors and the same q̇ (no timing here)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import mujoco
import numpy as np
import pytest

REPO = Path(__file__).resolve().parent.parent
pytest.importorskip("pinocchio")


def bench_module():
    spec = importlib.util.spec_from_file_location(
        "sot_vs_pinocchio", REPO / "bench/sot_vs_pinocchio.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_vigil_and_pinocchio_give_the_same_errors_and_joint_velocities():
    from vigil._core import walk as core

    bench = bench_module()
    mj = mujoco.MjModel.from_xml_path(str(bench.MJCF))
    q = bench.configuration(mj)
    feet, com, points, desired = bench.targets(mj, q)
    rust = core.SotBenchmark(str(bench.MODEL_JSON), feet, com, points, desired)
    stack = bench.PinocchioStack(mj, feet, com, points, desired)
    qp = bench.to_pinocchio(q)

    qdot = rust.solve(q)
    levels = stack.levels(qp)
    for i, (e, _) in enumerate(levels):
        np.testing.assert_allclose(rust.error(i), e, atol=1e-12, err_msg=f"level {i}")
    assert np.count_nonzero(np.any(levels[2][1] != 0, axis=1)) > 0, "joint-limit level inactive"
    assert np.abs(levels[1][0]).max() > 0.01, "gaze level already satisfied"

    qdot_pin = stack.solve(qp)
    rotation = np.zeros(9)
    mujoco.mju_quat2Mat(rotation, q[3:7])
    qdot_pin[:3] = rotation.reshape(3, 3) @ qdot_pin[:3]
    assert np.abs(qdot).max() > 0.1
    np.testing.assert_allclose(qdot, qdot_pin, atol=1e-8 * np.abs(qdot).max())
