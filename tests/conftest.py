"""Shared fixtures: the repository root and a runner for the ``vigil`` command line."""

from __future__ import annotations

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


@pytest.fixture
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
