"""Offline visual servoing of a recorded sequence (``vigil servo``): vision, features and the
control law on every frame, as the closed loop would run them, without moving anything.

Each frame goes through :func:`vigil.track.track_sequence` (AprilTags through vigil's tag
tracker, a CAD model through ViSP's model tracker); the landmark's pose estimate and, for a
tag, its measured corners become the current features, and the servo crate's
:class:`vigil._core.servo.PointServo` computes the error and the camera velocity. The desired
features come from a desired pose (ViSP's ``cdMo``) or from the landmark seen in a desired
image. ``docs/servo.md`` ("Offline servoing") documents the output.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vigil._core import servo as _servo
from vigil._core import track as _track
from vigil.errors import UserError
from vigil.track import load_frame, make_model_tracker, settings_with_camera, track_sequence


@dataclass
class ServoOptions:
    """How the law runs: ``law`` picks L̂ (``current``, ``desired``, ``mean``), ``inverse``
    (``pinv``, ``transpose``), a constant ``gain`` (1/s) or ViSP's adaptive gain
    ``adaptive = (λ0, λ∞, λ′0)``, and the ``depth`` of the current features in L
    (``current``, ``desired``, ``mean`` or a constant in metres)."""

    law: str = "current"
    inverse: str = "pinv"
    gain: float = 0.5
    adaptive: tuple[float, float, float] | None = None
    depth: str | float = "current"


def parse_pose(text: str) -> np.ndarray:
    """``X,Y,Z,RX,RY,RZ`` (metres, θu radians, as ``vpHomogeneousMatrix(tx, ty, tz, tux, tuy,
    tuz)``) as a 4×4 homogeneous matrix."""
    import cv2

    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        values = []
    if len(values) != 6 or not np.all(np.isfinite(values)):
        raise UserError(
            f"--desired-pose {text!r}: expected six finite numbers X,Y,Z,RX,RY,RZ "
            "(translation in metres, θu rotation vector in radians)"
        )
    pose = np.eye(4)
    pose[:3, :3] = cv2.Rodrigues(np.asarray(values[3:], float))[0]
    pose[:3, 3] = values[:3]
    return pose


def model_points(cao: str | Path) -> np.ndarray:
    """The distinct vertices (N×3) of a ViSP ``.cao`` model's segments, as ViSP parses it: the
    points a model landmark's features are made of."""
    from vigil import overlay

    try:
        lines = overlay.load_model_lines(cao)
    except (OSError, ValueError, RuntimeError) as err:
        raise UserError(str(err)) from err
    pts = np.asarray(lines, float).reshape(-1, 3)
    _, first = np.unique(np.round(pts, 9), axis=0, return_index=True)
    return pts[np.sort(first)]


def _tag_pose(detections, target: int) -> tuple[np.ndarray, np.ndarray] | None:
    """The pose ``cMo`` and corners of tag ``target`` among ``detections``, if it has both."""
    for d in detections:
        if d["id"] == target and d.get("cMo") is not None and d.get("corners") is not None:
            return np.asarray(d["cMo"], float), np.asarray(d["corners"], float)
    return None


def desired_from_image(
    path: str,
    camera,
    tags: tuple[str, float, int] | None,
    model: tuple[Path, Path, Path] | None,
) -> np.ndarray:
    """The landmark's pose (``cdMo``) in the desired image ``path`` seen by ``camera``: the
    target tag's pose estimate, or the model tracked once from its initial pose (which must be
    close to the desired image's, as for the sequence's first frame)."""
    image = load_frame(path)
    if tags is not None:
        family, size, target = tags
        try:
            tracker = _track.TagTracker(family, size, camera)
        except ValueError as err:
            raise UserError(str(err)) from err
        obs = [o for o in tracker.process(image) if o["corners"] is not None]
        found = _tag_pose(obs, target)
        if found is None:
            raise UserError(f"{path}: tag {family} id {target} not detected with a pose")
        return found[0]
    tracker = make_model_tracker(*model)
    result = tracker.track(image)
    if result["lost"]:
        raise UserError(f"{path}: the model is lost in the desired image")
    return np.asarray(result["cMo"], float)


