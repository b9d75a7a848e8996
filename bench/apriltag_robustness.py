"""vigil's AprilTag detector on degraded copies of ViSP's benchmark image.

    .venv/bin/python bench/apriltag_robustness.py

Degradations of ``AprilTag/benchmark/640x480/tag36_11_640x480.png`` (five tag36h11 tags with
ground-truth corners): additive Gaussian noise, horizontal motion blur, gamma, and an occluding
patch over part of tag 0. For each level: detection rate, false detections (an id that is not
in the image, or corners more than 5 px from the true tag) and the mean corner error of the
tags found. Decimate 1, single thread. Prints a Markdown table.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path

import cv2
import numpy as np

from vigil._core import vision

ROOT = Path("/usr/share/visp-images-data/ViSP-images/AprilTag/benchmark/640x480")


def truth() -> dict[int, np.ndarray]:
    """The benchmark's corners (libapriltag's pixel convention) in vigil's."""
    lines = [ln.split() for ln in (ROOT / "corners_tag36_11.txt").read_text().splitlines() if ln]
    shift = vision.LIBAPRILTAG_TO_PIXEL_CENTRE
    return {
        int(lines[k][0]): np.array([[float(u), float(v)] for u, v in lines[k + 1 : k + 5]]) + shift
        for k in range(0, len(lines), 5)
    }


def noise(sigma: float) -> Callable[[np.ndarray], np.ndarray]:
    def apply(img):
        rng = np.random.default_rng(int(sigma * 100))
        return np.clip(img + rng.normal(0.0, sigma, img.shape), 0, 255).astype(np.uint8)

    return apply


def blur(length: int) -> Callable[[np.ndarray], np.ndarray]:
    kernel = np.full((1, length), 1.0 / length)
    return lambda img: cv2.filter2D(img, -1, kernel, borderType=cv2.BORDER_REPLICATE)


def gamma(g: float) -> Callable[[np.ndarray], np.ndarray]:
    lut = np.clip(255.0 * (np.arange(256) / 255.0) ** g, 0, 255).astype(np.uint8)
    return lambda img: cv2.LUT(img, lut)


def occlude(fraction: float, corners: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
    """Grey patch over the left ``fraction`` of tag 0's bounding box."""
    (x0, y0), (x1, y1) = corners.min(axis=0), corners.max(axis=0)

    def apply(img):
        out = img.copy()
        xe = round(float(x0 + fraction * (x1 - x0)))
        out[int(y0) - 2 : int(np.ceil(y1)) + 3, int(x0) - 2 : xe + 1] = 128
        return out

    return apply


def degradations(gt: dict[int, np.ndarray]) -> Iterator[tuple[str, str, Callable]]:
    yield "none", "-", lambda img: img
    for s in (2, 5, 10, 15, 20):
        yield "Gaussian noise", f"σ = {s}", noise(s)
    for n in (3, 7, 11, 15):
        yield "motion blur", f"{n} px", blur(n)
    for g in (0.4, 0.7, 1.5, 2.5):
        yield "gamma", f"{g}", gamma(g)
    for f in (0.1, 0.25, 0.5):
        yield "occlusion of tag 0", f"{int(f * 100)} %", occlude(f, gt[0])


def evaluate(img: np.ndarray, gt: dict[int, np.ndarray]) -> tuple[int, int, float]:
    """(tags found, false detections, mean corner error in px)."""
    found, false, errs = 0, 0, []
    for d in vision.detect_apriltags(np.ascontiguousarray(img), family="tag36h11"):
        c = np.asarray(d["corners"], float)
        if d["id"] not in gt:
            false += 1
            continue
        dist = np.linalg.norm(c[:, None, :] - gt[d["id"]][None, :, :], axis=2).min(axis=1)
        if dist.max() > 5.0:
            false += 1
        else:
            found += 1
            errs.append(dist.mean())
    return found, false, float(np.mean(errs)) if errs else float("nan")


def rows() -> list[tuple[str, str, int, int, int, float]]:
    gt = truth()
    image = cv2.imread(str(ROOT / "tag36_11_640x480.png"), cv2.IMREAD_GRAYSCALE)
    out = []
    for kind, level, fn in degradations(gt):
        found, false, err = evaluate(fn(image), gt)
        out.append((kind, level, found, len(gt), false, err))
    return out


def main() -> None:
    print("| degradation | level | detected | false | mean corner error px |")
    print("|---|---|---|---|---|")
    for kind, level, found, total, false, err in rows():
        print(f"| {kind} | {level} | {found}/{total} | {false} | {err:.4f} |")


if __name__ == "__main__":
    main()
