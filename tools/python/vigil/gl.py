"""Headless OpenGL for MuJoCo rendering.

MuJoCo reads ``MUJOCO_GL`` once, when it is imported, so the backend must be chosen before any
``import mujoco``. :func:`select_backend` honours a ``MUJOCO_GL`` already set; otherwise it
probes EGL (Mesa's llvmpipe on machines without a GPU), then OSMesa, each in a subprocess so
that a failed probe cannot poison this interpreter.
"""

from __future__ import annotations

import os
import subprocess
import sys

BACKENDS = ("egl", "osmesa")

_PROBE = """
import mujoco
ctx = mujoco.GLContext(16, 16)
ctx.make_current()
from OpenGL import GL
print(GL.glGetString(GL.GL_RENDERER).decode())
ctx.free()
"""


def probe(backend: str, timeout: float = 60.0) -> tuple[bool, str]:
    """Whether MuJoCo can open a ``backend`` context here, and the GL renderer string or error."""
    env = dict(os.environ, MUJOCO_GL=backend, PYOPENGL_PLATFORM=backend)
    try:
        out = subprocess.run(
            [sys.executable, "-c", _PROBE],
            check=False,
            env=env,
            capture_output=True,
            text=True,
            timeout=timeout,
        )
    except subprocess.TimeoutExpired:
        return False, f"timed out after {timeout:.0f} s"
    if out.returncode == 0:
        return True, out.stdout.strip().splitlines()[-1]
    lines = (out.stderr or out.stdout).strip().splitlines()
    return False, lines[-1] if lines else f"exit status {out.returncode}"


def select_backend() -> tuple[str, str]:
    """Sets ``MUJOCO_GL`` (and ``PYOPENGL_PLATFORM``) to a working backend; returns it and its
    renderer string. Raises RuntimeError naming each backend's failure if none works."""
    if "mujoco" in sys.modules:
        backend = os.environ.get("MUJOCO_GL", "")
        return backend, "(mujoco already imported; backend fixed at import)"
    wanted = os.environ.get("MUJOCO_GL")
    candidates = (wanted,) if wanted else BACKENDS
    failures = []
    for backend in candidates:
        ok, detail = probe(backend)
        if ok:
            os.environ["MUJOCO_GL"] = backend
            os.environ["PYOPENGL_PLATFORM"] = backend
            return backend, detail
        failures.append(f"{backend}: {detail}")
    raise RuntimeError(
        "no headless OpenGL backend works ("
        + "; ".join(failures)
        + "). Install Mesa's EGL and OSMesa: `make setup` (Debian packages libegl1 "
        "libegl-mesa0 libgl1-mesa-dri libopengl0 libosmesa6)."
    )
