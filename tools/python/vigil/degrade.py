"""Image degradations of the rendered head-camera frames (``vigil simulate --blur/--exposure``).

The renderer draws a perfect pinhole image; a camera on a walking robot integrates light while
it moves and has a gain. Each rendered frame goes through, in this order:

1. **motion blur** of ``length`` pixels (:func:`motion_blur`): the image convolved with a
   normalised line kernel of that length, centred, along the direction the image moved during
   the frame (:func:`image_motion`); blur is what the sensor integrates, so it comes first;
2. **exposure** (:func:`exposure`): every intensity multiplied by ``gain`` and clipped to
   0…255 (a gain above 1 saturates the bright parts, below 1 darkens the image);
3. pixel noise (``--noise``, in :mod:`vigil.simulate`), after the gain as a sensor's read
   noise is.

The filtering is OpenCV's (``cv2.filter2D``, ``cv2.convertScaleAbs``).
"""

from __future__ import annotations

import math

import numpy as np


def check(blur: float, exposure_gain: float) -> None:
    """Raises ``ValueError`` naming the option for a blur that is negative or not finite, or an
    exposure gain that is not a positive finite number."""
    if not (isinstance(blur, int | float) and math.isfinite(blur) and blur >= 0):
        raise ValueError(f"--blur: must be a non-negative number of pixels, got {blur}")
    if not (
        isinstance(exposure_gain, int | float)
        and math.isfinite(exposure_gain)
        and exposure_gain > 0
    ):
        raise ValueError(f"--exposure: must be a positive gain (1 = none), got {exposure_gain}")


def line_kernel(length: float, angle: float) -> np.ndarray:
    """A normalised line kernel of ``length`` pixels through the centre of an odd square,
    along ``angle`` (radians, image axes: x right, y down). The segment is sampled finely and
    each sample splatted bilinearly, so lengths need not be integers and the kernel's centroid
    is its centre (the blur shifts nothing)."""
    if length <= 1.0:
        return np.ones((1, 1), np.float32)
    half = length / 2.0
    r = math.ceil(half) + 1
    k = np.zeros((2 * r + 1, 2 * r + 1), np.float64)
    n = max(2, math.ceil(8 * length)) + 1
    s = np.linspace(-half, half, n)
    xs = r + s * math.cos(angle)
    ys = r + s * math.sin(angle)
    x0, y0 = np.floor(xs).astype(int), np.floor(ys).astype(int)
    fx, fy = xs - x0, ys - y0
    for dx, dy, wgt in (
        (0, 0, (1 - fx) * (1 - fy)),
        (1, 0, fx * (1 - fy)),
        (0, 1, (1 - fx) * fy),
        (1, 1, fx * fy),
    ):
        np.add.at(k, (y0 + dy, x0 + dx), wgt)
    k /= k.sum()
    return k.astype(np.float32)


def motion_blur(image: np.ndarray, length: float, angle: float = 0.0) -> np.ndarray:
    """``image`` (uint8) blurred by a ``length``-pixel line along ``angle`` (radians, 0 =
    horizontal); the borders replicate the edge pixels. ``length`` ≤ 1 returns the image."""
    import cv2

    if length <= 1.0:
        return image
    kernel = line_kernel(length, angle)
    return cv2.filter2D(image, -1, kernel, borderType=cv2.BORDER_REPLICATE)


def exposure(image: np.ndarray, gain: float) -> np.ndarray:
    """``image`` (uint8) with every intensity multiplied by ``gain``, rounded and clipped to
    0…255; a gain of 1 returns the image."""
    import cv2

    if gain == 1.0:
        return image
    return cv2.convertScaleAbs(image, alpha=float(gain), beta=0.0)


def image_motion(
    previous_pose: np.ndarray | None, pose: np.ndarray, camera, depth: float
) -> float | None:
    """The direction (radians, image axes) in which the image moved between two camera poses
    (world_T_optical, 4×4): the point on the previous optical axis at ``depth`` metres, seen
    from the current pose, has moved from the image centre by the image's motion at the centre.
    None when there is no previous pose or the motion is under a hundredth of a pixel (then the
    caller blurs horizontally, the direction of the walk's sway and of most gaze motion)."""
    if previous_pose is None:
        return None
    point = previous_pose @ np.array([0.0, 0.0, depth, 1.0])
    local = np.linalg.solve(pose, point)[:3]
    if local[2] <= 0:
        return None
    now = np.asarray(camera.project(local[None, :]))[0]
    centre = np.asarray(camera.project(np.array([[0.0, 0.0, 1.0]])))[0]
    d = now - centre
    if float(np.hypot(*d)) < 1e-2:
        return None
    return math.atan2(float(d[1]), float(d[0]))


class Degrader:
    """The degradations of one run: ``apply(image, camera_pose, camera, depth)`` returns the
    degraded frame and the blur direction used (radians, None without blur)."""

    def __init__(self, blur: float = 0.0, exposure_gain: float = 1.0):
        check(blur, exposure_gain)
        self.blur = float(blur)
        self.gain = float(exposure_gain)
        self._previous: np.ndarray | None = None

    @property
    def active(self) -> bool:
        return self.blur > 1.0 or self.gain != 1.0

    def apply(
        self, image: np.ndarray, camera_pose: np.ndarray, camera, depth: float
    ) -> tuple[np.ndarray, float | None]:
        angle = None
        if self.blur > 1.0:
            angle = image_motion(self._previous, camera_pose, camera, depth)
            angle = 0.0 if angle is None else angle
            image = motion_blur(image, self.blur, angle)
        self._previous = np.array(camera_pose, float)
        image = exposure(image, self.gain)
        return image, angle
