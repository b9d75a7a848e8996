"""Writes OpenCV's own calibration YAML and reference projections for vigil-vision's tests.

Run from the repository root: ``.venv/bin/python tests/data/cameras/make_opencv_reference.py``.
The CSV holds, per row, a 3-D point in the optical frame (x, y, z, metres) and the pixel that
``cv2.projectPoints`` gives for it with the camera in ``opencv_calib.yml``.
"""

from pathlib import Path

import cv2
import numpy as np

HERE = Path(__file__).resolve().parent
K = np.array([[520.0, 0.0, 318.0], [0.0, 515.0, 245.0], [0.0, 0.0, 1.0]])
DIST = np.array([[-0.28, 0.07, 1e-3, -5e-4, 0.01]])

fs = cv2.FileStorage(str(HERE / "opencv_calib.yml"), cv2.FILE_STORAGE_WRITE)
fs.write("image_width", 640)
fs.write("image_height", 480)
fs.write("camera_matrix", K)
fs.write("distortion_coefficients", DIST)
fs.release()

rng = np.random.default_rng(1)
n = 200
z = rng.uniform(0.5, 4.0, n)
x = rng.uniform(-0.55, 0.55, n) * z
y = rng.uniform(-0.45, 0.45, n) * z
pts = np.stack([x, y, z], axis=1)
uv, _ = cv2.projectPoints(pts, np.zeros(3), np.zeros(3), K, DIST)
rows = np.hstack([pts, uv.reshape(-1, 2)])
np.savetxt(
    HERE / "opencv_projections.csv",
    rows,
    delimiter=",",
    header="x,y,z,u,v (cv2.projectPoints, OpenCV " + cv2.__version__ + ")",
    fmt="%.17g",
)
