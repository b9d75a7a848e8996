"""Scene files: validation and loading (the format is documented in ``vigil_planner::scene``)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from vigil._core import scene as _scene


def check(path: str | Path) -> list[str]:
    """Problems of the scene file, one ``file:line:column: field: reason`` line each (empty if valid)."""
    return list(_scene.check(str(path)))


def load(path: str | Path) -> dict[str, Any]:
    """The validated scene as a dict (SI units, radians); raises ValueError if it is invalid."""
    return json.loads(_scene.load_json(str(path)))
