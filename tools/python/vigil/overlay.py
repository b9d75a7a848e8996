"""Overlays of tracking results on images (OpenCV drawing, BGR)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import cv2
import numpy as np

GREEN, RED, BLUE, YELLOW = (60, 200, 60), (40, 40, 230), (230, 120, 30), (0, 220, 255)


#: Fractional bits of the coordinates handed to OpenCV's drawing functions: points are drawn
#: at 1/16 px, in vigil's pixel-centre convention (OpenCV's integer coordinates are pixel
#: centres too), not rounded to whole pixels.
SHIFT = 4


def fixed_point(uv: np.ndarray) -> np.ndarray:
    """``uv`` (…, 2) pixels as OpenCV's fixed-point drawing coordinates (see :data:`SHIFT`)."""
    return np.round(np.asarray(uv, float) * (1 << SHIFT)).astype(np.int32)


def project_object(camera, c_m_o, points: np.ndarray) -> np.ndarray | None:
    """Pixels of object-frame points (N×3, metres) under pose ``c_m_o`` (4×4, object → camera
    optical frame), projected by ``camera`` (:class:`vigil._core.camera.Camera`, with its
    distortion); None when some point is not in front of the camera."""
    c_m_o = np.asarray(c_m_o, float)
    in_camera = np.asarray(points, float) @ c_m_o[:3, :3].T + c_m_o[:3, 3]
    try:
        return camera.project(in_camera)
    except ValueError:
        return None


def load_model_lines(path: str | Path) -> np.ndarray:
    """The segments (M×2×3, object frame, metres) of a ViSP ``.cao`` model, as ViSP's tracker
    parses it (through vigil-visp's bridge)."""
    from vigil._core import visp

    return visp.model_lines(Path(path))


def draw_model(img: np.ndarray, camera, c_m_o, lines: np.ndarray, colour) -> None:
    """Draws the model's segments (M×2×3) at pose ``c_m_o``."""
    uv = project_object(camera, c_m_o, np.asarray(lines, float).reshape(-1, 3))
    if uv is None:
        return
    for a, b in fixed_point(uv).reshape(-1, 2, 2):
        cv2.line(img, tuple(a), tuple(b), colour, 2, cv2.LINE_AA, SHIFT)


def draw_axes(img: np.ndarray, camera, c_m_o, length: float) -> None:
    pts = np.array([[0, 0, 0], [length, 0, 0], [0, length, 0], [0, 0, length]], float)
    uv = project_object(camera, c_m_o, pts)
    if uv is None:
        return
    px = fixed_point(uv)
    for k, colour in zip((1, 2, 3), (RED, GREEN, BLUE), strict=True):
        cv2.line(img, tuple(px[0]), tuple(px[k]), colour, 2, cv2.LINE_AA, SHIFT)


def draw_frame(
    gray: np.ndarray,
    record: dict[str, Any],
    camera,
    tag_size: float | None,
    model_camera=None,
    model_lines: np.ndarray | None = None,
) -> np.ndarray:
    """A BGR copy of ``gray`` with the frame's detections, poses and model state drawn.

    ``camera`` and ``model_camera`` are :class:`vigil._core.camera.Camera` objects (the tags'
    and the model tracker's); corners (vigil's pixel-centre convention) are drawn where they
    are, at 1/16 px; ``model_lines`` are the model's segments (:func:`load_model_lines`)."""
    img = cv2.cvtColor(gray, cv2.COLOR_GRAY2BGR)
    for det in record["detections"]:
        corners = fixed_point(det["corners"])
        ok = det["cMo"] is not None
        colour = GREEN if ok else YELLOW
        cv2.polylines(img, [corners.reshape(-1, 1, 2)], True, colour, 2, cv2.LINE_AA, SHIFT)
        label = f"{det['id']}" + ("" if ok else f" ({det['reason']})")
        anchor = tuple(np.round(np.asarray(det["corners"][0], float)).astype(int))
        cv2.putText(img, label, anchor, cv2.FONT_HERSHEY_SIMPLEX, 0.5, YELLOW, 1)
        if ok and tag_size:
            draw_axes(img, camera, det["cMo"], tag_size / 2)
    if record["lost"]:
        text = "lost: " + ", ".join(str(i) for i in record["lost"])
        cv2.putText(img, text, (8, img.shape[0] - 10), cv2.FONT_HERSHEY_SIMPLEX, 0.5, RED, 1)
    model = record.get("model")
    if model is not None and model_camera is not None:
        colour = RED if model["lost"] else GREEN
        if model_lines is not None:
            draw_model(img, model_camera, model["cMo"], model_lines, colour)
        draw_axes(img, model_camera, model["cMo"], 0.05)
        text = (
            f"model {'LOST' if model['lost'] else 'tracked'}: {model['projection_error']:.1f} deg"
        )
        cv2.putText(img, text, (8, 20), cv2.FONT_HERSHEY_SIMPLEX, 0.55, colour, 1)
    cv2.putText(
        img,
        f"#{record['index']}",
        (img.shape[1] - 60, 20),
        cv2.FONT_HERSHEY_SIMPLEX,
        0.5,
        YELLOW,
        1,
    )
    return img
