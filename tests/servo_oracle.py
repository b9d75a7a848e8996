"""The point interaction matrix written out with NumPy, independently of the crate: the oracle
the servo's Python API and command-line tests compare against."""

from __future__ import annotations

import numpy as np


def point_interaction(xy: np.ndarray, z: np.ndarray) -> np.ndarray:
    """The 2×6 rows of each normalised point (x, y) at depth Z, stacked: optical frame (x right,
    y down, z forward), screw (v, ω)."""
    rows = []
    for (x, y), d in zip(xy, z, strict=True):
        rows.append([-1 / d, 0, x / d, x * y, -(1 + x * x), y])
        rows.append([0, -1 / d, y / d, 1 + y * y, -x * y, -x])
    return np.array(rows)
