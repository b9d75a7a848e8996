"""Recorded image sources for ``vigil track`` and ``vigil servo``: image folders, ROS bags and
videos, each giving its camera and its frames as the one grey image type of the Rust trackers.

- A folder, ``%0Nd`` pattern or glob of images: ``vigil._core.sequence`` (Rust) lists the
  frames and their ``timestamps.txt``; the camera is ``--camera FILE`` or the
  ``camera.xml``/``camera.yml`` beside the images.
- A ROS bag: ROS 1 ``.bag`` files and rosbag2 directories (sqlite3 or MCAP storage) through
  ``rosbags``, bare ``.mcap`` files through ``mcap`` + ``mcap-ros2-support``; no ROS
  installation. One image topic (``sensor_msgs/Image`` or ``CompressedImage``) is read, decoded
  by :mod:`vigil.image_msg`; the camera is the first ``sensor_msgs/CameraInfo`` of
  ``--camera-info-topic`` (default: ``camera_info`` beside the image topic) or ``--camera
  FILE``. Stamps are the headers' (warned about when zero or going backwards) or the bag's
  receive times (``--stamp bag``).
- A video (``.mp4``, ``.mkv``, ``.avi``, ``.mov``, ``.webm``) through PyAV: frame times from
  the container's presentation stamps; the camera is ``--camera FILE``.

``--start S`` / ``--end S`` keep the frames whose stamp lies within [S, E] seconds of the
first frame's. Every problem is a :class:`vigil.errors.UserError` (exit 2) naming the file
and what is wrong.
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vigil import image_msg
from vigil.errors import UserError

VIDEO_SUFFIXES = {".mp4", ".mkv", ".avi", ".mov", ".webm", ".m4v"}
IMAGE_TYPES = ("sensor_msgs/msg/Image", "sensor_msgs/msg/CompressedImage")
CAMERA_INFO = "sensor_msgs/msg/CameraInfo"


@dataclass
class Options:
    """What selects the frames of a bag or a video (see the module doc)."""

    topic: str | None = None
    camera_info_topic: str | None = None
    stamp: str = "header"
    start: float | None = None
    end: float | None = None


@dataclass
class Source:
    """A recorded source: ``kind`` (``folder``, ``bag``, ``video``), its ``camera``
    (``vigil._core.camera.Camera``), ``description`` (track.json's ``source``), ``count``
    (frames, an upper bound when ``--start``/``--end`` cut), and :meth:`frames`."""

    kind: str
    camera: Any
    description: Any
    count: int
    _frames: Any = field(repr=False, default=None)
    warnings: list[str] = field(default_factory=list)

    def frames(self) -> Iterator[tuple[dict[str, Any], np.ndarray]]:
        """``(record, image)`` per frame: record has ``index``, ``file``, ``stamp`` (and for a
        bag ``header_stamp`` and ``bag_stamp``), image is 2-D uint8."""
        return self._frames()


def kind_of(spec: str) -> str:
    """``bag`` (a ``.bag`` or ``.mcap`` file, or a rosbag2 directory), ``video`` or ``folder``."""
    p = Path(spec)
    if p.suffix.lower() in (".bag", ".mcap") or (p.is_dir() and (p / "metadata.yaml").is_file()):
        return "bag"
    if p.suffix.lower() in VIDEO_SUFFIXES:
        return "video"
    return "folder"


def open_source(spec: str, camera_path: str | Path | None, options: Options | None = None):
    """The source ``spec`` names, with its camera (``camera_path`` when given)."""
    from vigil.track import load_camera

    options = options or Options()
    kind = kind_of(spec)
    if kind != "bag":
        given = [
            name
            for name, v in (
                ("--topic", options.topic),
                ("--camera-info-topic", options.camera_info_topic),
            )
            if v is not None
        ]
        if given:
            raise UserError(f"{' and '.join(given)} apply to ROS bags; {spec} is not one")
        if options.stamp != "header":
            raise UserError(f"--stamp applies to ROS bags; {spec} is not one")
    if kind == "folder" and (options.start is not None or options.end is not None):
        raise UserError("--start and --end apply to ROS bags and videos")
    if options.start is not None and options.end is not None and options.end < options.start:
        raise UserError(f"--end {options.end} is before --start {options.start}")
    if kind == "video" and camera_path is None:
        raise UserError(
            f"{spec}: give the camera with --camera FILE (ViSP XML, OpenCV or ROS YAML)"
        )
    camera = load_camera(camera_path) if camera_path is not None else None
    if kind == "bag":
        return open_bag(Path(spec), camera, camera_path, options)
    if kind == "video":
        return open_video(Path(spec), camera, camera_path, options)
    return open_folder(spec, camera, camera_path)


def open_folder(spec: str, camera, camera_path) -> Source:
    from vigil.track import load_frame, open_sequence

    seq = open_sequence(spec, camera_path)
    frames = seq["frames"]
    if camera is None:
        camera = seq["camera"]
        if camera is None:
            raise UserError(
                f"{spec}: no camera.xml or camera.yml beside the images: give --camera FILE"
            )

    def gen():
        for f in frames:
            record = {"index": f["index"], "file": f["path"], "stamp": f["stamp"]}
            yield record, load_frame(f["path"])

    return Source("folder", camera, seq["source"], len(frames), gen)


def _window(options: Options, unit: float = 1.0):
    """A test ``keep(t, t0) -> -1 before, 0 inside, 1 after`` for ``--start``/``--end``, the
    times in ``unit`` seconds (integer nanoseconds for bags: no rounding at epoch times)."""
    lo = -np.inf if options.start is None else round(options.start / unit)
    hi = np.inf if options.end is None else round(options.end / unit)

    def keep(t, t0) -> int:
        dt = t - t0
        return -1 if dt < lo else 1 if dt > hi else 0

    return keep


# ---------------------------------------------------------------- bags


def _stamp(msg) -> tuple[int, int]:
    st = msg.header.stamp
    sec = getattr(st, "sec", None)
    nsec = getattr(st, "nanosec", None)
    if sec is None:  # ROS 1 naming in some decoders
        sec, nsec = getattr(st, "secs", 0), getattr(st, "nsecs", 0)
    return int(sec), int(nsec)


class _Rosbags:
    """ROS 1 bags and rosbag2 directories through ``rosbags``' AnyReader."""

    def __init__(self, path: Path):
        from rosbags.highlevel import AnyReader, AnyReaderError
        from rosbags.typesys import Stores, get_typestore

        self.path = path
        self.storage = "ros1" if path.suffix == ".bag" else self._rosbag2_storage(path)
        # The bag's own message definitions when it has them (ROS 1 always, rosbag2 as
        # recorded since Iron); ROS 2's latest LTS types otherwise (built only then: 0.1 s).
        try:
            self.reader = AnyReader([path])
            self.reader.open()
        except AnyReaderError as err:
            if "no type definitions" not in str(err):
                raise
            self.reader = AnyReader([path], default_typestore=get_typestore(Stores.LATEST))
            self.reader.open()

    @staticmethod
    def _rosbag2_storage(path: Path) -> str:
        text = (path / "metadata.yaml").read_text(errors="replace")
        for line in text.splitlines():
            if "storage_identifier" in line:
                return "rosbag2 " + line.split(":", 1)[1].strip().strip("'\"")
        return "rosbag2"

    def topics(self) -> dict[str, str]:
        return {c.topic: c.msgtype for c in self.reader.connections}

    def count(self, topic: str) -> int:
        return sum(c.msgcount for c in self.reader.connections if c.topic == topic)

    def messages(self, topic: str):
        conns = [c for c in self.reader.connections if c.topic == topic]
        for conn, t, raw in self.reader.messages(connections=conns):
            yield t, self.reader.deserialize(raw, conn.msgtype)

    def close(self):
        self.reader.close()


class _Mcap:
    """A bare MCAP file of ROS 2 messages through ``mcap`` + ``mcap-ros2-support``."""

    storage = "mcap file"

    def __init__(self, path: Path):
        from mcap.reader import make_reader
        from mcap_ros2.decoder import DecoderFactory

        self.path = path
        self.file = path.open("rb")
        self.reader = make_reader(self.file, decoder_factories=[DecoderFactory()])
        summary = self.reader.get_summary()
        if summary is None:
            raise ValueError("the file has no summary section (not a complete MCAP file)")
        self.summary = summary
        encodings = {s.encoding for s in summary.schemas.values()}
        if encodings - {"ros2msg", "ros2idl"}:
            raise ValueError(
                f"schema encodings {sorted(encodings)}: vigil reads MCAP files of ROS 2 "
                "messages (ros2msg)"
            )

    def topics(self) -> dict[str, str]:
        out = {}
        for ch in self.summary.channels.values():
            schema = self.summary.schemas.get(ch.schema_id)
            out[ch.topic] = schema.name if schema is not None else ""
        return out

    def count(self, topic: str) -> int:
        stats = self.summary.statistics
        if stats is None:
            return 0
        ids = [ch.id for ch in self.summary.channels.values() if ch.topic == topic]
        return sum(stats.channel_message_counts.get(i, 0) for i in ids)

    def messages(self, topic: str):
        for _schema, _channel, message, decoded in self.reader.iter_decoded_messages(
            topics=[topic]
        ):
            yield message.log_time, decoded

    def close(self):
        self.file.close()


def _normalise_type(msgtype: str) -> str:
    """``sensor_msgs/Image`` (ROS 1 naming) → ``sensor_msgs/msg/Image``."""
    parts = msgtype.split("/")
    return f"{parts[0]}/msg/{parts[1]}" if len(parts) == 2 else msgtype


def _open_reader(path: Path):
    if not path.exists():
        raise UserError(f"{path}: no such bag")
    try:
        if path.suffix.lower() == ".mcap" and path.is_file():
            return _Mcap(path)
        return _Rosbags(path)
    except UserError:
        raise
    except Exception as err:  # every reader's own error types: corrupt, truncated, unknown
        raise UserError(f"{path}: cannot read the bag: {_reason(err)}") from err


def _reason(err: Exception) -> str:
    text = str(err) or type(err).__name__
    return text if len(text) < 300 else text[:300] + "…"


def _image_topics(topics: dict[str, str]) -> list[str]:
    return sorted(t for t, m in topics.items() if _normalise_type(m) in IMAGE_TYPES)


def camera_from_info(msg, where: str):
    """The camera of a ``sensor_msgs/CameraInfo`` (plumb_bob or no distortion)."""
    from vigil._core import camera as _camera

    def arr(name):
        v = getattr(msg, name, None)
        if v is None:
            v = getattr(msg, name.upper(), None)
        return np.asarray([] if v is None else v, dtype=float).reshape(-1)

    k, d = arr("k"), arr("d")
    model = str(getattr(msg, "distortion_model", "") or "").strip()
    if k.size != 9 or k[0] == 0.0:
        raise UserError(
            f"{where}: K[0] = 0: the camera is not calibrated; give --camera FILE"
            if k.size == 9
            else f"{where}: K has {k.size} numbers, expected 9"
        )
    if k[1] != 0.0 or k[3] != 0.0 or k[6] != 0.0 or k[7] != 0.0 or k[8] != 1.0:
        raise UserError(f"{where}: K must be [fx 0 cx; 0 fy cy; 0 0 1] (skew is not supported)")
    if model not in ("plumb_bob", "none", ""):
        raise UserError(
            f"{where}: distortion model {model!r} is not supported: vigil reads plumb_bob and "
            "none; give --camera FILE"
        )
    if model in ("none", "") and np.any(d != 0.0):
        raise UserError(f"{where}: distortion model {model!r} but D is not zero")
    if model == "plumb_bob" and d.size not in (0, 4, 5):
        raise UserError(f"{where}: plumb_bob needs 5 coefficients in D, got {d.size}")
    coeffs = [0.0] * 5
    coeffs[: d.size] = d.tolist()
    bx, by = int(getattr(msg, "binning_x", 0)), int(getattr(msg, "binning_y", 0))
    roi = getattr(msg, "roi", None)
    if (
        bx > 1
        or by > 1
        or (roi is not None and int(getattr(roi, "width", 0)) not in (0, int(msg.width)))
    ):
        raise UserError(f"{where}: binning or a region of interest is not supported")
    size = (int(msg.width), int(msg.height)) if msg.width and msg.height else None
    try:
        return _camera.Camera.from_opencv(k[0], k[4], k[2], k[5], coeffs, size)
    except ValueError as err:
        raise UserError(f"{where}: {err}") from err


def _sibling_info_topic(topic: str) -> str:
    parts = topic.rstrip("/").split("/")
    if len(parts) > 2 and parts[-1] in ("compressed", "compressedDepth", "theora"):
        parts = parts[:-1]
    return "/".join(parts[:-1] + ["camera_info"])


def _decode(msg, msgtype: str) -> tuple[np.ndarray, str]:
    if msgtype.endswith("CompressedImage"):
        fmt = str(msg.format)
        return image_msg.decode_compressed(fmt, msg.data), fmt
    enc = str(msg.encoding)
    image = image_msg.decode_raw(
        enc, int(msg.width), int(msg.height), int(msg.step), bool(msg.is_bigendian), msg.data
    )
    return image, enc


def open_bag(path: Path, camera, camera_path, options: Options) -> Source:
    if options.stamp not in ("header", "bag"):
        raise UserError(f"--stamp {options.stamp!r}: expected header or bag")
    reader = _open_reader(path)
    try:
        topics = reader.topics()
    except Exception as err:
        reader.close()
        raise UserError(f"{path}: cannot read the bag: {_reason(err)}") from err
    images = _image_topics(topics)
    listing = ", ".join(f"{t} ({topics[t]})" for t in images) or "none"
    topic = options.topic
    if topic is None:
        if len(images) != 1:
            reader.close()
            raise UserError(f"{path}: give --topic: the bag's image topics are {listing}")
        topic = images[0]
    if topic not in topics:
        reader.close()
        raise UserError(f"{path}: no topic {topic}; the bag's image topics are {listing}")
    msgtype = _normalise_type(topics[topic])
    if msgtype not in IMAGE_TYPES:
        reader.close()
        raise UserError(
            f"{path}: topic {topic} has message type {topics[topic]}, not an image "
            f"(sensor_msgs/Image or CompressedImage); the bag's image topics are {listing}"
        )
    camera_source: dict[str, Any]
    if camera is None:
        info_topic = options.camera_info_topic or _sibling_info_topic(topic)
        infos = sorted(t for t, m in topics.items() if _normalise_type(m) == CAMERA_INFO)
        if info_topic not in topics or _normalise_type(topics[info_topic]) != CAMERA_INFO:
            reader.close()
            raise UserError(
                f"{path}: no sensor_msgs/CameraInfo on {info_topic} (the bag's CameraInfo "
                f"topics: {', '.join(infos) or 'none'}); give --camera-info-topic or --camera FILE"
            )
        try:
            first = next(iter(reader.messages(info_topic)), None)
        except Exception as err:
            reader.close()
            raise UserError(f"{path}: cannot read {info_topic}: {_reason(err)}") from err
        if first is None:
            reader.close()
            raise UserError(f"{path}: {info_topic} has no message; give --camera FILE")
        camera = camera_from_info(first[1], f"{path}: {info_topic}")
        camera_source = {"topic": info_topic}
    else:
        camera_source = {"file": str(camera_path)}
    description = {
        "kind": "bag",
        "bag": str(path),
        "storage": reader.storage,
        "topic": topic,
        "message_type": msgtype,
        "encoding": None,
        "camera": camera_source,
        "stamp": options.stamp,
    }
    keep = _window(options, 1e-9)
    src = Source("bag", camera, description, reader.count(topic))

    def gen():
        t0 = None
        last = None
        zero = backwards = 0
        size = None
        try:
            messages = reader.messages(topic)
            index = -1
            while True:
                try:
                    item = next(messages)
                except StopIteration:
                    break
                except UserError:
                    raise
                except Exception as err:
                    raise UserError(
                        f"{path}: cannot read message {index + 1} of {topic}: {_reason(err)}"
                    ) from err
                index += 1
                bag_ns, msg = item
                sec, nsec = _stamp(msg)
                header = sec + nsec * 1e-9
                bag = bag_ns * 1e-9
                if options.stamp == "header":
                    if sec == 0 and nsec == 0:
                        zero += 1
                    elif last is not None and header < last:
                        backwards += 1
                    if not (sec == 0 and nsec == 0):
                        last = header if last is None else max(last, header)
                t = header if options.stamp == "header" else bag
                t_ns = sec * 10**9 + nsec if options.stamp == "header" else int(bag_ns)
                t0 = t_ns if t0 is None else t0
                where = keep(t_ns, t0)
                if where < 0:
                    continue
                if where > 0 and options.stamp == "bag":
                    break
                if where > 0:
                    continue
                try:
                    image, enc = _decode(msg, msgtype)
                except image_msg.UnsupportedEncoding as err:
                    raise UserError(f"{path}: topic {topic}: {err}") from err
                except (image_msg.BadImage, ValueError, AttributeError) as err:
                    raise UserError(f"{path}: topic {topic}, message {index}: {err}") from err
                if description["encoding"] is None:
                    description["encoding"] = enc
                if size is None:
                    size = image.shape
                    cs = camera.size
                    if cs is not None and (cs[0], cs[1]) != (size[1], size[0]):
                        raise UserError(
                            f"{path}: topic {topic}: images are {size[1]}×{size[0]} but the "
                            f"camera is {cs[0]}×{cs[1]}"
                        )
                elif image.shape != size:
                    raise UserError(
                        f"{path}: topic {topic}, message {index}: {image.shape[1]}×"
                        f"{image.shape[0]}, the first image was {size[1]}×{size[0]}"
                    )
                record = {
                    "index": index,
                    "file": None,
                    "stamp": t,
                    "header_stamp": header,
                    "bag_stamp": bag,
                }
                yield record, image
        finally:
            reader.close()
        if zero:
            src.warnings.append(
                f"{path}: {topic}: {zero} header stamps are zero (--stamp bag uses the bag's)"
            )
        if backwards:
            src.warnings.append(
                f"{path}: {topic}: header stamps go backwards {backwards} times "
                "(--stamp bag uses the bag's)"
            )

    src._frames = gen
    return src


# ---------------------------------------------------------------- videos


def open_video(path: Path, camera, camera_path, options: Options) -> Source:
    import av

    if not path.is_file():
        raise UserError(f"{path}: no such video")
    try:
        container = av.open(str(path))
        stream = container.streams.video[0]
    except (av.error.FFmpegError, IndexError, OSError) as err:
        raise UserError(f"{path}: cannot read the video: {_reason(err)}") from err
    description = {
        "kind": "video",
        "video": str(path),
        "codec": stream.codec_context.name,
        "camera": {"file": str(camera_path)},
    }
    keep = _window(options)

    def gen():
        t0 = None
        try:
            frames = container.decode(stream)
            index = -1
            while True:
                try:
                    frame = next(frames)
                except StopIteration:
                    break
                except av.error.FFmpegError as err:
                    raise UserError(
                        f"{path}: cannot decode frame {index + 1}: {_reason(err)}"
                    ) from err
                index += 1
                t = frame.time
                if t is None:
                    rate = stream.average_rate
                    t = index / float(rate) if rate else float(index)
                t0 = t if t0 is None else t0
                where = keep(t, t0)
                if where < 0:
                    continue
                if where > 0:
                    break
                image = np.ascontiguousarray(frame.to_ndarray(format="gray"))
                cs = camera.size
                if cs is not None and (cs[0], cs[1]) != (image.shape[1], image.shape[0]):
                    raise UserError(
                        f"{path}: frames are {image.shape[1]}×{image.shape[0]} but the camera "
                        f"is {cs[0]}×{cs[1]}"
                    )
                yield {"index": index, "file": None, "stamp": float(t)}, image
        finally:
            container.close()

    return Source("video", camera, description, int(stream.frames or 0), gen)


def print_warnings(source: Source, command: str) -> None:
    for w in source.warnings:
        print(f"vigil {command}: warning: {w}", file=sys.stderr)
