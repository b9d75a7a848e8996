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


@pytest.fixture(autouse=True)
def _keep_the_locale():
    """Tests that build ViSP's ModelTracker directly would leave the process's C locale at "C"
    (ViSP's XML parsing sets it; ``vigil.sight.kept_locale``), making Python's default text
    encoding ASCII for the tests after them: put it back after each test."""
    import locale

    saved = locale.setlocale(locale.LC_ALL)
    yield
    locale.setlocale(locale.LC_ALL, saved)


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
            encoding="utf-8",  # not the locale's: ViSP's XML parser may have set it to "C"
            timeout=timeout,
        )

    return run
