"""Videos: H.264 in MP4, the format browsers play, encoded with libx264 through PyAV (``av``,
which ships FFmpeg's libraries with libx264 in its wheels).

:class:`VideoWriter` writes into a hidden temporary file beside the destination and renames it
on :meth:`VideoWriter.close`, so that a failed or interrupted run leaves no half-written video.
"""

from __future__ import annotations

import os
from fractions import Fraction
from pathlib import Path
from typing import Self

import numpy as np

CODEC = "libx264"
PIXEL_FORMAT = "yuv420p"
"""4:2:0 chroma, what browsers decode; it needs an even width and height (odd frames are
padded by repeating their last row or column)."""


class VideoWriter:
    """Writes frames of one size to ``path`` as H.264 MP4 at ``fps`` frames per second.

    Frames are uint8 arrays: (height, width) gray, or (height, width, 3) in ``order``
    (``"rgb"``, MuJoCo's, or ``"bgr"``, OpenCV's). ``crf`` is x264's constant rate factor
    (0 lossless … 51; 18 is visually lossless for these images). Use as a context manager
    (closed on success, aborted on an exception) or call :meth:`close` / :meth:`abort`. A writer
    closed without any frame writes no file. ``threads``: x264's encoding threads (0: its
    choice, one per core and more). ``make_parent``: create the destination's folder if
    missing (off: a folder that disappeared is an error, not silently made again)."""

    def __init__(
        self,
        path: str | Path,
        fps: float = 15.0,
        *,
        order: str = "rgb",
        crf: int = 18,
        preset: str = "veryfast",
        threads: int = 0,
        make_parent: bool = True,
    ):
        if order not in ("rgb", "bgr"):
            raise ValueError(f"order: expected 'rgb' or 'bgr', got {order!r}")
        if not fps > 0:
            raise ValueError(f"fps: expected a positive frame rate, got {fps!r}")
        self.path = Path(path)
        self.tmp = self.path.with_name(f".{self.path.stem}.partial.mp4")
        self.rate = Fraction(fps).limit_denominator(1001)
        self.order = order
        self.crf, self.preset, self.threads = crf, preset, threads
        self.make_parent = make_parent
        self.frames = 0
        self._size: tuple[int, int] | None = None
        self._container = None
        self._stream = None

    def _open(self, width: int, height: int) -> None:
        import av

        if self.make_parent:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            self._container = av.open(
                str(self.tmp), mode="w", format="mp4", options={"movflags": "+faststart"}
            )
            stream = self._container.add_stream(CODEC, rate=self.rate)
        except (av.FFmpegError, ValueError) as err:
            self._close_container()
            raise OSError(f"{self.path}: cannot open an H.264 MP4 writer: {err}") from err
        stream.width, stream.height = width + width % 2, height + height % 2
        stream.pix_fmt = PIXEL_FORMAT
        stream.options = {"crf": str(self.crf), "preset": self.preset}
        if self.threads:
            stream.codec_context.thread_count = self.threads
        self._stream = stream
        self._size = (width, height)

    def write(self, image: np.ndarray) -> None:
        """Appends one frame; ValueError if its size or layout differs from the first frame's."""
        import av

        image = np.asarray(image)
        if image.dtype != np.uint8 or not (
            image.ndim == 2 or (image.ndim == 3 and image.shape[2] == 3)
        ):
            raise ValueError(
                f"{self.path}: frame {self.frames}: expected a uint8 (H, W) or (H, W, 3) array, "
                f"got {image.dtype} {image.shape}"
            )
        height, width = image.shape[:2]
        if self._container is None:
            self._open(width, height)
        if (width, height) != self._size:
            raise ValueError(
                f"{self.path}: frame {self.frames} is {width}x{height}, the video is "
                f"{self._size[0]}x{self._size[1]}"
            )
        if width % 2 or height % 2:
            pad = ((0, height % 2), (0, width % 2)) + ((0, 0),) * (image.ndim - 2)
            image = np.pad(image, pad, mode="edge")
        fmt = "gray" if image.ndim == 2 else f"{self.order}24"
        frame = av.VideoFrame.from_ndarray(np.ascontiguousarray(image), format=fmt)
        frame.pts = self.frames
        frame.time_base = 1 / self.rate
        self._container.mux(self._stream.encode(frame))
        self.frames += 1

    def _close_container(self) -> None:
        if self._container is not None:
            self._container.close()
        self._container = self._stream = None

    def close(self) -> None:
        """Flushes the encoder, closes the file and renames it to ``path``."""
        if self._container is None:
            return
        try:
            self._container.mux(self._stream.encode(None))
        finally:
            self._close_container()
        os.replace(self.tmp, self.path)

    def abort(self) -> None:
        """Closes and deletes the temporary file; ``path`` is left as it was."""
        try:
            self._close_container()
        finally:
            self.tmp.unlink(missing_ok=True)

    def __enter__(self) -> Self:
        return self

    def __exit__(self, kind, value, traceback) -> None:
        if kind is None:
            self.close()
        else:
            self.abort()


def probe(path: str | Path) -> dict:
    """What a decoder finds in the video at ``path``: ``codec`` (e.g. ``h264``), ``width``,
    ``height``, ``pix_fmt``, ``fps`` and ``frames`` (counted by decoding every frame)."""
    import av

    with av.open(str(path)) as container:
        stream = container.streams.video[0]
        info = {
            "codec": stream.codec_context.name,
            "width": stream.codec_context.width,
            "height": stream.codec_context.height,
            "pix_fmt": stream.codec_context.pix_fmt,
            "fps": float(stream.average_rate) if stream.average_rate else None,
        }
        info["frames"] = sum(1 for _ in container.decode(stream))
    return info
