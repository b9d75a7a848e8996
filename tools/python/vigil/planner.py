"""Planning among obstacles with one or several landmarks (paper §4.3–4.4), over the Rust
planner ``vigil_planner::plan``: build the free spaces and roadmaps of a scene once, then answer
queries. Poses are ``(x, y, theta)`` in metres and radians, in the world frame.

>>> from vigil.planner import Planner
>>> planner = Planner("datasets/scenes/two_landmarks.toml")
>>> plan = planner.plan()            # the scene's [query]; or plan(start, goal, seed=…)
>>> plan.ok, round(plan.cost, 3), plan.stats["switches"]
"""

from __future__ import annotations

import itertools
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from vigil._core import planner as _planner

Pose = tuple[float, float, float]


class Plan:
    """One answer of :meth:`Planner.plan`: the fields of ``plan.json`` (``docs/planner.md``)."""

    def __init__(self, doc: dict[str, Any]):
        self._doc = doc

    @property
    def ok(self) -> bool:
        """Whether a path was found (``status == "ok"``)."""
        return self._doc["status"] == "ok"

    def __getattr__(self, name: str) -> Any:
        try:
            return self._doc[name]
        except KeyError:
            raise AttributeError(name) from None

    def switches(self) -> list[dict[str, Any]]:
        """Where the guiding landmark changes: ``{"x", "y", "from", "to"}`` per switch."""
        out = []
        segs = self._doc["segments"]
        for a, b in itertools.pairwise(segs):
            if a["landmark"] != b["landmark"]:
                out.append(
                    {
                        "x": b["start"][0],
                        "y": b["start"][1],
                        "from": a["landmark"],
                        "to": b["landmark"],
                    }
                )
        return out

    def to_json(self) -> dict[str, Any]:
        """The plan as the JSON document ``vigil plan`` writes."""
        return self._doc

    def __repr__(self) -> str:
        if self.ok:
            return (
                f"Plan(ok, cost={self.cost:.3f} m, length={self.length:.3f} m, "
                f"segments={len(self.segments)}, switches={self.stats['switches']})"
            )
        return f"Plan(no_path: {self.reason})"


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
        self.scene: dict[str, Any] = json.loads(self._core.scene_json())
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
        text = self._core.plan(a, b, seed, shortcut_iterations, time_limit)
        return Plan(json.loads(text))

    def geometry(self) -> dict[str, Any]:
        """What was built, for figures: ``collision_free`` polygons and, per landmark, its
        ``free_space`` polygons and ``roadmap`` (``nodes`` [[x, y]], ``edges`` [[i, j]])."""
        if self._geometry is None:
            self._geometry = json.loads(self._core.geometry_json())
        return self._geometry
