"""The whole-body walk one control tick at a time (``vigil._core.walk.WalkStepper``, i.e.
``vigil_wholebody::walk::Stepper``), with an optional gaze slot — a centering and a visual task
between feet + CoM and the joint limits whose interaction matrix L and error e the caller sets
before each tick (``docs/walk.md``, "One tick at a time").

    from vigil.stepper import WalkStepper
    walker = WalkStepper(footprints, gaze_camera="head_camera")
    while not walker.done:
        walker.set_gaze(L, e)      # (k, 6) and (k,), from the servo's features
        walker.step()
        q, com, zmp = walker.q, walker.com, walker.zmp

Arrays go in and come out as NumPy float64; a wrong shape or a non-finite entry raises
``ValueError``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from vigil import data

__all__ = ["WalkStepper"]


def _floats(name: str, value) -> np.ndarray:
    try:
        return np.ascontiguousarray(value, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name}: not an array of numbers ({e})") from None


class WalkStepper:
    """A walk along ``footprints`` (:class:`vigil.footprints.Footprint` or ``(foot, x, y,
    theta)``, world frame, metres, radians; the first two are the initial stance) with the
    robot model ``model_json`` (default: the bundled HRP-2-class model's exported JSON). ``gaze_camera`` (e.g. ``"head_camera"``) adds the gaze
    slot: a 2-row centering task (``centering``) and a ``gaze_rows``-row visual task at rate
    ``gaze_gain`` (1/s). The other keywords are those of ``vigil._core.walk.track``."""

    def __init__(
        self,
        footprints,
        model_json: str | Path | None = None,
        *,
        gaze_camera: str | None = None,
        gaze_rows: int = 16,
        centering: bool = True,
        gaze_gain: float = 2.0,
        **options: Any,
    ) -> None:
        from vigil import robot
        from vigil._core import walk as core

        if model_json is None:
            model_json = robot.json_path(data.robot_mjcf())
        steps = [(str(f), float(x), float(y), float(t)) for f, x, y, t in footprints]
        self._core = core.WalkStepper(
            steps,
            str(model_json),
            gaze_camera=gaze_camera,
            gaze_rows=int(gaze_rows),
            centering=bool(centering),
            gaze_gain=float(gaze_gain),
            **options,
        )

    def step(self) -> dict[str, Any]:
        """One control tick (``dt`` seconds); returns its sample, time, errors and speeds."""
        return self._core.step()

    def set_gaze(self, L, e) -> None:
        """Sets the visual task's interaction matrix ``L`` (k, 6) and error ``e`` (k,)."""
        self._core.set_gaze(_floats("L", L), _floats("e", e))

    def set_centering(self, L, e) -> None:
        """Sets the centering task's ``L`` (k ≤ 2, 6) and ``e`` (k,)."""
        self._core.set_centering(_floats("L", L), _floats("e", e))

    def clear_gaze(self) -> None:
        """Makes the visual and centering tasks inactive."""
        self._core.clear_gaze()

    def camera_pose(self, camera: str = "head_camera") -> np.ndarray:
        """The camera's optical frame in the world (4×4), at the current configuration."""
        return self._core.camera_pose(camera)

    def pattern_arrays(self) -> dict[str, np.ndarray]:
        """The pattern's ``t`` (N), ``com`` (N×3), cart-table ``zmp`` (N×2) and ``zmp_margin``
        (N, metres, positive inside the support polygon)."""
        return self._core.pattern_arrays()

    def margins(self, points) -> np.ndarray:
        """Signed distance (metres, positive inside) of ground points (N×2, one per sample) to
        each sample's support polygon."""
        return self._core.margins(_floats("points", points))

    def __len__(self) -> int:
        return len(self._core)

    q = property(lambda self: self._core.q, doc="configuration (nq, MuJoCo qpos order)")
    qdot = property(lambda self: self._core.qdot, doc="joint velocity of the last tick (nv)")
    com = property(lambda self: self._core.com, doc="achieved CoM (3, m)")
    zmp = property(lambda self: self._core.zmp, doc="cart-table ZMP of the current sample (2, m)")
    t = property(lambda self: self._core.t, doc="current time (s)")
    dt = property(lambda self: self._core.dt, doc="control period (s)")
    sample = property(lambda self: self._core.sample, doc="current pattern sample index")
    done = property(lambda self: self._core.done, doc="whether the last sample is reached")
    has_gaze = property(lambda self: self._core.has_gaze, doc="whether there is a gaze slot")
