"""ROS bags into ``vigil track`` and ``vigil servo``: bags written here with the ``rosbags``
writers (ROS 1, rosbag2 sqlite3, rosbag2 MCAP, bare MCAP) from a sequence that ``vigil
simulate --frames`` renders, in every encoding vigil decodes, give the same tag poses as the
image folder — bit for bit where the decoding is lossless (mono, 16-bit either endianness,
RGB/BGR(A) of a grey image, YUV 4:2:2 with neutral chroma, PNG) and close where it is not
(Bayer demosaicing, JPEG). Also: the Bayer naming (ROS vs OpenCV) on synthetic mosaics,
header and bag stamps, --start/--end, the camera from CameraInfo, undistorted frames for the
ViSP model tracker, and bad input exiting 2 with nothing written."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import bag_writer as bw
import cv2
import numpy as np
import pytest

from vigil import image_msg, recorded
from vigil.track import track_sequence

REPO = Path(__file__).resolve().parent.parent
MBT = Path("/usr/share/visp-images-data/ViSP-images/mbt")
TAGS = ("tag36h11", 1.0)
HEADER_OFFSET = 1_700_000_000 * 10**9  # header stamps: an epoch time; the bag's: from 5 s
BAG_OFFSET = 5 * 10**9


@pytest.fixture(scope="module")
def sequence(tmp_path_factory) -> Path:
    """1 s of the two-landmark closed loop, its frames written as a sequence (31 frames)."""
    out = tmp_path_factory.mktemp("sim") / "run"
    subprocess.run(
        [sys.executable, "-m", "vigil", "simulate", "datasets/scenes/two_landmarks.toml", "-o",
         str(out), "--seconds", "1", "--frames", "--no-video", "--no-rerun", "--quiet"],
        cwd=REPO, check=True, capture_output=True, timeout=600,
    )  # fmt: skip
    return out / "sequence"


def frames_of(seq: Path) -> tuple[list[np.ndarray], list[float]]:
    images, stamps = [], []
    for line in (seq / "timestamps.txt").read_text().splitlines():
        if line.startswith("#") or not line.strip():
            continue
        name, t = line.split()
        images.append(cv2.imread(str(seq / name), cv2.IMREAD_UNCHANGED))
        stamps.append(float(t))
    return images, stamps


def camera_k(seq: Path) -> list[float]:
    from vigil._core.camera import Camera

    d = Camera.load(seq / "camera.xml").to_dict()
    return [d["px"], 0, d["u0"], 0, d["py"], d["v0"], 0, 0, 1]


def bayer_mosaic(rgb: np.ndarray, pattern: str) -> np.ndarray:
    """The ROS ``bayer_<pattern>`` mosaic of an RGB image: ``pattern`` names the colours of
    the top-left 2×2 block row by row."""
    out = np.empty(rgb.shape[:2], rgb.dtype)
    for k, c in enumerate(pattern):
        dy, dx = divmod(k, 2)
        out[dy::2, dx::2] = rgb[dy::2, dx::2, "rgb".index(c)]
    return out


def encode(gray: np.ndarray, encoding: str) -> tuple[bytes, int, int]:
    """``(data, step, is_bigendian)`` of a grey image in ``encoding``, rows padded."""
    h, w = gray.shape
    if encoding == "mono8":
        px = gray[..., None]
    elif encoding in ("mono16", "mono16_be"):
        px = (gray.astype(np.uint16) * 257).astype(">u2" if encoding.endswith("be") else "<u2")
        px = px.view(np.uint8).reshape(h, w, 2)
    elif encoding in ("rgb8", "bgr8"):
        px = np.repeat(gray[..., None], 3, axis=2)
    elif encoding in ("rgba8", "bgra8"):
        px = np.concatenate(
            [np.repeat(gray[..., None], 3, axis=2), np.full((h, w, 1), 255, np.uint8)], axis=2
        )
    elif encoding.startswith("bayer_"):
        px = bayer_mosaic(np.repeat(gray[..., None], 3, axis=2), encoding[6:10])[..., None]
    elif encoding in ("yuv422", "yuv422_yuy2"):
        px = np.full((h, w, 2), 128, np.uint8)
        px[..., 1 if encoding == "yuv422" else 0] = gray
    else:
        raise AssertionError(encoding)
    row = px.reshape(h, -1)
    step = row.shape[1] + 7  # padded rows
    padded = np.zeros((h, step), np.uint8)
    padded[:, : row.shape[1]] = row
    return padded.tobytes(), step, int(encoding.endswith("_be"))


RAW = ["mono8", "mono16", "mono16_be", "rgb8", "bgr8", "rgba8", "bgra8", "yuv422",
       "yuv422_yuy2", "bayer_rggb8", "bayer_bggr8", "bayer_gbrg8", "bayer_grbg8"]  # fmt: skip
COMPRESSED = ["png", "jpeg"]
LOSSY = {"bayer_rggb8", "bayer_bggr8", "bayer_gbrg8", "bayer_grbg8", "jpeg"}


def topic_of(encoding: str) -> str:
    if encoding in COMPRESSED:
        return f"/{encoding}/image_raw/compressed"
    return "/cam/image_raw" if encoding == "mono8" else f"/{encoding}/image_raw"


def bag_messages(seq: Path, encodings=RAW + COMPRESSED, info_d=(0, 0, 0, 0, 0)):
    images, stamps = frames_of(seq)
    h, w = images[0].shape
    k = camera_k(seq)
    msgs = []
    for enc in encodings:
        topic = topic_of(enc)
        ns = topic.split("/")[1]
        msgs.append(
            (f"/{ns}/camera_info", BAG_OFFSET, bw.camera_info(HEADER_OFFSET, w, h, k, info_d))
        )
        for i, (img, t) in enumerate(zip(images, stamps, strict=True)):
            header = HEADER_OFFSET + round(t * 1e9)
            bag = BAG_OFFSET + round(t * 1e9) + 1_000_000 + i * 137  # a receive delay
            if enc in COMPRESSED:
                ok, data = cv2.imencode(".png" if enc == "png" else ".jpg", img)
                assert ok
                fmt = "mono8; png compressed mono8" if enc == "png" else "jpeg"
                msgs.append((topic, bag, bw.compressed(header, fmt, data.tobytes())))
            else:
                data, step, be = encode(img, enc)
                name = "mono16" if enc.startswith("mono16") else enc
                msgs.append((topic, bag, bw.image(header, name, w, h, step, data, be)))
    return msgs


@pytest.fixture(scope="module")
def bags(sequence, tmp_path_factory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("bags")
    msgs = bag_messages(sequence)
    return {s: bw.write(bw.bag_path(folder / s, s), s, msgs) for s in bw.STORAGES if
            (folder / s).mkdir() is None}  # fmt: skip


@pytest.fixture(scope="module")
def reference(sequence) -> list[dict]:
    return track_sequence(str(sequence), sequence / "camera.xml", tags=TAGS, quiet=True)["frames"]


def poses(frames) -> list[dict]:
    return [{d["id"]: (d["corners"], d["cMo"]) for d in f["detections"]} for f in frames]


@pytest.mark.parametrize("storage", bw.STORAGES)
@pytest.mark.parametrize("encoding", RAW + COMPRESSED)
def test_every_encoding_in_every_storage_gives_the_folders_poses(
    bags, reference, storage, encoding
):
    opts = recorded.Options(topic=topic_of(encoding))
    result = track_sequence(str(bags[storage]), None, tags=TAGS, quiet=True, options=opts)
    frames = result["frames"]
    assert len(frames) == len(reference)
    got, want = poses(frames), poses(reference)
    assert sum(map(len, want)) >= len(reference), "the tag is seen in every frame"
    if encoding not in LOSSY:
        assert got == want, "lossless decoding gives the folder's poses bit for bit"
    else:
        corners, dt = 0.0, 0.0
        for g, w in zip(got, want, strict=True):
            assert g.keys() == w.keys()
            for tag in w:
                corners = max(corners, np.abs(np.subtract(g[tag][0], w[tag][0])).max())
                depth = np.linalg.norm(np.asarray(w[tag][1])[:3, 3])
                dt = max(dt, np.linalg.norm(np.subtract(g[tag][1], w[tag][1])[:3, 3]) / depth)
        print(f"{encoding} {storage}: corners {corners:.3f} px, position {100 * dt:.2f} %")
        assert corners < 1.0, f"corners {corners:.3f} px from the folder's"
        assert dt < 0.02, f"position {100 * dt:.2f} % of the distance from the folder's"
    src = result["source"]
    assert src["kind"] == "bag" and src["bag"] == str(bags[storage])
    assert src["topic"] == topic_of(encoding)
    kind = "CompressedImage" if encoding in COMPRESSED else "Image"
    assert src["message_type"] == f"sensor_msgs/msg/{kind}"
    expected = {"png": "mono8; png compressed mono8", "mono16_be": "mono16"}.get(encoding, encoding)
    assert src["encoding"] == expected
    assert src["camera"] == {"topic": f"/{topic_of(encoding).split('/')[1]}/camera_info"}
    assert result["camera"] == reference_camera(bags, storage)


def reference_camera(bags, storage):
    return {"width": 320, "height": 240, "px": 207.84609690826528, "py": 207.84609690826528,
            "u0": 159.5, "v0": 119.5, "distortion": None}  # fmt: skip


@pytest.mark.parametrize("pattern", ["rggb", "bggr", "gbrg", "grbg"])
def test_bayer_patterns_decode_to_the_colours_they_mosaic(pattern):
    """A colour image mosaicked by the ROS pattern's definition and decoded must give the
    original colours back (on flat patches); the ROS → OpenCV code offset is what makes that
    hold. A grey result of a red, a green and a blue patch tells a wrong mapping apart."""
    rgb = np.zeros((40, 60, 3), np.uint8)
    rgb[:, :20] = (200, 30, 10)
    rgb[:, 20:40] = (20, 180, 40)
    rgb[:, 40:] = (10, 40, 220)
    mosaic = bayer_mosaic(rgb, pattern)
    back = image_msg.demosaic(mosaic, pattern)
    inner = (slice(4, -4), [slice(4, 16), slice(24, 36), slice(44, 56)])
    for cols, colour in zip(inner[1], ((200, 30, 10), (20, 180, 40), (10, 40, 220)), strict=True):
        assert np.all(back[inner[0], cols] == colour), (pattern, back[10, cols.start])
    gray = image_msg.decode_raw(f"bayer_{pattern}8", 60, 40, 60, False, mosaic.tobytes())
    assert np.array_equal(gray[10:30, 4:16], np.full((20, 12), image_msg.luma(rgb)[0, 0]))


def test_16_bit_samples_honour_is_bigendian():
    v = np.array([[0, 257, 65535, 32896]], np.uint16)
    for be, dt in ((False, "<u2"), (True, ">u2")):
        got = image_msg.decode_raw("mono16", 4, 1, 8, be, v.astype(dt).tobytes())
        assert got.tolist() == [[0, 1, 255, 128]]


def test_stamps_are_the_headers_or_the_bags(bags, sequence):
    _, stamps = frames_of(sequence)
    for stamp in ("header", "bag"):
        opts = recorded.Options(topic="/cam/image_raw", stamp=stamp)
        frames = track_sequence(str(bags["ros1"]), None, tags=TAGS, quiet=True, options=opts)[
            "frames"
        ]
        header = [f["header_stamp"] for f in frames]
        bag = [f["bag_stamp"] for f in frames]
        np.testing.assert_allclose(np.subtract(header, HEADER_OFFSET * 1e-9), stamps, atol=1e-6)
        assert all(b - h != 0 for b, h in zip(bag, header, strict=True))
        assert [f["stamp"] for f in frames] == (header if stamp == "header" else bag)


def test_start_and_end_cut_the_frames(bags, sequence):
    _, stamps = frames_of(sequence)
    opts = recorded.Options(topic="/cam/image_raw", start=0.3, end=0.6)
    frames = track_sequence(str(bags["mcap"]), None, tags=TAGS, quiet=True, options=opts)["frames"]
    ns = [round(t * 1e9) for t in stamps]
    want = [i for i, t in enumerate(ns) if 0.3e9 <= t - ns[0] <= 0.6e9]
    assert [f["index"] for f in frames] == want and len(want) >= 8


def run(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", "vigil", *map(str, args)], cwd=REPO,
                          capture_output=True, text=True, timeout=timeout, check=False)  # fmt: skip


def test_the_command_line_reads_a_bag_and_records_its_source(bags, tmp_path):
    out = tmp_path / "track.json"
    res = run("track", bags["mcap-file"], "--topic", "/png/image_raw/compressed", "--tags",
              *("tag36h11", "--tag-size", "1.0", "-o", out, "--quiet"))  # fmt: skip
    assert res.returncode == 0, res.stderr
    doc = json.loads(out.read_text())
    assert doc["source"]["storage"] == "mcap file"
    assert doc["source"]["message_type"] == "sensor_msgs/msg/CompressedImage"
    assert len(doc["frames"]) == 31 and doc["frames"][0]["header_stamp"] > 1.6e9


def test_servo_reads_a_bag(bags, sequence, tmp_path):
    common = ["--tags", "tag36h11", "--tag-size", "1.0", "--target", "2",
              "--desired-pose", "0,0,3,3.14159265358979,0,0", "--quiet"]  # fmt: skip
    a, b = tmp_path / "folder.json", tmp_path / "bag.json"
    res = run("servo", sequence, "--camera", sequence / "camera.xml", *common, "-o", a)
    assert res.returncode == 0, res.stderr
    res = run("servo", bags["sqlite3"], "--topic", "/cam/image_raw", *common, "-o", b)
    assert res.returncode == 0, res.stderr
    fa, fb = json.loads(a.read_text())["frames"], json.loads(b.read_text())["frames"]
    assert [f["velocity"] for f in fa] == [f["velocity"] for f in fb]
    assert any(f["state"] == "servoed" for f in fb)


def test_zero_and_backward_header_stamps_are_warned_about(sequence, tmp_path):
    images, _ = frames_of(sequence)
    img = images[0]
    h, w = img.shape
    data, step, _ = encode(img, "mono8")
    stamps = [0, 0, 3 * 10**9, 2 * 10**9, 4 * 10**9]
    msgs = [("/cam/camera_info", 1, bw.camera_info(0, w, h, camera_k(sequence), [0] * 5))]
    msgs += [("/cam/image_raw", 10 + i, bw.image(s, "mono8", w, h, step, data))
             for i, s in enumerate(stamps)]  # fmt: skip
    bag = bw.write(tmp_path / "stamps.bag", "ros1", msgs)
    res = run(
        "track", bag, "--tags", "tag36h11", "--tag-size", "1", "-o", tmp_path / "t.json", "--quiet"
    )
    assert res.returncode == 0, res.stderr
    assert "2 header stamps are zero" in res.stderr
    assert "header stamps go backwards 1 times" in res.stderr
    res = run("track", bag, "--stamp", "bag", "--tags", "tag36h11", "--tag-size", "1", "-o",
              tmp_path / "u.json", "--quiet")  # fmt: skip
    assert res.returncode == 0 and "warning" not in res.stderr


def small_bag(tmp_path, seq, storage="ros1", image=None, info=None, extra=()):
    images, _ = frames_of(seq)
    h, w = images[0].shape
    data, step, _ = encode(images[0], "mono8")
    msgs = [("/cam/image_raw", 10 + i, image or bw.image(i, "mono8", w, h, step, data))
            for i in range(3)]  # fmt: skip
    msgs.append(("/cam/camera_info", 1, info or bw.camera_info(0, w, h, camera_k(seq), [0] * 5)))
    msgs += list(extra)
    return bw.write(bw.bag_path(tmp_path, storage, "small"), storage, msgs)


def fails(tmp_path, *args) -> str:
    out = tmp_path / "out.json"
    res = run("track", *args, "--tags", "tag36h11", "--tag-size", "1", "-o", out, "--quiet")
    assert res.returncode == 2, (res.returncode, res.stderr)
    assert not out.exists() and not list(tmp_path.glob(".out.json*")), "nothing half-written"
    return res.stderr


def test_a_missing_topic_lists_the_image_topics(bags, tmp_path):
    err = fails(tmp_path, bags["ros1"], "--topic", "/nope")
    assert f"{bags['ros1']}: no topic /nope; the bag's image topics are " in err
    assert "/cam/image_raw (sensor_msgs/msg/Image)" in err
    assert "/png/image_raw/compressed (sensor_msgs/msg/CompressedImage)" in err
    err = fails(tmp_path, bags["mcap"])
    assert "give --topic" in err


def test_a_topic_that_is_not_an_image_is_refused(bags, tmp_path):
    err = fails(tmp_path, bags["sqlite3"], "--topic", "/cam/camera_info")
    assert "topic /cam/camera_info has message type sensor_msgs/msg/CameraInfo, not an image" in err


@pytest.mark.parametrize("storage", bw.STORAGES)
def test_a_truncated_or_corrupt_bag_is_named(sequence, tmp_path, storage):
    bag = small_bag(tmp_path, sequence, storage)
    target = bag if bag.is_file() else next(p for p in bag.iterdir() if p.name != "metadata.yaml")
    raw = target.read_bytes()
    target.write_bytes(raw[: len(raw) // 2])
    err = fails(tmp_path, bag)
    assert str(bag) in err and "cannot read" in err
    target.write_bytes(b"\0" * 64 + raw[64:])
    err = fails(tmp_path, bag)
    assert str(bag) in err


@pytest.mark.parametrize(
    "make,message",
    [
        (lambda w, h: bw.image(0, "32FC1", w, h, 4 * w, bytes(4 * w * h)),
         "topic /cam/image_raw: encoding '32FC1' is not decoded"),
        (lambda w, h: bw.compressed(0, "16UC1; compressedDepth png", b"\0" * 20),
         "topic /cam/image_raw: format '16UC1; compressedDepth png' is not decoded"),
        (lambda w, h: bw.compressed(0, "theora", b"\0" * 20),
         "topic /cam/image_raw: format 'theora' is not decoded"),
        (lambda w, h: bw.image(0, "mono8", w, h, w - 1, bytes(w * h)),
         "message 0: step 319 is less than width"),
    ],
)  # fmt: skip
def test_unsupported_encodings_exit_2_naming_topic_and_encoding(sequence, tmp_path, make, message):
    bag = small_bag(tmp_path, sequence, "mcap", image=make(320, 240))
    err = fails(tmp_path, bag)
    assert message in err and str(bag) in err


@pytest.mark.parametrize(
    "k,d,model,message",
    [
        ([0, 0, 0, 0, 0, 0, 0, 0, 1], [0] * 5, "plumb_bob", "K[0] = 0: the camera is not calibrated"),
        (None, [0.1, 0, 0, 0], "equidistant", "distortion model 'equidistant' is not supported"),
        (None, [0.1] * 5, "none", "distortion model 'none' but D is not zero"),
    ],
)  # fmt: skip
def test_bad_camera_info_is_refused(sequence, tmp_path, k, d, model, message):
    info = bw.camera_info(0, 320, 240, k or camera_k(sequence), d, model)
    bag = small_bag(tmp_path, sequence, "sqlite3", info=info)
    err = fails(tmp_path, bag)
    assert f"{bag}: /cam/camera_info: {message}" in err


def test_the_camera_comes_from_a_named_topic_or_a_file(sequence, tmp_path):
    k = camera_k(sequence)
    other = (
        "/calib/info",
        2,
        bw.camera_info(0, 320, 240, [k[0] * 2, 0, k[2], 0, k[4] * 2, k[5], 0, 0, 1], [0] * 5),
    )
    bag = small_bag(tmp_path, sequence, "mcap-file", extra=[other])
    out = tmp_path / "a.json"
    assert run("track", bag, "--camera-info-topic", "/calib/info", "--tags", "tag36h11",
               "--tag-size", "1", "-o", out, "--quiet").returncode == 0  # fmt: skip
    doc = json.loads(out.read_text())
    assert doc["camera"]["px"] == k[0] * 2 and doc["source"]["camera"] == {"topic": "/calib/info"}
    assert run("track", bag, "--camera", sequence / "camera.xml", "--tags", "tag36h11",
               "--tag-size", "1", "-o", out, "--quiet").returncode == 0  # fmt: skip
    doc = json.loads(out.read_text())
    assert doc["camera"]["px"] == k[0] and doc["source"]["camera"]["file"].endswith("camera.xml")
    err = fails(tmp_path, bag, "--camera-info-topic", "/none")
    assert (
        "no sensor_msgs/CameraInfo on /none (the bag's CameraInfo topics: /calib/info, /cam/camera_info)"
        in err
    )


def cube_bag(tmp_path, frames: int, k1: float) -> tuple[Path, list[np.ndarray]]:
    """The first ``frames`` of ViSP's cube in a bag, distorted by ``k1`` (plumb_bob) when not
    zero, with the cube's camera in CameraInfo."""
    from vigil._core.camera import Camera

    c = Camera.load(MBT / "cube.xml").to_dict()
    k = [c["px"], 0, c["u0"], 0, c["py"], c["v0"], 0, 0, 1]
    images = [cv2.imread(str(MBT / "cube" / f"image{i:04d}.pgm"), 0) for i in range(frames)]
    h, w = images[0].shape
    if k1:
        # distort: each distorted pixel takes the undistorted image at its ray
        kk = np.array(k, float).reshape(3, 3)
        u, v = np.meshgrid(np.arange(w, dtype=np.float32), np.arange(h, dtype=np.float32))
        pts = cv2.undistortPoints(
            np.stack([u.ravel(), v.ravel()], 1)[:, None], kk, np.array([k1, 0, 0, 0, 0.0])
        )
        xy = pts.reshape(h, w, 2)
        mx = (xy[..., 0] * kk[0, 0] + kk[0, 2]).astype(np.float32)
        my = (xy[..., 1] * kk[1, 1] + kk[1, 2]).astype(np.float32)
        images = [cv2.remap(im, mx, my, cv2.INTER_LINEAR) for im in images]
    msgs = [("/camera/camera_info", 1, bw.camera_info(0, w, h, k, [k1, 0, 0, 0, 0]))]
    msgs += [("/camera/image_raw", 10 + i, bw.image(i * 10**8, "mono8", w, h, w, im.tobytes()))
             for i, im in enumerate(images)]  # fmt: skip
    return bw.write(tmp_path / f"cube{k1}.bag", "ros1", msgs), images


