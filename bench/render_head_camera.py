"""Time per head-camera frame of hrp2c through ``vigil.render`` (320×240 by default).

Each configuration renders the home pose with the neck turning a little every frame (so that
every frame is a new image), after a warm-up frame that creates the GL context. Reported per
configuration: the median and the minimum of ``--rounds`` means of ``--frames`` frames, for
``Renderer.camera`` returning RGB and gray (gray adds OpenCV's conversion). Rows: shadows off
with offsamples 0 and 4 (MSAA), and shadows on with offsamples 4 for reference.

    .venv/bin/python bench/render_head_camera.py [--frames 100] [--rounds 5] [--size 320x240]
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from vigil import render

render.select_backend()
import mujoco  # after the backend is chosen

MJCF = Path(__file__).resolve().parent.parent / "datasets/robots/hrp2c/hrp2c.xml"


def time_frames(renderer, q, neck: int, frames: int, size, gray: bool) -> float:
    """Mean seconds per frame over ``frames`` frames."""
    start = time.perf_counter()
    for k in range(frames):
        q[neck] = 0.3 * ((k % 20) / 20.0 - 0.5)
        renderer.set_configuration(q)
        renderer.camera("head_camera", size=size, gray=gray)
    return (time.perf_counter() - start) / frames


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--frames", type=int, default=100)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--size", default="320x240")
    args = parser.parse_args()
    size = tuple(int(v) for v in args.size.split("x"))
    model = mujoco.MjModel.from_xml_path(str(MJCF))
    neck = model.jnt_qposadr[model.joint("neck_yaw").id]
    info = render.gl_info()
    print(f"backend {info.backend} ({info.renderer}; {info.version}), {size[0]}x{size[1]}")
    print("| shadows | offsamples | RGB ms/frame median (min) | gray ms/frame median (min) |")
    print("|---|---|---|---|")
    for shadows, offsamples in ((False, 0), (False, 4), (True, 4)):
        row = []
        with render.Renderer(model, shadows=shadows, offsamples=offsamples) as renderer:
            mujoco.mj_resetDataKeyframe(model, renderer.data, model.key("home").id)
            q = renderer.data.qpos.copy()
            renderer.set_configuration(q)
            renderer.camera("head_camera", size=size)  # warm-up: makes the context
            for gray in (False, True):
                means = [
                    time_frames(renderer, q, neck, args.frames, size, gray)
                    for _ in range(args.rounds)
                ]
                row.append(f"{1e3 * statistics.median(means):.2f} ({1e3 * min(means):.2f})")
        print(f"| {'on' if shadows else 'off'} | {offsamples} | {row[0]} | {row[1]} |")


if __name__ == "__main__":
    main()