def servo_sequence(
    spec: str,
    camera_path: str | Path | None,
    tags: tuple[str, float, int] | None = None,
    model: tuple[Path, Path, Path] | None = None,
    desired_pose: np.ndarray | None = None,
    desired_image: str | None = None,
    options: ServoOptions | None = None,
    quiet: bool = False,
    on_frame=None,
    source=None,
) -> dict[str, Any]:
    """Servos on every frame of ``spec`` (or of the opened ``source``, see
    :mod:`vigil.recorded`). ``tags`` = (family, size m, target id) or ``model`` =
    (tracker settings, ``.cao``, ``.pos``); exactly one of ``desired_pose`` (4×4 ``cdMo``)
    and ``desired_image``. Returns ``{"camera", "source", "landmark", "options", "desired",
    "frames": [...]}``; each frame has ``index``, ``file``, ``stamp``, ``state`` (``servoed``
    or why not), the features ``s`` / ``s_star`` (N×2 normalised), ``error`` (2N), ``error_norm``,
    ``depths`` / ``depths_star`` (m), ``velocity`` (vx, vy, vz, ωx, ωy, ωz: m/s, rad/s, optical
    frame), ``gain`` and the tracker's record; ``null`` features where the landmark was not
    seen. ``on_frame(image, frame)`` is called after each frame."""
    options = options or ServoOptions()
    if (tags is None) == (model is None):
        raise UserError("give either a tag (--tags, --tag-size, --target) or --model with --init")
    if (desired_pose is None) == (desired_image is None):
        raise UserError("give either --desired-pose X,Y,Z,RX,RY,RZ or --desired-image FILE")
    if source is None:
        from vigil import recorded

        source = recorded.open_source(spec, camera_path)
    camera = source.camera
    points = _servo.tag_corner_points(tags[1]) if tags is not None else model_points(model[1])
    try:
        law = _servo.PointServo(
            points,
            gain=options.gain,
            law=options.law,
            inverse=options.inverse,
            depth=options.depth,
            adaptive=options.adaptive,
        )
    except ValueError as err:
        raise UserError(f"servo options: {err}") from err
    if desired_image is not None:
        if model is not None and source.kind != "folder":
            with tempfile.TemporaryDirectory(prefix="vigil-servo-") as tmp:
                patched = (settings_with_camera(model[0], camera, Path(tmp)), *model[1:])
                desired_pose = desired_from_image(desired_image, camera, tags, patched)
        else:
            desired_pose = desired_from_image(desired_image, camera, tags, model)
    try:
        law.set_desired_pose(np.asarray(desired_pose, float))
    except ValueError as err:
        where = "--desired-pose" if desired_image is None else desired_image
        raise UserError(f"{where}: {err}") from err
    frames: list[dict[str, Any]] = []

    def step(image, record):
        out: dict[str, Any] = {
            k: record[k]
            for k in ("index", "file", "stamp", "header_stamp", "bag_stamp")
            if k in record
        }
        pose, xy = None, None
        if tags is not None:
            found = _tag_pose(record["detections"], tags[2])
            if found is None:
                seen = [d for d in record["detections"] if d["id"] == tags[2]]
                out["state"] = (
                    f"tag {tags[2]} pose rejected ({seen[0]['reason']})" if seen else "not detected"
                )
            else:
                pose = found[0]
                xy = np.asarray(camera.unproject(found[1]))[:, :2]
            out["tracker"] = next((d for d in record["detections"] if d["id"] == tags[2]), None)
        else:
            m = record["model"]
            out["tracker"] = m
            if m["lost"]:
                out["state"] = "model lost"
            else:
                pose = np.asarray(m["cMo"], float)
        if pose is not None:
            try:
                r = law.step(pose, xy)
            except ValueError as err:
                out["state"] = f"no features: {err}"
            else:
                out["state"] = "servoed"
                for k in ("s", "s_star", "depths", "depths_star", "error", "velocity"):
                    out[k] = np.asarray(r[k]).tolist()
                out["error_norm"] = float(r["error_norm"])
                out["gain"] = float(r["gain"])
        for k in (
            "s",
            "s_star",
            "depths",
            "depths_star",
            "error",
            "velocity",
            "error_norm",
            "gain",
        ):
            out.setdefault(k, None)
        frames.append(out)
        if on_frame is not None:
            on_frame(image, out)

    tracked = track_sequence(
        spec,
        camera_path,
        source=source,
        tags=None if tags is None else (tags[0], tags[1]),
        model=model,
        quiet=quiet,
        on_frame=step,
    )
    landmark = (
        {"kind": "tag", "family": tags[0], "size": tags[1], "id": tags[2]}
        if tags is not None
        else {"kind": "model", "model": str(model[1]), "init": str(model[2])}
    )
    return {
        "camera": tracked["camera"],
        "source": tracked["source"],
        "landmark": landmark,
        "model_points": np.asarray(points).tolist(),
        "options": {
            "law": options.law,
            "inverse": options.inverse,
            "gain": options.gain,
            "adaptive": None if options.adaptive is None else list(options.adaptive),
            "depth": options.depth,
        },
        "desired": {
            "cdMo": np.asarray(desired_pose, float).tolist(),
            "image": desired_image,
        },
        "frames": frames,
    }


def draw(image: np.ndarray, frame: dict[str, Any], camera) -> np.ndarray:
    """The frame in colour with the current features (green), the desired ones (red) and the
    error vectors from current to desired (yellow), points drawn at 1/16 px."""
    import cv2

    from vigil import overlay

    img = cv2.cvtColor(image, cv2.COLOR_GRAY2BGR) if image.ndim == 2 else image.copy()
    if frame["s"] is not None:

        def pixels(xy):
            xy = np.asarray(xy, float)
            return camera.project(np.column_stack((xy, np.ones(len(xy)))))

        cur, des = (
            overlay.fixed_point(pixels(frame["s"])),
            overlay.fixed_point(pixels(frame["s_star"])),
        )
        for a, b in zip(cur, des, strict=True):
            cv2.line(img, tuple(a), tuple(b), overlay.YELLOW, 1, cv2.LINE_AA, overlay.SHIFT)
            cv2.circle(
                img, tuple(a), 4 << overlay.SHIFT, overlay.GREEN, 2, cv2.LINE_AA, overlay.SHIFT
            )
            for d in ((5, 5), (5, -5)):
                off = np.array(d) << overlay.SHIFT
                cv2.line(
                    img, tuple(b - off), tuple(b + off), overlay.RED, 2, cv2.LINE_AA, overlay.SHIFT
                )
        text = f"|e| {frame['error_norm']:.4f}"
    else:
        text = frame["state"]
    cv2.putText(
        img, f"{frame['index']}: {text}", (6, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (255, 255, 0), 1
    )
    return img
