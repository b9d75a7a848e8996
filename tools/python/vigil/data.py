"""Where vigil's data lives: the robot models and the scene files of ``datasets/``.

The folder is found, in this order:

1. ``$VIGIL_DATA``, when set (a folder with ``robots/`` and ``scenes/``);
2. ``vigil/data`` inside the installed package (a wheel carries ``datasets/`` there; in a
   checkout it is a link to the repository's ``datasets/``);
3. the ``datasets/`` folder of the checkout this module runs from.

A missing folder is a :class:`~vigil.errors.UserError` that says what was looked at.
"""

from __future__ import annotations

import os
from functools import cache
from pathlib import Path

from vigil.errors import UserError

_MARKER = Path("robots") / "hrp2c" / "hrp2c.xml"


def _candidates() -> list[Path]:
    here = Path(__file__).resolve().parent
    found = []
    if os.environ.get("VIGIL_DATA"):
        found.append(Path(os.environ["VIGIL_DATA"]))
    found.append(Path(__file__).parent / "data")
    found += [parent / "datasets" for parent in here.parents]
    return found


@cache
def root() -> Path:
    """The data folder (see the module doc for the search order)."""
    tried = _candidates()
    if os.environ.get("VIGIL_DATA"):
        chosen = tried[0]
        if not (chosen / _MARKER).is_file():
            raise UserError(f"VIGIL_DATA={chosen}: no {_MARKER} in it (expected vigil's datasets/)")
        return chosen
    for folder in tried:
        if (folder / _MARKER).is_file():
            return folder
    raise UserError(
        "vigil's data (robots, scenes) not found; looked in "
        + ", ".join(str(p) for p in tried[:3])
        + ", …; set VIGIL_DATA to the datasets/ folder"
    )


def path(relative: str | Path) -> Path:
    """A file or folder of the data, e.g. ``path("robots/hrp2c/hrp2c.xml")``."""
    return root() / relative


def robot_mjcf(name: str = "hrp2c") -> Path:
    """The MJCF of one of vigil's robots."""
    return path(Path("robots") / name / f"{name}.xml")
