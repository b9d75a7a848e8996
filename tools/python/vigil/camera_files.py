"""Camera files in three formats, for the one camera model (``vigil._core.camera.Camera``):
ViSP's XML (``vpXmlParserCamera`` layout), OpenCV's ``FileStorage`` YAML and ROS's
camera_info YAML (``camera_calibration_parsers``). All three share vigil's pixel convention —
pixel (0, 0) is the centre of the top-left pixel — so the intrinsics carry over unchanged.

Reading is the Rust loaders' (``Camera.load``: ``.xml`` ViSP, ``.yml``/``.yaml`` OpenCV or ROS,
told apart by their keys). Writing is here; the format follows the extension (``.xml`` ViSP,
``.yml`` OpenCV, ``.yaml`` ROS) unless given. Distortion converts where the models agree:
ViSP's ``kud`` is OpenCV's / plumb_bob's ``k1`` alone (the same projection); ViSP's ``kdu``
(its own approximation of the inverse) is not part of the other formats and is fitted, by
least squares over the image, when a camera with ``k1`` alone is written as ViSP XML. A
camera whose distortion has other terms (``k2``, ``p1``, ``p2``, ``k3``) cannot be written as
ViSP XML and is refused.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vigil._core import camera as _camera
from vigil.errors import UserError
from vigil.output import write_text

FORMATS = ("visp", "opencv", "ros")
BY_EXTENSION = {".xml": "visp", ".yml": "opencv", ".yaml": "ros"}


def read(path: str | Path, name: str | None = None):
    """The camera of a ViSP XML, OpenCV YAML or ROS camera_info YAML file; ``UserError``
    naming the file and the field otherwise."""
    try:
        return _camera.Camera.load(Path(path), name)
    except ValueError as err:
        raise UserError(str(err)) from err


def format_of(path: str | Path, fmt: str | None = None) -> str:
    if fmt is not None:
        if fmt not in FORMATS:
            raise UserError(f"camera format {fmt!r}: expected one of {', '.join(FORMATS)}")
        return fmt
    ext = Path(path).suffix.lower()
    if ext not in BY_EXTENSION:
        raise UserError(
            f"{path}: cannot tell the camera format from the extension {ext!r}: use .xml (ViSP), "
            ".yml (OpenCV), .yaml (ROS camera_info) or --format"
        )
    return BY_EXTENSION[ext]


def _num(v: float) -> str:
    """Shortest text that reads back as the same float."""
    return repr(float(v))


def _size(cam) -> tuple[int, int]:
    if cam.size is not None:
        return cam.size
    raise UserError("the camera records no image size, which this format needs")


def opencv_coeffs(cam) -> list[float]:
    """k1 k2 p1 p2 k3 of the camera's distortion (ViSP's kud is k1)."""
    d = cam.to_dict()["distortion"]
    if d is None:
        return [0.0] * 5
    if "kud" in d:
        return [d["kud"], 0.0, 0.0, 0.0, 0.0]
    return [d[k] for k in ("k1", "k2", "p1", "p2", "k3")]


def fit_kdu(cam) -> float:
    """ViSP's ``kdu`` for a camera distorted by ``k1`` alone: the least-squares fit of ViSP's
    pixel → metre formula ``x = x_d (1 + kdu r_d²)`` to the exact inverse, over the image."""
    d = cam.to_dict()
    w, h = cam.size if cam.size is not None else (2 * d["u0"] + 1, 2 * d["v0"] + 1)
    u, v = np.meshgrid(np.linspace(-0.5, w - 0.5, 41), np.linspace(-0.5, h - 0.5, 31))
    pix = np.column_stack((u.ravel(), v.ravel()))
    exact = np.asarray(cam.unproject(pix))[:, :2]
    xd = np.column_stack(((pix[:, 0] - d["u0"]) / d["px"], (pix[:, 1] - d["v0"]) / d["py"]))
    a = xd * (xd**2).sum(axis=1, keepdims=True)
    return float((a * (exact - xd)).sum() / (a * a).sum())


def to_visp_xml(cam, name: str = "camera") -> str:
    d = cam.to_dict()
    dist = d["distortion"]
    lines = ['<?xml version="1.0"?>', "<root>", "  <camera>", f"    <name>{name}</name>"]
    if cam.size is not None:
        lines += [
            f"    <image_width>{cam.size[0]}</image_width>",
            f"    <image_height>{cam.size[1]}</image_height>",
        ]
    if dist is None:
        kind, extra = "perspectiveProjWithoutDistortion", []
    elif "kud" in dist:
        kind, extra = "perspectiveProjWithDistortion", [dist["kud"], dist["kdu"]]
    else:
        k = opencv_coeffs(cam)
        if any(c != 0.0 for c in k[1:]):
            raise UserError(
                "ViSP's camera model has one radial coefficient (kud): a distortion with k2, "
                f"p1, p2 or k3 (here {k[1:]}) cannot be written as ViSP XML"
            )
        kind, extra = "perspectiveProjWithDistortion", [k[0], fit_kdu(cam)]
    lines += ["    <model>", f"      <type>{kind}</type>"]
    for key in ("px", "py", "u0", "v0"):
        lines.append(f"      <{key}>{_num(d[key])}</{key}>")
    for key, value in zip(("kud", "kdu"), extra, strict=False):
        lines.append(f"      <{key}>{_num(value)}</{key}>")
    lines += ["    </model>", "  </camera>", "</root>", ""]
    return "\n".join(lines)


def _flow(values) -> str:
    return "[ " + ", ".join(_num(v) for v in values) + " ]"


def _matrix(cam) -> list[float]:
    d = cam.to_dict()
    return [d["px"], 0.0, d["u0"], 0.0, d["py"], d["v0"], 0.0, 0.0, 1.0]


def to_opencv_yaml(cam) -> str:
    lines = ["%YAML:1.0", "---"]
    if cam.size is not None:
        lines += [f"image_width: {cam.size[0]}", f"image_height: {cam.size[1]}"]
    for key, rows, cols, data in (
        ("camera_matrix", 3, 3, _matrix(cam)),
        ("distortion_coefficients", 1, 5, opencv_coeffs(cam)),
    ):
        lines += [
            f"{key}: !!opencv-matrix",
            f"   rows: {rows}",
            f"   cols: {cols}",
            "   dt: d",
            f"   data: {_flow(data)}",
        ]
    return "\n".join(lines) + "\n"


def to_ros_yaml(cam, name: str = "camera") -> str:
    w, h = _size(cam)
    d = cam.to_dict()
    k = _matrix(cam)
    p = [d["px"], 0.0, d["u0"], 0.0, 0.0, d["py"], d["v0"], 0.0, 0.0, 0.0, 1.0, 0.0]
    blocks = [
        ("camera_matrix", 3, 3, k),
        ("distortion_coefficients", 1, 5, opencv_coeffs(cam)),
        ("rectification_matrix", 3, 3, [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]),
        ("projection_matrix", 3, 4, p),
    ]
    lines = [f"image_width: {w}", f"image_height: {h}", f"camera_name: {name}"]
    for key, rows, cols, data in blocks:
        lines += [f"{key}:", f"  rows: {rows}", f"  cols: {cols}", f"  data: {_flow(data)}"]
        if key == "camera_matrix":
            lines.append("distortion_model: plumb_bob")
    return "\n".join(lines) + "\n"


def text(cam, fmt: str, name: str = "camera") -> str:
    return {"visp": lambda: to_visp_xml(cam, name), "opencv": lambda: to_opencv_yaml(cam),
            "ros": lambda: to_ros_yaml(cam, name)}[fmt]()  # fmt: skip


def write(cam, path: str | Path, fmt: str | None = None, name: str = "camera") -> str:
    """Writes ``cam`` to ``path`` in ``fmt`` (default: by extension) through a temporary file
    renamed when complete; returns the format written."""
    path = Path(path)
    fmt = format_of(path, fmt)
    write_text(path, text(cam, fmt, name))
    return fmt
