"""What the closed loop sees of its guiding landmark in one rendered frame (``vigil simulate``).

Both kinds of landmark end in the same :class:`Sighting`: the landmark's points in pixels (a
tag's four detected corners; a model's front-face corners projected through the tracked pose)
and its pose ``cMo``. The gaze controller (``vigil._core.gaze.GazeWalk``, in Rust) turns those
points into normalised coordinates and their centroid into the centering task, whatever the
kind.

- Tags: libapriltag and the face's choice run in Rust with the controller, in one call
  (``vigil._core.gaze.GazeWalk.see_tags``); it fills a :class:`Sighting` for the record.
- :class:`ModelEye`: ViSP's model-based tracker (``vigil._core.visp.ModelTracker``) on the box
  ``vigil.world`` drew and wrote as ``.cao``. It is initialised from the robot's known start pose
  (``World.initial_poses()``, as the paper does) when the landmark guides from the first frame;
  when it becomes the guiding landmark later (a switch), from its map pose (the scene's position
  and facing) seen from the camera pose the robot's kinematics give. A lost frame (ViSP gave up,
  or its projection error is above the tracker's threshold) is reported as not seen; the next
  frame re-initialises the tracker at the gaze controller's prediction — the last tracked pose,
  fixed in the world, seen from where the kinematics put the camera now — and tracks from there.
  Both poses come from the controller (``map_view()``, ``predicted_pose()``): the loop has one
  landmark prediction, in Rust.

No ground truth enters: the inputs are the image, the map (the scene) and the kinematic camera
pose (q is known in kinematic mode).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np


@dataclass
class Sighting:
    """The guiding landmark in one frame."""

    seen: bool
    """Whether the frame gives the landmark's points (detected tag, model tracked)."""
    corners: np.ndarray | None
    """The landmark's points in pixels (N×2, vigil's pixel-centre convention) when seen."""
    c_m_o: np.ndarray | None
    """Its pose in the optical frame (4×4) when seen, or None."""
    state: str
    """Tracker state: a tag's (``searching``, ``tracking``, ``reacquired``, ``lost``) or
    ``unseen``; a model's ``tracking``, ``reacquired`` (first frame after a re-initialisation)
    or ``lost``."""
    detections: list[dict[str, Any]] = field(default_factory=list)
    """What to record and draw: every detected tag, or the tracked model's corners."""
    model: dict[str, Any] | None = None
    """The model tracker's state for the record (``cMo``, ``lost``, ``projection_error``,
    ``initialised``: ``start`` / ``map`` / ``predicted`` / None) or None for a tag."""
    centre: np.ndarray | None = None
    """The landmark's centre in normalised image coordinates when it is not the corners'
    centroid (a tag column's axis, from the seen face's pose), else None."""
    confident: bool = True
    """Whether the pose is good enough to become the controller's estimate of the landmark
    (what it predicts from, and a lost model tracker restarts from); a model tracked with a
    projection error above half the tracker's lost threshold is servoed on (its depth too) but
    not kept."""
    heading: bool = True
    """Whether the pose's orientation may measure the robot's heading (the drift correction):
    a model tracker's orientation of a distant box is off by degrees, its position is not."""

    def detection(self) -> dict[str, Any] | None:
        """The servo's input: ``{"corners", "cMo", "centre", "confident", "heading"}`` when
        seen, else None."""
        if not self.seen:
            return None
        return {
            "corners": self.corners,
            "cMo": self.c_m_o,
            "centre": self.centre,
            "confident": self.confident,
            "heading": self.heading,
        }


def pose_from_pos(text: str) -> np.ndarray:
    """cMo (4×4) from ViSP ``.pos`` text (tx ty tz θux θuy θuz, metres and radians)."""
    import cv2

    v = np.array([float(s) for s in text.split()], float)
    if v.shape != (6,):
        raise ValueError(f"a .pos pose has 6 numbers, got {len(v)}")
    out = np.eye(4)
    out[:3, :3] = cv2.Rodrigues(v[3:])[0]
    out[:3, 3] = v[:3]
    return out


class ModelEye:
    """One model landmark tracked with ViSP's model-based tracker.

    ``settings``: the tracker XML (``world.tracker_xml``); ``cao``: the box's ``.cao``;
    ``front``: the box's front-face corners in the object frame (4×3, ``ModelBox.front()``);
    ``start_pose``: cMo at the robot's known start pose (``World.initial_poses()``), used if
    the landmark guides at the first frame; ``klt``: KLT points besides the moving edges (the
    scene's ``tracker``)."""

    def __init__(
        self,
        name: str,
        settings: Path,
        cao: Path,
        front: np.ndarray,
        start_pose: np.ndarray | None,
        camera,
        klt: bool = True,
    ):
        from vigil._core import visp

        self.name = name
        self.tracker = visp.ModelTracker(str(settings), str(cao), klt=klt)
        self.lost_threshold = float(self.tracker.lost_threshold)
        self.front = np.asarray(front, float)
        self.start_pose = start_pose
        self.camera = camera
        self._active = False
        self._lost = False
        self.initialisations = {"start": 0, "map": 0, "predicted": 0}

    def release(self) -> None:
        """The landmark stops guiding: the next :meth:`see` initialises from the map again."""
        self._active = False

    def _init(self, image: np.ndarray, poses, first_frame: bool) -> str | None:
        if not self._active:
            self._active, self._lost = True, False
            if first_frame and self.start_pose is not None:
                c_m_o, how = self.start_pose, "start"
            else:
                c_m_o, how = poses.map_view(), "map"
        elif self._lost:
            self._lost = False
            c_m_o, how = poses.predicted_pose(), "predicted"
        else:
            return None
        self.tracker.init_from_pose(np.ascontiguousarray(c_m_o), np.ascontiguousarray(image))
        self.initialisations[how] += 1
        return how

    def see(self, image: np.ndarray, poses, first_frame: bool = False) -> Sighting:
        """Tracks the model in ``image``; ``poses`` is the gaze controller (its ``map_view()``
        and ``predicted_pose()``: this landmark's map pose and prediction, cMo, from the camera
        pose the robot's kinematics give at this frame)."""
        image = np.ascontiguousarray(image)
        how = self._init(image, poses, first_frame)
        try:
            result = self.tracker.track(image)
            c_m_o = np.asarray(result["cMo"], float)
            error = float(result["projection_error"])
            lost = bool(result["lost"] or not np.all(np.isfinite(c_m_o)) or not c_m_o[2, 3] > 0)
            failure = result.get("failure")
        except (RuntimeError, ValueError) as err:
            c_m_o, error, lost, failure = None, math.nan, True, str(err)
        corners = None
        if not lost:
            local = self.front @ c_m_o[:3, :3].T + c_m_o[:3, 3]
            if np.all(local[:, 2] > 0):
                corners = np.asarray(self.camera.project(local), float)
            else:
                lost = True
        model = {
            "name": self.name,
            "cMo": None if c_m_o is None else c_m_o.tolist(),
            "lost": lost,
            "projection_error": error if math.isfinite(error) else None,
            "initialised": how,
            "failure": failure,
        }
        if lost:
            self._lost = True
            return Sighting(False, None, None, "lost", [], model)
        state = "reacquired" if how == "predicted" else "tracking"
        listed = [{"model": self.name, "state": state, "corners": corners.tolist()}]
        confident = error <= 0.5 * self.lost_threshold
        return Sighting(
            True, corners, c_m_o, state, listed, model, confident=confident, heading=False
        )
