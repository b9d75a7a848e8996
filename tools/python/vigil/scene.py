"""Scene files: validation and loading (the format is documented in ``vigil_planner::scene``
and ``docs/scene-format.md``).

:func:`read` gives the typed :class:`Scene` (``vigil._core.scene.Scene``): ``bounds``,
``robot`` (radius, fov, range, camera_offset, …), ``planner`` (q_backward, …), ``landmarks``
(name, position, kind, facing, …), ``obstacles`` (polygon, height), ``query``; its
``to_dict()`` is the scene's document, which :func:`load` returns.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from vigil._core import scene as _scene

Scene = _scene.Scene


def check(path: str | Path) -> list[str]:
    """Problems of the scene file, one ``file:line:column: field: reason`` line each (empty if valid)."""
    return list(_scene.check(str(path)))


def read(path: str | Path) -> Scene:
    """The validated scene (SI units, radians); raises ValueError listing every problem."""
    return Scene.load(str(path))


def load(path: str | Path) -> dict[str, Any]:
    """The validated scene as its document, a dict (SI units, radians); raises ValueError if
    it is invalid."""
    return read(path).to_dict()
