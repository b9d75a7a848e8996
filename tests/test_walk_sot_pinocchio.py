"""The benchmark's two stacks of tasks compute the same thing: vigil's Rust stack
(``vigil._core.walk.SotBenchmark``) and the same four levels written with Pinocchio + NumPy in
``bench/sot_vs_pinocchio.py`` give the same task errors and the same q̇ (no timing here)."""

from __future__ import annotations

import importlib.util
import subprocess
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
    qdot_pin = stack.solve(qp)
    levels = stack.levels(qp, stack.bounds)
    for i, (e, _) in enumerate(levels):
        np.testing.assert_allclose(rust.error(i), e, atol=1e-12, err_msg=f"level {i}")
    assert np.count_nonzero(np.any(levels[2][1] != 0, axis=1)) > 0, "joint-limit level inactive"
    assert np.abs(levels[1][0]).max() > 0.01, "gaze level already satisfied"

    rotation = np.zeros(9)
    mujoco.mju_quat2Mat(rotation, q[3:7])
    qdot_pin[:3] = rotation.reshape(3, 3) @ qdot_pin[:3]
    assert np.abs(qdot).max() > 0.1
    np.testing.assert_allclose(qdot, qdot_pin, atol=1e-9 * np.abs(qdot).max())


def test_the_cpp_baseline_gives_vigils_errors_and_joint_velocities(tmp_path):
    """``bench/sot_cpp/sot_pinocchio.cpp`` (both builds, both decompositions) against vigil."""
    from vigil._core import walk as core

    bench = bench_module()
    binaries = [bench.CPP_BUILD / f"sot_pinocchio_{v}" for v in bench.CPP_VARIANTS]
    if not all(b.is_file() for b in binaries):
        pytest.skip("the C++ baseline is not built (bench/sot_cpp/build.sh, run by make bench)")
    mj = mujoco.MjModel.from_xml_path(str(bench.MJCF))
    q = bench.configuration(mj)
    feet, com, points, desired = bench.targets(mj, q)
    rust = core.SotBenchmark(str(bench.MODEL_JSON), feet, com, points, desired)
    qdot = rust.solve(q)
    problem = tmp_path / "problem.txt"
    bench.write_problem(problem, mj, q, feet, com, points, desired)
    for binary in binaries:
        for solver in ("qr", "svd"):
            cpp = bench.CppStack(binary, problem, solver)
            try:
                for i, e in enumerate(cpp.errors()):
                    np.testing.assert_allclose(e, rust.error(i), atol=1e-12, err_msg=f"level {i}")
                np.testing.assert_allclose(
                    cpp.solve(), qdot, atol=1e-9 * np.abs(qdot).max(), err_msg=binary.name
                )
            finally:
                cpp.close()


def test_the_cpp_baseline_names_what_is_wrong_with_its_problem_file(tmp_path):
    bench = bench_module()
    binary = bench.CPP_BUILD / "sot_pinocchio_generic"
    if not binary.is_file():
        pytest.skip("the C++ baseline is not built (bench/sot_cpp/build.sh, run by make bench)")
    mj = mujoco.MjModel.from_xml_path(str(bench.MJCF))
    q = bench.configuration(mj)
    good = tmp_path / "good.txt"
    bench.write_problem(good, mj, q, *bench.targets(mj, q))
    lines = good.read_text().splitlines()

    def edit(key, replacement):
        return [replacement if x.split(" ", 1)[0] == key else x for x in lines]

    cases = {
        "no camera": ([x for x in lines if not x.startswith("camera ")], "no `camera` line"),
        "short com": (edit("com", "com 1 2"), "`com`: expected 3 numbers, got 2"),
        "bad number": (edit("com", "com 1 2 x"), "`com`: not a number"),
        "unknown key": (lines + ["gaze 1"], "unknown key `gaze`"),
        "no range": (
            [x for x in lines if not x.startswith("range neck_pitch ")],
            "no `range` line for joint `neck_pitch`",
        ),
    }
    for name, (text, message) in cases.items():
        bad = tmp_path / f"{name.replace(' ', '_')}.txt"
        bad.write_text("\n".join(text) + "\n")
        run = subprocess.run(
            [str(binary), str(bad)], check=False, input="", capture_output=True, text=True
        )
        assert run.returncode == 1, name
        assert message in run.stderr, (name, run.stderr)
