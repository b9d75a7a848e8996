"""Optimal free-space paths keeping a landmark in view (paper §4.2; ``vigil_planner::synthesis``).

World frame, metres; angles in radians. The bearing φ of the landmark is measured
counter-clockwise from the robot's heading; the field of view is φ− ≤ φ ≤ φ+.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from vigil._core import synthesis as _synthesis
from vigil._core.geom import Footprint

FovSpec = float | Sequence[float]


def fov_bounds(fov: FovSpec) -> tuple[float, float]:
    """(φ−, φ+) in radians from a half-angle ``Φ`` (|φ| ≤ Φ) or a pair ``(φ−, φ+)``."""
    if isinstance(fov, numbers.Real):
        return -float(fov), float(fov)
    values = [float(v) for v in fov]
    if len(values) == 1:
        return -values[0], values[0]
    if len(values) != 2:
        raise ValueError(f"fov: expected a half-angle or (min, max), got {len(values)} numbers")
    return values[0], values[1]


@dataclass(frozen=True)
class Path:
    """A synthesised path (world frame)."""

    _core: Any

    @property
    def word(self) -> str:
        """The word, e.g. ``"L S+ R S- L"`` (R only where the heading changes)."""
        return self._core.word

    @property
    def cost(self) -> float:
        """Forward length plus Q times backward length, metres."""
        return self._core.cost

    @property
    def length(self) -> float:
        """Distance travelled, metres."""
        return self._core.length

    @property
    def segments(self) -> list[dict[str, Any]]:
        """Dicts with kind (spiral/line/rotate), sign (+/-/None), direction, length, cost, start, end."""
        return self._core.segments

    @property
    def optimality(self) -> dict[str, Any]:
        """``{"kind": "optimal"}`` or ``{"kind": "epsilon-optimal", "r_min": …, "excess_bound": …}``."""
        return self._core.optimality

    def sample(self, ds: float = 0.01, dtheta: float = math.radians(1.0)) -> np.ndarray:
        """(N, 5) array x, y, θ, φ, dir: both ends, at most ``ds`` m of travel and ``dtheta`` rad of turn apart."""
        return self._core.sample(float(ds), float(dtheta))

    def footprints(
        self, step_length: float = 0.2, step_width: float = 0.19, max_turn: float = 0.3
    ) -> list[Footprint]:
        """The footprints along the path (:class:`vigil.footprints.Footprint`: foot
        ``"left"``/``"right"``, x, y, θ, world frame): vigil-planner's one footprint generator (paper §4.4) — double support at
        the start, before each cusp and rotation in place and at the goal, steps of at most
        ``step_length`` m and ``max_turn`` rad, feet ``step_width`` m apart."""
        try:
            return self._core.footprints(float(step_length), float(step_width), float(max_turn))
        except ValueError as err:
            raise ValueError(str(err)) from None

    def __repr__(self) -> str:
        return f"Path(word={self.word!r}, cost={self.cost:.6g}, length={self.length:.6g})"


def shortest(
    start: Sequence[float],
    goal: Sequence[float],
    landmark: Sequence[float],
    fov: FovSpec,
    q: float = 1.0,
    r_min: float | None = None,
    r_max: float | None = None,
) -> Path:
    """The cheapest path from pose ``start`` = (x, y, θ) to ``goal`` keeping ``landmark`` in view.

    ``fov`` is a half-angle or ``(φ−, φ+)`` (radians); backward metres cost ``q`` ≥ 1;
    ``r_min``/``r_max`` are the sensor's range limits (default 1 % of the smaller start/goal
    distance, none). Raises ``ValueError`` naming the faulty field.
    """
    lo, hi = fov_bounds(fov)
    core = _synthesis.shortest(
        _triple(start, "start"),
        _triple(goal, "goal"),
        _pair(landmark, "landmark"),
        lo,
        hi,
        float(q),
        None if r_min is None else float(r_min),
        None if r_max is None else float(r_max),
    )
    return Path(core)


def partition(
    start: Sequence[float],
    landmark: Sequence[float],
    fov: FovSpec,
    q: float,
    goals: np.ndarray,
    r_min: float | None = None,
) -> list[str]:
    """Motion word of the optimal path to each goal of the (N, 2) array (``"W9"``: none exists)."""
    lo, hi = fov_bounds(fov)
    points = np.ascontiguousarray(goals, dtype=float).reshape(-1, 2)
    return _synthesis.partition(
        _triple(start, "start"), _pair(landmark, "landmark"), lo, hi, float(q), points, r_min
    )


def _triple(values: Sequence[float], name: str) -> tuple[float, float, float]:
    v = [float(x) for x in values]
    if len(v) != 3:
        raise ValueError(f"{name}: expected (x, y, theta), got {len(v)} numbers")
    return v[0], v[1], v[2]


def _pair(values: Sequence[float], name: str) -> tuple[float, float]:
    v = [float(x) for x in values]
    if len(v) != 2:
        raise ValueError(f"{name}: expected (x, y), got {len(v)} numbers")
    return v[0], v[1]
