"""Footprints on the Python side: the one reader of footprint lists, plans and ``vigil synth
--json`` paths, and the sole drawn under a footprint.

A footprint is ``(foot, x, y, theta)``: ``foot`` is ``"left"`` or ``"right"``, (x, y) the sole
centre and theta the sole's heading, world frame, metres, radians (vigil-geom's ``Footprint``;
JSON ``{"foot", "x", "y", "theta"}`` in a top-level ``footprints`` array, as the planner
writes it and the Rust reader ``vigil_geom::footprints_from_json`` reads it).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from vigil.errors import UserError

Footprint = tuple[str, float, float, float]

COORDINATE_LIMIT = 10_000.0
"""Largest |x|, |y| of a footprint, metres: the scene files' coordinate range."""


def _default_sole() -> tuple[float, float]:
    from vigil._core import synthesis

    length, width = synthesis.SOLE
    return float(length), float(width)


SOLE: tuple[float, float] = _default_sole()
"""The default sole, (length along the foot, width across), metres: vigil-geom's ``Sole``."""


def read(path: str | Path) -> list[Footprint]:
    """The footprints of the JSON file ``path`` (a footprint list, a ``vigil plan`` plan or a
    ``vigil synth --json`` path). Raises UserError naming the file, and the line or the
    footprint index and field."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as e:
        raise UserError(f"{path}: cannot read: {e.strerror or e}") from e
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as e:
        raise UserError(f"{path}: line {e.lineno} column {e.colno}: malformed JSON: {e.msg}") from e
    return of_document(doc, str(path))


def of_document(doc: Any, origin: str = "document") -> list[Footprint]:
    """The footprints of a parsed JSON document ``{"footprints": [{"foot", "x", "y", "theta"},
    …]}`` (other fields ignored), checked: foot ``"left"``/``"right"``, finite numbers,
    |x|, |y| ≤ :data:`COORDINATE_LIMIT`. Raises UserError starting with ``origin``."""
    if not isinstance(doc, dict) or "footprints" not in doc:
        raise UserError(
            f"{origin}: expected an object with a `footprints` array (a footprint list, a plan,"
            " or a path from `vigil synth --json`)"
        )
    items = doc["footprints"]
    if not isinstance(items, list):
        raise UserError(f"{origin}: `footprints` must be an array")
    out = []
    for i, item in enumerate(items):
        if not isinstance(item, dict):
            raise UserError(f"{origin}: footprint {i}: expected an object")
        foot = item.get("foot")
        if foot not in ("left", "right"):
            raise UserError(
                f'{origin}: footprint {i}: field `foot` is {foot!r}, expected "left" or "right"'
            )
        values = []
        for field in ("x", "y", "theta"):
            v = item.get(field)
            if isinstance(v, bool) or not isinstance(v, int | float):
                raise UserError(
                    f"{origin}: footprint {i}: field `{field}` must be a number, got {v!r}"
                )
            if not math.isfinite(v):
                raise UserError(
                    f"{origin}: footprint {i}: field `{field}` must be a finite number, got {v!r}"
                )
            if field != "theta" and abs(v) > COORDINATE_LIMIT:
                raise UserError(
                    f"{origin}: footprint {i}: field `{field}` must lie in "
                    f"[-{COORDINATE_LIMIT:g}, {COORDINATE_LIMIT:g}] m (the scene files' range), "
                    f"got {v!r}"
                )
            values.append(float(v))
        out.append((foot, *values))
    return out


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
