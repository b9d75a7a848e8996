"""``vigil.video``: H.264 MP4 that decodes to the frames written (codec, pixel format, count, rate
and colours checked by decoding with FFmpeg through PyAV), and no file unless it was completed."""

from __future__ import annotations

import av
import numpy as np
import pytest

from vigil.video import VideoWriter, probe


def frames(n: int, width: int = 320, height: int = 240) -> list[np.ndarray]:
    """RGB frames: a red left half, a blue right half, and a white bar moving right."""
    out = []
    for k in range(n):
        image = np.zeros((height, width, 3), np.uint8)
        image[:, : width // 2] = (220, 30, 30)
        image[:, width // 2 :] = (30, 30, 220)
        image[height // 3 : height // 2, 8 * k : 8 * k + 16] = 255
        out.append(image)
    return out


def decoded(path) -> list[np.ndarray]:
    with av.open(str(path)) as container:
        return [f.to_ndarray(format="rgb24") for f in container.decode(video=0)]


def test_the_video_is_h264_with_every_frame_at_its_rate(tmp_path):
    path = tmp_path / "out" / "clip.mp4"
    written = frames(12)
    with VideoWriter(path, fps=30.0) as writer:
        for image in written:
            writer.write(image)
    info = probe(path)
    assert info == {
        "codec": "h264",
        "width": 320,
        "height": 240,
        "pix_fmt": "yuv420p",
        "fps": 30.0,
        "frames": 12,
    }
    back = decoded(path)
    assert len(back) == 12
    worst = max(float(np.abs(a.astype(int) - b).mean()) for a, b in zip(back, written, strict=True))
    assert worst < 3.0, f"decoded frames differ from the written ones by {worst:.2f} on average"
    assert not list(tmp_path.rglob(".*partial*"))


def test_bgr_and_gray_frames_keep_their_colours(tmp_path):
    red_bgr = np.zeros((64, 96, 3), np.uint8)
    red_bgr[..., 2] = 200
    with VideoWriter(tmp_path / "bgr.mp4", fps=10, order="bgr") as writer:
        for _ in range(3):
            writer.write(red_bgr)
    rgb = decoded(tmp_path / "bgr.mp4")[0].reshape(-1, 3).mean(axis=0)
    assert rgb[0] > 180 and rgb[1] < 20 and rgb[2] < 20, rgb
    gray = np.full((64, 96), 90, np.uint8)
    with VideoWriter(tmp_path / "gray.mp4", fps=10) as writer:
        writer.write(gray)
    back = decoded(tmp_path / "gray.mp4")[0]
    assert np.abs(back.astype(int) - 90).max() <= 2


def test_odd_sizes_are_padded_to_even_by_repeating_the_edge(tmp_path):
    image = frames(1, width=161, height=121)[0]
    with VideoWriter(tmp_path / "odd.mp4", fps=5) as writer:
        writer.write(image)
    info = probe(tmp_path / "odd.mp4")
    assert (info["width"], info["height"], info["frames"]) == (162, 122, 1)
    back = decoded(tmp_path / "odd.mp4")[0]
    assert np.abs(back[:121, :161].astype(int) - image).mean() < 3.0


def test_a_failed_run_leaves_no_video_and_no_temporary_file(tmp_path):
    path = tmp_path / "clip.mp4"
    with pytest.raises(RuntimeError, match="boom"), VideoWriter(path, fps=10) as writer:
        for image in frames(3):
            writer.write(image)
        raise RuntimeError("boom")
    assert list(tmp_path.iterdir()) == []


def test_bad_frames_are_refused_with_the_frame_number(tmp_path):
    path = tmp_path / "clip.mp4"
    writer = VideoWriter(path, fps=10)
    writer.write(frames(1)[0])
    with pytest.raises(ValueError, match=r"clip.mp4: frame 1 is 160x120, the video is 320x240"):
        writer.write(frames(1, 160, 120)[0])
    with pytest.raises(ValueError, match="frame 1: expected a uint8"):
        writer.write(np.zeros((240, 320, 3), np.float32))
    writer.abort()
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(ValueError, match="fps"):
        VideoWriter(path, fps=0)
    with pytest.raises(ValueError, match="order"):
        VideoWriter(path, order="yuv")


def test_a_writer_closed_without_frames_writes_nothing(tmp_path):
    VideoWriter(tmp_path / "empty.mp4").close()
    assert list(tmp_path.iterdir()) == []
