"""Overlays of tracking results on images (OpenCV drawing, BGR)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import cv2
import numpy as np

GREEN, RED, BLUE, YELLOW = (60, 200, 60), (40, 40, 230), (230, 120, 30), (0, 220, 255)


def project(cam: dict[str, Any], c_m_o: np.ndarray, points: np.ndarray) -> np.ndarray | None:
    """Pixels of object-frame points under pose ``c_m_o`` (no distortion); None if any is behind."""
    pc = points @ c_m_o[:3, :3].T + c_m_o[:3, 3]
    if np.any(pc[:, 2] <= 1e-6):
        return None
    return np.stack(
        [cam["u0"] + cam["px"] * pc[:, 0] / pc[:, 2], cam["v0"] + cam["py"] * pc[:, 1] / pc[:, 2]],
        axis=1,
    )


def read_cao_edges(path: str | Path) -> tuple[np.ndarray, list[tuple[int, int]]]:
    """Points (N×3, metres) and edges of a ViSP ``.cao`` model (V1): its 3-D lines and the
    sides of its faces given by points. Cylinders and circles are not drawn."""
    tokens: list[str] = []
    for line in Path(path).read_text().splitlines():
        tokens.extend(line.split("#", 1)[0].split())
    if not tokens or tokens[0] != "V1":
        raise ValueError(f"{path}: not a ViSP .cao V1 model (first token must be V1)")
    it = iter(tokens[1:])

    def take(n: int, kind=float):
        return [kind(next(it)) for _ in range(n)]

    try:
        n_points = int(next(it))
        points = np.array(take(3 * n_points), float).reshape(n_points, 3)
        edges: set[tuple[int, int]] = set()
        for _ in range(int(next(it))):
            a, b = take(2, int)
            edges.add((min(a, b), max(a, b)))
        for _ in range(int(next(it))):  # faces from lines: their lines are drawn already
            take(int(next(it)), int)
        for _ in range(int(next(it))):
            face = take(int(next(it)), int)
            for a, b in zip(face, face[1:] + face[:1], strict=True):
                edges.add((min(a, b), max(a, b)))
    except (StopIteration, ValueError) as err:
        raise ValueError(f"{path}: malformed .cao model ({err or 'ends early'})") from err
    if any(max(e) >= n_points for e in edges):
        raise ValueError(f"{path}: an edge refers to a point index >= {n_points}")
    return points, sorted(edges)


def draw_model(img: np.ndarray, cam: dict[str, Any], c_m_o, model, colour) -> None:
    points, edges = model
    uv = project(cam, np.asarray(c_m_o, float), points)
    if uv is None:
        return
    px = np.round(uv).astype(int)
    for a, b in edges:
        cv2.line(img, tuple(px[a]), tuple(px[b]), colour, 2, cv2.LINE_AA)


def draw_axes(img: np.ndarray, cam: dict[str, Any], c_m_o, length: float) -> None:
    pts = np.array([[0, 0, 0], [length, 0, 0], [0, length, 0], [0, 0, length]], float)
    uv = project(cam, np.asarray(c_m_o, float), pts)
    if uv is None:
        return
    o = tuple(np.round(uv[0]).astype(int))
    for k, colour in zip((1, 2, 3), (RED, GREEN, BLUE), strict=True):
        cv2.line(img, o, tuple(np.round(uv[k]).astype(int)), colour, 2, cv2.LINE_AA)


def draw_frame(
    gray: np.ndarray,
    record: dict[str, Any],
    cam: dict[str, Any],
    tag_size: float | None,
    model_cam: dict[str, Any] | None = None,
    model_edges=None,
) -> np.ndarray:
    """A BGR copy of ``gray`` with the frame's detections, poses and model state drawn."""
    img = cv2.cvtColor(gray, cv2.COLOR_GRAY2BGR)
    for det in record["detections"]:
        corners = np.round(np.asarray(det["corners"], float)).astype(np.int32)
        ok = det["cMo"] is not None
        cv2.polylines(img, [corners.reshape(-1, 1, 2)], True, GREEN if ok else YELLOW, 2)
        label = f"{det['id']}" + ("" if ok else f" ({det['reason']})")
        cv2.putText(img, label, tuple(corners[0]), cv2.FONT_HERSHEY_SIMPLEX, 0.5, YELLOW, 1)
        if ok and tag_size:
            draw_axes(img, cam, det["cMo"], tag_size / 2)
    if record["lost"]:
        text = "lost: " + ", ".join(str(i) for i in record["lost"])
        cv2.putText(img, text, (8, img.shape[0] - 10), cv2.FONT_HERSHEY_SIMPLEX, 0.5, RED, 1)
    model = record.get("model")
    if model is not None and model_cam is not None:
        colour = RED if model["lost"] else GREEN
        if model_edges is not None:
            draw_model(img, model_cam, model["cMo"], model_edges, colour)
        draw_axes(img, model_cam, model["cMo"], 0.05)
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
