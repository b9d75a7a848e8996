"""ROS image messages to the one grey image type of vigil's trackers (a 2-D C-contiguous
``uint8`` NumPy array, row 0 at the top).

``sensor_msgs/Image`` (:func:`decode_raw`) honours ``step`` (padded rows) and ``is_bigendian``
(16-bit samples); ``sensor_msgs/CompressedImage`` (:func:`decode_compressed`) holds a JPEG or a
PNG. Colour becomes luma with the weights and integer rounding of the folder reader
(``vigil_vision::GrayImage::load``, the ``image`` crate's Rec. 709 ``(2126 R + 7152 G + 722 B)
/ 10000``, truncated), and 16-bit samples become 8-bit as there (``(v + 128) / 257``), so a
frame decodes to the same pixels from a bag as from a PNG file. Bayer mosaics are demosaiced
with OpenCV (bilinear) first; ``yuv422`` (UYVY) and ``yuv422_yuy2`` (YUYV) give their Y
samples. Anything else raises :class:`UnsupportedEncoding`.
"""

from __future__ import annotations

import numpy as np

# ROS names a Bayer pattern by its top-left 2×2 block read row by row; OpenCV by the second
# and third pixels of its second row, i.e. the pattern one pixel down and right. So ROS rggb
# is OpenCV's BG, and so on (checked with synthetic mosaics in tests/test_bags.py).
BAYER_TO_OPENCV = {"rggb": "BG", "bggr": "RG", "gbrg": "GR", "grbg": "GB"}

# encoding → (channels, bytes per sample, channel order)
RAW = {
    "mono8": (1, 1, "L"),
    "8UC1": (1, 1, "L"),
    "mono16": (1, 2, "L"),
    "16UC1": (1, 2, "L"),
    "rgb8": (3, 1, "RGB"),
    "bgr8": (3, 1, "BGR"),
    "rgba8": (4, 1, "RGBA"),
    "bgra8": (4, 1, "BGRA"),
    "8UC3": (3, 1, "BGR"),
    "8UC4": (4, 1, "BGRA"),
    "rgb16": (3, 2, "RGB"),
    "bgr16": (3, 2, "BGR"),
    "rgba16": (4, 2, "RGBA"),
    "bgra16": (4, 2, "BGRA"),
}
for _ros in BAYER_TO_OPENCV:
    RAW[f"bayer_{_ros}8"] = (1, 1, f"bayer_{_ros}")
    RAW[f"bayer_{_ros}16"] = (1, 2, f"bayer_{_ros}")
RAW["yuv422"] = (2, 1, "UYVY")
RAW["uyvy"] = (2, 1, "UYVY")
RAW["yuv422_yuy2"] = (2, 1, "YUYV")
RAW["yuyv"] = (2, 1, "YUYV")

ENCODINGS = tuple(RAW)


class UnsupportedEncoding(ValueError):
    """An encoding vigil does not decode (the message says which and why)."""


class BadImage(ValueError):
    """A message whose fields do not describe its data (size, step, data length)."""


def luma(rgb: np.ndarray) -> np.ndarray:
    """Rec. 709 luma of an (H, W, 3) RGB array, as the folder reader computes it: 8-bit input
    gives 8-bit luma; 16-bit input is reduced to 8 bits after the weighting."""
    r, g, b = (rgb[..., k].astype(np.uint64) for k in range(3))
    y = (2126 * r + 7152 * g + 722 * b) // 10000
    if rgb.dtype == np.uint16:
        return to8(y.astype(np.uint16))
    return y.astype(np.uint8)