def test_the_model_tracker_gets_undistorted_frames(tmp_path):
    model = (MBT / "cube.xml", MBT / "cube.cao", MBT / "cube.0.pos")
    n = 15
    seq = tmp_path / "cube"
    seq.mkdir()
    for i in range(n):
        shutil.copy(MBT / "cube" / f"image{i:04d}.pgm", seq)
    want = track_sequence(str(seq), MBT / "cube.xml", model=model, quiet=True)["frames"]
    plain, _ = cube_bag(tmp_path, n, 0.0)
    got = track_sequence(str(plain), None, model=model, quiet=True)["frames"]
    assert [f["model"]["cMo"] for f in got] == [f["model"]["cMo"] for f in want]
    distorted, _ = cube_bag(tmp_path, n, -0.15)
    got = track_sequence(str(distorted), None, model=model, quiet=True)["frames"]
    assert not any(f["model"]["lost"] for f in got)
    for g, w in zip(got, want, strict=True):
        dt = np.linalg.norm(np.subtract(g["model"]["cMo"], w["model"]["cMo"])[:3, 3])
        assert dt < 0.005, f"{dt * 1000:.1f} mm from the undistorted sequence's pose"


# ---------------------------------------------------------------- videos


def write_video(path: Path, images, codec: str, rate: int = 30, pix_fmt: str = "gray") -> Path:
    import av

    with av.open(str(path), "w") as out:
        stream = out.add_stream(codec, rate=rate)
        stream.width, stream.height = images[0].shape[1], images[0].shape[0]
        stream.pix_fmt = pix_fmt
        for img in images:
            frame = av.VideoFrame.from_ndarray(img, format="gray")
            for packet in stream.encode(frame):
                out.mux(packet)
        for packet in stream.encode():
            out.mux(packet)
    return path


