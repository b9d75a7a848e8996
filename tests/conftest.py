"""Shared fixtures: the repository root, a runner for the ``vigil`` command line, a runner for
headless ``vigil simulate`` and the settled part of a closed loop's visual error."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from vigil import render

# MuJoCo binds its OpenGL backend when first imported, and test modules import it: choose the
# backend (EGL, else OSMesa, or MUJOCO_GL as set) before they are collected.
render.select_backend()

REPO = Path(__file__).resolve().parent.parent


@pytest.fixture
def repo() -> Path:
    return REPO


@pytest.fixture(scope="session")
def vigil():
    """Runs ``python -m vigil ARGS`` from the repository root; returns the CompletedProcess."""

    def run(*args: str, timeout: float = 300) -> subprocess.CompletedProcess:
        return subprocess.run(
            [sys.executable, "-m", "vigil", *args],
            check=False,
            cwd=REPO,
            capture_output=True,
            text=True,
            encoding="utf-8",
            timeout=timeout,
        )

    return run


@pytest.fixture(scope="session")
def simulate(vigil):
    """Runs ``vigil simulate SCENE -o OUT ARGS`` without videos, Rerun or progress bars, asserts
    it succeeded, and returns its ``metrics.json`` and the frames of its ``frames.json``."""

    def run(scene: str, out: Path, *args: str, timeout: float = 1800) -> tuple[dict, list[dict]]:
        res = vigil(
            "simulate",
            scene,
            "-o",
            str(out),
            *args,
            "--no-video",
            "--no-rerun",
            "--quiet",
            timeout=timeout,
        )
        assert res.returncode == 0, res.stderr
        metrics = json.loads((out / "metrics.json").read_text())
        return metrics, json.loads((out / "frames.json").read_text())["frames"]

    return run


def settled_errors(frames: list[dict], settle: float) -> list[float]:
    """The visual error of the frames more than ``settle`` seconds after the last
    (re-)acquisition: the first frame where the landmark is detected after a change of guiding
    landmark or after frames without a detection (the start counts as one)."""
    acquired, previous, seen, out = 0.0, frames[0]["guiding"], True, []
    for f in frames:
        if f["guiding"] != previous:
            previous, seen = f["guiding"], False
        if f["error_norm"] is None or not f["detected"]:
            seen = False
            continue
        if not seen:
            acquired, seen = f["t"], True
        if f["t"] - acquired > settle:
            out.append(f["error_norm"])
    return out


@pytest.fixture(scope="session")
def settled():
    """[`settled_errors`] as a fixture."""
    return settled_errors
