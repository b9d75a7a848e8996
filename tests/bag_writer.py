"""Bags for the tests, written with the ``rosbags`` writers: ROS 1 ``.bag``, rosbag2 with
sqlite3 or MCAP storage, and a bare ``.mcap`` file (the one file of a rosbag2 MCAP directory)."""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

import numpy as np
from rosbags.typesys import Stores, get_typestore

STORAGES = ("ros1", "sqlite3", "mcap", "mcap-file")
IMAGE = "sensor_msgs/msg/Image"
COMPRESSED = "sensor_msgs/msg/CompressedImage"
CAMERA_INFO = "sensor_msgs/msg/CameraInfo"


def typestore(storage: str):
    return get_typestore(Stores.ROS1_NOETIC if storage == "ros1" else Stores.LATEST)


def _header(ts, stamp_ns: int, frame_id: str = "camera"):
    time = ts.types["builtin_interfaces/msg/Time"](sec=stamp_ns // 10**9, nanosec=stamp_ns % 10**9)
    cls = ts.types["std_msgs/msg/Header"]
    if "seq" in cls.__dataclass_fields__:
        return cls(seq=0, stamp=time, frame_id=frame_id)
    return cls(stamp=time, frame_id=frame_id)


def image(stamp_ns, encoding, width, height, step, data, bigendian=0):
    """A builder of a ``sensor_msgs/Image``: ``data`` bytes, rows of ``step`` bytes."""

    def build(ts):
        return ts.types[IMAGE](
            header=_header(ts, stamp_ns),
            height=height,
            width=width,
            encoding=encoding,
            is_bigendian=bigendian,
            step=step,
            data=np.frombuffer(bytes(data), np.uint8),
        )

    return IMAGE, build


def compressed(stamp_ns, fmt, data):
    def build(ts):
        return ts.types[COMPRESSED](
            header=_header(ts, stamp_ns), format=fmt, data=np.frombuffer(bytes(data), np.uint8)
        )

    return COMPRESSED, build


def camera_info(stamp_ns, width, height, k, d, model="plumb_bob"):
    def build(ts):
        cls = ts.types[CAMERA_INFO]
        upper = "K" in cls.__dataclass_fields__
        roi = ts.types["sensor_msgs/msg/RegionOfInterest"](
            x_offset=0, y_offset=0, height=0, width=0, do_rectify=False
        )
        p = np.array([k[0], 0, k[2], 0, 0, k[4], k[5], 0, 0, 0, 1, 0], float)
        mats = {
            "d": np.asarray(d, float),
            "k": np.asarray(k, float),
            "r": np.eye(3).reshape(-1),
            "p": p,
        }
        return cls(
            header=_header(ts, stamp_ns),
            height=height,
            width=width,
            distortion_model=model,
            **{(n.upper() if upper else n): v for n, v in mats.items()},
            binning_x=0,
            binning_y=0,
            roi=roi,
        )

    return CAMERA_INFO, build


def other(msgtype: str, build):
    return msgtype, build


def write(path: Path, storage: str, messages) -> Path:
    """Writes ``messages`` — ``(topic, bag_ns, (msgtype, builder))`` in any order — to a bag
    at ``path`` (a ``.bag`` file, a directory or a ``.mcap`` file); returns the path."""
    ts = typestore(storage)
    if storage == "ros1":
        from rosbags.rosbag1 import Writer

        with Writer(path) as w:
            conns = {}
            for topic, t, (msgtype, build) in sorted(messages, key=lambda m: m[1]):
                if topic not in conns:
                    conns[topic] = w.add_connection(topic, msgtype, typestore=ts)
                w.write(conns[topic], t, ts.serialize_ros1(build(ts), msgtype))
        return path
    from rosbags.rosbag2 import StoragePlugin, Writer

    plugin = StoragePlugin.SQLITE3 if storage == "sqlite3" else StoragePlugin.MCAP
    target = path if storage != "mcap-file" else Path(tempfile.mkdtemp()) / "bag"
    with Writer(target, version=9, storage_plugin=plugin) as w:
        conns = {}
        for topic, t, (msgtype, build) in sorted(messages, key=lambda m: m[1]):
            if topic not in conns:
                conns[topic] = w.add_connection(topic, msgtype, typestore=ts)
            w.write(conns[topic], t, ts.serialize_cdr(build(ts), msgtype))
    if storage == "mcap-file":
        [inner] = target.glob("*.mcap")
        shutil.move(inner, path)
        shutil.rmtree(target.parent)
    return path


def bag_path(folder: Path, storage: str, name: str = "run") -> Path:
    return folder / {"ros1": f"{name}.bag", "mcap-file": f"{name}.mcap"}.get(storage, name)