@pytest.mark.parametrize(
    "name,codec,pix_fmt,lossless",
    [("run.mkv", "ffv1", "gray", True), ("run.avi", "ffv1", "gray", True),
     ("run.mp4", "libx264", "yuv420p", False)],
)  # fmt: skip
def test_videos_give_the_folders_poses_with_the_containers_times(
    sequence, reference, tmp_path, name, codec, pix_fmt, lossless
):
    images, _ = frames_of(sequence)
    video = write_video(tmp_path / name, images, codec, pix_fmt=pix_fmt)
    out = tmp_path / "track.json"
    res = run("track", video, "--camera", sequence / "camera.xml", "--tags", "tag36h11",
              "--tag-size", "1", "-o", out, "--quiet")  # fmt: skip
    assert res.returncode == 0, res.stderr
    doc = json.loads(out.read_text())
    frames = doc["frames"]
    assert doc["source"]["kind"] == "video" and doc["source"]["video"] == str(video)
    assert len(frames) == len(images)
    np.testing.assert_allclose([f["stamp"] for f in frames], np.arange(len(images)) / 30, atol=1e-3)
    got, want = poses(frames), poses(reference)
    if lossless:
        assert got == want
    else:
        for g, w in zip(got, want, strict=True):
            assert g.keys() == w.keys()
            for tag in w:
                assert np.abs(np.subtract(g[tag][0], w[tag][0])).max() < 1.0


def test_a_video_needs_a_camera_and_a_corrupt_one_is_named(sequence, tmp_path):
    images, _ = frames_of(sequence)
    video = write_video(tmp_path / "v.mkv", images[:3], "ffv1")
    err = fails(tmp_path, video)
    assert "give the camera with --camera FILE" in err
    video.write_bytes(b"not a video at all" * 10)
    err = fails(tmp_path, video, "--camera", sequence / "camera.xml")
    assert f"{video}: cannot read the video" in err


def test_a_rosbag2_without_message_definitions_reads_with_ros2s_types(sequence, tmp_path):
    """Bags recorded before rosbag2 stored message definitions (Humble's sqlite3) are read
    with ROS 2's own types."""
    import sqlite3

    bag = small_bag(tmp_path, sequence, "sqlite3")
    [db] = bag.glob("*.db3")
    with sqlite3.connect(db) as con:
        con.execute("DELETE FROM message_definitions")
    frames = track_sequence(str(bag), None, tags=TAGS, quiet=True)["frames"]
    assert len(frames) == 3 and frames[0]["detections"]
