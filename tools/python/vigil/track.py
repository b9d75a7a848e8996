"""Tracking landmarks through a recorded image sequence (``vigil track``).

AprilTags go through :class:`vigil._core.track.TagTracker` (vigil's detector, pose and
per-tag tracking state); CAD-modelled landmarks through ViSP's model-based tracker
(:class:`vigil._core.visp.ModelTracker`). The result is a JSON-ready dict; see
:func:`track_sequence`.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from vigil._core import camera as _camera
from vigil._core import sequence as _sequence
from vigil._core import track as _track
from vigil._core import vision as _vision
from vigil.errors import UserError
from vigil.progress import bar


def load_camera(path: str | Path):
    try:
        return _camera.Camera.load(Path(path))
    except ValueError as err:
        raise UserError(str(err)) from err


def open_sequence(spec: str, camera_path: str | Path | None) -> dict[str, Any]:
    try:
        return _sequence.open(spec, None if camera_path is None else Path(camera_path))
    except ValueError as err:
        raise UserError(str(err)) from err


def load_frame(path: str) -> np.ndarray:
    try:
        return _vision.load_gray(path)
    except (ValueError, OSError) as err:
        raise UserError(str(err)) from err


def make_model_tracker(settings: Path, model: Path, init: Path):
    from vigil._core import visp

    if init.suffix != ".pos":
        raise UserError(
            f"{init}: unsupported initialisation file; give a ViSP pose file (.pos: "
            "tx ty tz θux θuy θuz, metres and radians)"
        )
    try:
        tracker = visp.ModelTracker(str(settings), str(model))
        tracker.init_from_pose_file(str(init))
    except (ValueError, OSError, RuntimeError) as err:
        raise UserError(str(err)) from err
    return tracker


def track_sequence(
    spec: str,
    camera_path: str | Path,
    tags: tuple[str, float] | None = None,
    model: tuple[Path, Path, Path] | None = None,
    quiet: bool = False,
    on_frame: Callable[[np.ndarray, dict[str, Any]], None] | None = None,
    reinit: bool = True,
) -> dict[str, Any]:
    """Tracks the landmarks of ``spec`` (a folder, ``%0Nd`` pattern or glob of images).

    ``tags`` = (family, size in metres) tracks every tag of that family; ``model`` =
    (tracker settings XML, ``.cao`` model, ``.pos`` initial pose) tracks a CAD model with ViSP.
    Returns ``{"camera": {...}, "frames": [{"index", "file", "detections": [...], "lost":
    [ids], "model": {...} | None}]}``; corners follow vigil's pixel-centre convention.
    ``on_frame(image, frame_record)`` is called after each frame (e.g. to draw a video).
    With ``reinit``, a frame where the model is lost re-initialises the tracker at the last
    pose that was not lost (the prediction), taking effect on the next frame; such frames carry
    ``"reinitialised": true``.
    """
    if tags is None and model is None:
        raise UserError(
            "nothing to track: give --tags FAMILY with --tag-size, or --model with --init"
        )
    cam = load_camera(camera_path)
    seq = open_sequence(spec, camera_path)
    frames = seq["frames"]
    tag_tracker = None
    if tags is not None:
        family, size = tags
        try:
            tag_tracker = _track.TagTracker(family, size, cam)
        except ValueError as err:
            raise UserError(str(err)) from err
    model_tracker = make_model_tracker(*model) if model is not None else None
    last_good = None
    progress = bar(len(frames), "track", quiet=quiet)
    records = []
    for frame in frames:
        image = load_frame(frame["path"])
        record: dict[str, Any] = {
            "index": frame["index"],
            "file": frame["path"],
            "stamp": frame["stamp"],
            "detections": [],
            "lost": [],
            "model": None,
        }
        if tag_tracker is not None:
            for obs in tag_tracker.process(image):
                if obs["corners"] is None:
                    record["lost"].append(obs["id"])
                    continue
                record["detections"].append(
                    {
                        "family": tags[0],
                        "id": obs["id"],
                        "corners": obs["corners"],
                        "cMo": obs["cMo"],
                        "error": obs["error"],
                        "state": obs["state"],
                        "verdict": obs["verdict"],
                        "reason": obs["reason"],
                    }
                )
        if model_tracker is not None:
            try:
                result = model_tracker.track(image)
            except (ValueError, RuntimeError) as err:
                raise UserError(f"{frame['path']}: {err}") from err
            lost = bool(result["lost"])
            record["model"] = {
                "cMo": np.asarray(result["cMo"]).tolist(),
                "projection_error": result["projection_error"],
                "lost": lost,
                "reinitialised": False,
            }
            if not lost:
                last_good = np.asarray(result["cMo"], dtype=float)
            elif reinit and last_good is not None:
                model_tracker.init_from_pose(last_good)
                record["model"]["reinitialised"] = True
        records.append(record)
        if on_frame is not None:
            on_frame(image, record)
        progress.update()
    progress.close()
    return {"camera": cam.to_dict(), "source": seq["source"], "frames": records}
