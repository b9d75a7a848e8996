"""Planning among obstacles with one or several landmarks (paper §4.3–4.4), over the Rust
planner ``vigil_planner::plan``: build the free spaces and roadmaps of a scene once, then answer
queries. Poses are ``(x, y, theta)`` in metres and radians, in the world frame.

>>> from vigil.planner import Planner
>>> planner = Planner("datasets/scenes/two_landmarks.toml")
>>> plan = planner.plan()            # the scene's [query]; or plan(start, goal, seed=…)
>>> plan.ok, round(plan.cost, 3), len(plan.switches()), len(plan.footprints)

A :class:`Plan` (``vigil._core.planner.Plan``) is typed: ``segments``, ``samples``, ``gaze``
(the landmark schedule), ``switches()``, ``footprints`` (:class:`vigil.footprints.Footprint`),
``cost``, ``length``, ``backward_fraction``, ``stats``; ``to_json()`` is the document
``vigil plan`` writes (``docs/planner.md``). ``Planner.scene`` is the typed
:class:`vigil.scene.Scene`.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from vigil._core import planner as _planner
from vigil.scene import Scene

Pose = tuple[float, float, float]

Plan = _planner.Plan
"""One answer of :meth:`Planner.plan` (``vigil._core.planner.Plan``)."""


def _pose(name: str, p: Sequence[float] | None) -> Pose | None:
    if p is None:
        return None
    values = tuple(float(v) for v in p)
    if len(values) != 3:
        raise ValueError(f"{name}: expected (x, y, theta), got {len(values)} values")
    return values  # type: ignore[return-value]


class Planner:
    """The planner of one scene file: free spaces and roadmaps are built here, once.

    Raises ``ValueError`` listing every problem when the file is not a valid scene."""

    def __init__(self, scene: str | Path):
        self.path = Path(scene)
        self._core = _planner.Planner(str(self.path))
        self.scene: Scene = self._core.scene
        self._geometry: dict[str, Any] | None = None

    def query(self) -> tuple[Pose, Pose] | None:
        """The scene's ``[query]`` (start, goal), or None."""
        return self._core.scene_query()

    def plan(
        self,
        start: Sequence[float] | None = None,
        goal: Sequence[float] | None = None,
        *,
        seed: int | None = None,
        shortcut_iterations: int | None = None,
        time_limit: float | None = None,
    ) -> Plan:
        """The plan from ``start`` to ``goal`` (default: the scene's query). ``seed`` and
        ``shortcut_iterations`` default to the scene's ``[planner]``; ``time_limit`` is in
        seconds. A pose that breaks the scene's rules raises ``ValueError``; a well-formed
        query without a path gives a plan with ``ok == False`` and a ``reason``."""
        a, b = _pose("start", start), _pose("goal", goal)
        if a is None or b is None:
            q = self.query()
            if q is None:
                raise ValueError(f"{self.path}: the scene has no [query]; give start and goal")
            a = a if a is not None else q[0]
            b = b if b is not None else q[1]
        if seed is not None and seed < 0:
            raise ValueError(f"seed: must be a non-negative integer, got {seed}")
        if shortcut_iterations is not None and shortcut_iterations < 0:
            raise ValueError(
                f"shortcut_iterations: must be a non-negative integer, got {shortcut_iterations}"
            )
        return self._core.plan(a, b, seed, shortcut_iterations, time_limit)

    def geometry(self) -> dict[str, Any]:
        """What was built, for figures: ``collision_free`` polygons and, per landmark, its
        ``free_space`` polygons and ``roadmap`` (``nodes`` [[x, y]], ``edges`` [[i, j]])."""
        if self._geometry is None:
            self._geometry = json.loads(self._core.geometry_json())
        return self._geometry
