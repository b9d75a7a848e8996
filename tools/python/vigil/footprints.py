"""Footprints on the Python side: the typed :class:`Footprint` and the reader of footprint
lists, plans and ``vigil synth --json`` paths, and the sole drawn under a footprint.

A :class:`Footprint` is vigil-geom's (``vigil._core.geom.Footprint``): ``foot`` is ``"left"``
or ``"right"``, (``x``, ``y``) the sole centre and ``theta`` the sole's heading, world frame,
metres, radians. It unpacks, indexes and compares like the tuple ``(foot, x, y, theta)``, which
the functions taking footprints accept too. In JSON it is ``{"foot", "x", "y", "theta"}`` in a
top-level ``footprints`` array, as the planner writes it; :func:`read` and :func:`of_document`
are calls into vigil-geom's one reader (``vigil_geom::footprints_from_json``), which checks
every field and names the footprint, the field and the value at fault.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from vigil._core import geom as _geom
from vigil.errors import UserError

Footprint = _geom.Footprint

COORDINATE_LIMIT: float = _geom.MAX_COORDINATE
"""Largest |x|, |y| of a footprint, metres: the scene files' coordinate range."""


def _default_sole() -> tuple[float, float]:
    from vigil._core import synthesis

    length, width = synthesis.SOLE
    return float(length), float(width)


SOLE: tuple[float, float] = _default_sole()
"""The default sole, (length along the foot, width across), metres: vigil-geom's ``Sole``."""


def _of_text(text: str, origin: str) -> list[Footprint]:
    try:
        return _geom.read_footprints(text)
    except ValueError as e:
        raise UserError(f"{origin}: {e}") from None


def read(path: str | Path) -> list[Footprint]:
    """The footprints of the JSON file ``path`` (a footprint list, a ``vigil plan`` plan or a
    ``vigil synth --json`` path). Raises UserError naming the file, and the line and column
    of malformed JSON or the footprint's index and field."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as e:
        raise UserError(f"{path}: cannot read: {e.strerror or e}") from e
    except UnicodeDecodeError as e:
        raise UserError(f"{path}: not UTF-8 text (byte {e.start}): {e.reason}") from None
    return _of_text(text, str(path))


def _plain(value: Any) -> Any:
    if isinstance(value, Footprint):
        return value.to_dict()
    raise TypeError(f"{type(value).__name__} is not a JSON value")


def of_document(doc: Any, origin: str = "document") -> list[Footprint]:
    """The footprints of a parsed JSON document ``{"footprints": [{"foot", "x", "y", "theta"},
    …]}`` (other fields ignored), checked as :func:`read` checks a file: foot
    ``"left"``/``"right"``, finite numbers, |x|, |y| ≤ :data:`COORDINATE_LIMIT`. Raises
    UserError starting with ``origin``."""
    if isinstance(doc, dict) and "footprints" in doc:
        doc = {"footprints": doc["footprints"]}
    try:
        text = json.dumps(doc, allow_nan=True, default=_plain)
    except (TypeError, ValueError, RecursionError) as e:
        raise UserError(f"{origin}: not a JSON document: {e}") from None
    return _of_text(text, origin)


def sole_corners(x: float, y: float, theta: float, sole: tuple[float, float] = SOLE) -> np.ndarray:
    """The four corners (4×2, world frame, metres) of a sole of ``sole`` = (length, width) at
    the footprint (x, y, theta), counter-clockwise from front right (vigil-geom's
    ``Sole::corners``)."""
    from vigil._core import synthesis

    length, width = sole
    return np.asarray(
        synthesis.sole_corners(float(x), float(y), float(theta), float(length), float(width)),
        float,
    )