def to8(samples: np.ndarray) -> np.ndarray:
    """16-bit samples to 8 bits, rounded: ``(v + 128) // 257``."""
    return ((samples.astype(np.uint32) + 128) // 257).astype(np.uint8)


def demosaic(mosaic: np.ndarray, pattern: str) -> np.ndarray:
    """The RGB image of a Bayer ``mosaic`` whose top-left 2×2 block is ``pattern`` (ROS's
    naming: ``rggb``, ``bggr``, ``gbrg``, ``grbg``), OpenCV's bilinear demosaicing."""
    import cv2

    code = getattr(cv2, f"COLOR_Bayer{BAYER_TO_OPENCV[pattern]}2RGB")
    return cv2.cvtColor(np.ascontiguousarray(mosaic), code)


def decode_raw(
    encoding: str, width: int, height: int, step: int, is_bigendian: bool, data
) -> np.ndarray:
    """The grey image of a ``sensor_msgs/Image``'s fields. Raises :class:`UnsupportedEncoding`
    or :class:`BadImage`."""

    if encoding not in RAW:
        raise UnsupportedEncoding(
            f"encoding {encoding!r} is not decoded (vigil reads {', '.join(ENCODINGS)})"
        )
    channels, size, order = RAW[encoding]
    if width <= 0 or height <= 0:
        raise BadImage(f"empty image ({width} × {height})")
    row = width * channels * size
    if step < row:
        raise BadImage(f"step {step} is less than width × bytes per pixel = {row}")
    buf = (
        np.frombuffer(memoryview(data), dtype=np.uint8)
        if not isinstance(data, np.ndarray)
        else data
    )
    buf = buf.reshape(-1).view(np.uint8)
    # The last row need not carry its padding.
    if buf.size < step * (height - 1) + row:
        raise BadImage(
            f"data has {buf.size} bytes, {height} rows of step {step} need {step * (height - 1) + row}"
        )
    if buf.size < step * height:
        buf = np.concatenate([buf, np.zeros(step * height - buf.size, np.uint8)])
    rows = buf[: step * height].reshape(height, step)[:, :row]
    if size == 2:
        dtype = np.dtype(">u2" if is_bigendian else "<u2")
        pixels = np.ascontiguousarray(rows).view(dtype).astype(np.uint16)
    else:
        pixels = rows
    if order in ("UYVY", "YUYV"):
        y = pixels[:, 1::2] if order == "UYVY" else pixels[:, 0::2]
        return np.ascontiguousarray(y)
    pixels = pixels.reshape(height, width, channels)
    if order == "L":
        gray = pixels[..., 0]
        return np.ascontiguousarray(to8(gray) if size == 2 else gray)
    if order.startswith("bayer_"):
        return luma(demosaic(pixels[..., 0], order[6:]))
    rgb = pixels[..., :3] if order.startswith("RGB") else pixels[..., 2::-1]
    return luma(rgb)


def decode_compressed(fmt: str, data) -> np.ndarray:
    """The grey image of a ``sensor_msgs/CompressedImage`` (``format`` as image_transport
    writes it: ``jpeg``, ``png``, ``bgr8; jpeg compressed bgr8``, …). compressedDepth and
    theora raise :class:`UnsupportedEncoding`, an undecodable payload :class:`BadImage`."""
    import cv2

    low = fmt.lower()
    if "compresseddepth" in low or "theora" in low:
        raise UnsupportedEncoding(
            f"format {fmt!r} is not decoded (vigil reads JPEG and PNG CompressedImage)"
        )
    buf = (
        np.frombuffer(memoryview(data), dtype=np.uint8)
        if not isinstance(data, np.ndarray)
        else data
    )
    buf = buf.reshape(-1).view(np.uint8)
    magic = bytes(buf[:8])
    kind = (
        "jpeg" if magic[:2] == b"\xff\xd8" else "png" if magic[:8] == b"\x89PNG\r\n\x1a\n" else None
    )
    named = "jpeg" if ("jpeg" in low or "jpg" in low) else "png" if "png" in low else None
    if kind is None:
        if named is None:
            raise UnsupportedEncoding(
                f"format {fmt!r} is not decoded (vigil reads JPEG and PNG CompressedImage)"
            )
        raise BadImage(f"format {fmt!r} but the data is not a {named.upper()} image")
    image = cv2.imdecode(buf, cv2.IMREAD_UNCHANGED)
    if image is None:
        raise BadImage(f"the {kind.upper()} data does not decode")
    if image.ndim == 2:
        return np.ascontiguousarray(to8(image) if image.dtype == np.uint16 else image)
    return luma(image[..., 2::-1])
