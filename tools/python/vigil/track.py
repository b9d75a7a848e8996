"""Tracking landmarks through a recorded image sequence (``vigil track``).

AprilTags go through :class:`vigil._core.track.TagTracker` (vigil's detector, pose and
per-tag tracking state); CAD-modelled landmarks through ViSP's model-based tracker
(:class:`vigil._core.visp.ModelTracker`). The result is a JSON-ready dict; see
:func:`track_sequence`.
"""

from __future__ import annotations

import tempfile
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
    camera_path: str | Path | None,
    tags: tuple[str, float] | None = None,
    model: tuple[Path, Path, Path] | None = None,
    quiet: bool = False,
    on_frame: Callable[[np.ndarray, dict[str, Any]], None] | None = None,
    reinit: bool = True,
    options=None,
    source=None,
) -> dict[str, Any]:
    """Tracks the landmarks of ``spec``: a folder, ``%0Nd`` pattern or glob of images, a ROS
    bag or a video (:mod:`vigil.recorded`; ``options`` a :class:`vigil.recorded.Options`), or
    the already opened ``source``.

    ``tags`` = (family, size in metres) tracks every tag of that family; ``model`` =
    (tracker settings XML, ``.cao`` model, ``.pos`` initial pose) tracks a CAD model with ViSP.
    Returns ``{"camera": {...}, "source": ..., "frames": [{"index", "file", "stamp",
    "detections": [...], "lost": [ids], "model": {...} | None}]}``; corners follow vigil's
    pixel-centre convention. ``on_frame(image, frame_record)`` is called after each frame
    (e.g. to draw a video). With ``reinit``, a frame where the model is lost re-initialises
    the tracker at the last pose that was not lost (the prediction), taking effect on the next
    frame; such frames carry ``"reinitialised": true``.

    From a bag or a video the model tracker's camera is the source's (its settings' <camera>
    block is replaced), and when that camera has lens distortion the model tracker (and
    ``on_frame``) get undistorted frames; tags are detected on the frames as recorded.
    """
    from vigil import recorded

    if tags is None and model is None:
        raise UserError(
            "nothing to track: give --tags FAMILY with --tag-size, or --model with --init"
        )
    if source is None:
        source = recorded.open_source(spec, camera_path, options)
    cam = source.camera
    tag_tracker = None
    if tags is not None:
        family, size = tags
        try:
            tag_tracker = _track.TagTracker(family, size, cam)
        except ValueError as err:
            raise UserError(str(err)) from err
    undistort = None
    with tempfile.TemporaryDirectory(prefix="vigil-track-") as tmp:
        model_tracker = None
        if model is not None:
            settings = model[0]
            if source.kind != "folder":
                settings = settings_with_camera(settings, cam, Path(tmp))
                if cam.to_dict()["distortion"] is not None:
                    undistort = undistorter(cam)
            model_tracker = make_model_tracker(settings, model[1], model[2])
        last_good = None
        progress = bar(source.count or None, "track", quiet=quiet)
        records = []
        for frame, image in source.frames():
            record: dict[str, Any] = {
                **frame,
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
                if undistort is not None:
                    image = undistort(image)
                try:
                    result = model_tracker.track(image)
                except (ValueError, RuntimeError) as err:
                    where = frame["file"] or f"frame {frame['index']}"
                    raise UserError(f"{where}: {err}") from err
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
    return {"camera": cam.to_dict(), "source": source.description, "frames": records}


def settings_with_camera(settings: Path, cam, folder: Path) -> Path:
    """A copy of ViSP tracker ``settings`` in ``folder`` whose ``<camera>`` block holds
    ``cam``'s intrinsics (no distortion: the model tracker is given undistorted frames)."""
    import xml.etree.ElementTree as ET

    try:
        tree = ET.parse(settings)
    except (OSError, ET.ParseError) as err:
        raise UserError(f"{settings}: cannot read the tracker settings: {err}") from err
    root = tree.getroot()
    block = root.find("camera")
    if block is None:
        block = ET.SubElement(root, "camera")
    d = cam.to_dict()
    for key in ("u0", "v0", "px", "py"):
        node = block.find(key)
        if node is None:
            node = ET.SubElement(block, key)
        node.text = repr(float(d[key]))
    out = folder / "tracker.xml"
    tree.write(out)
    return out


def undistorter(cam) -> Callable[[np.ndarray], np.ndarray]:
    """A function removing ``cam``'s distortion from an image (bilinear remap, the same
    intrinsics: the result is seen by ``cam.undistorted()``)."""
    import cv2

    from vigil import camera_files

    k = np.asarray(cam.matrix(), float)
    dist = np.asarray(camera_files.opencv_coeffs(cam), float)
    maps: dict[tuple[int, int], tuple[np.ndarray, np.ndarray]] = {}

    def apply(image: np.ndarray) -> np.ndarray:
        h, w = image.shape
        if (w, h) not in maps:
            maps[(w, h)] = cv2.initUndistortRectifyMap(k, dist, None, k, (w, h), cv2.CV_16SC2)
        m1, m2 = maps[(w, h)]
        return cv2.remap(image, m1, m2, cv2.INTER_LINEAR)

    return apply
