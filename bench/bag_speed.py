"""``vigil track``'s time per frame on the same frames read from PNG files and from ROS bags
(ROS 1, rosbag2 sqlite3, rosbag2 MCAP, bare MCAP; mono8 Image messages).

    .venv/bin/vigil simulate datasets/scenes/two_landmarks.toml -o out/bench-bags/sim \\
        --seconds 4 --frames --no-video --no-rerun --quiet
    .venv/bin/python bench/bag_speed.py out/bench-bags/sim/sequence --rounds 5

Each source — all the frames, and their first half — is tracked ``--rounds`` times in this
process (tags, as ``vigil track --tags`` does: reading, decoding, detection, pose, tracking
state, the JSON-ready records), interleaved, and the best round is kept. The time per frame is
the slope between the two lengths (what each further frame costs), in CPU time (the host is
shared); the fixed cost (opening the bag, building its message types) is the rest. Reading
alone (open, iterate, decode to grey) is timed the same way: a bag's frames are the PNG
files' pixels, so the tracking that follows is the same work, and what a bag adds per frame is
its reading time less the PNG files', over the folder's tracking time per frame.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path

import cv2

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

import bag_writer as bw

from vigil import recorded
from vigil._core.camera import Camera
from vigil.track import track_sequence


def frames(seq: Path):
    out = []
    for line in (seq / "timestamps.txt").read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            name, t = line.split()
            out.append((cv2.imread(str(seq / name), cv2.IMREAD_UNCHANGED), float(t)))
    return out


def write_sources(folder: Path, seq: Path, imgs, k) -> dict[str, tuple]:
    """A PNG folder and one bag per storage holding ``imgs``."""
    h, w = imgs[0][0].shape
    png = folder / "png"
    png.mkdir(parents=True)
    shutil.copy(seq / "camera.xml", png)
    lines = []
    msgs = [("/cam/camera_info", 1, bw.camera_info(0, w, h, k, [0] * 5))]
    for i, (img, t) in enumerate(imgs):
        cv2.imwrite(str(png / f"frame{i:05d}.png"), img)
        lines.append(f"frame{i:05d}.png {t!r}")
        ns = round(t * 1e9)
        msgs.append(("/cam/image_raw", 10 + ns, bw.image(ns, "mono8", w, h, w, img.tobytes())))
    (png / "timestamps.txt").write_text("\n".join(lines) + "\n")
    sources = {"PNG folder": (str(png), png / "camera.xml", None)}
    for storage in bw.STORAGES:
        (folder / storage).mkdir()
        bag = bw.write(bw.bag_path(folder / storage, storage), storage, msgs)
        sources[f"bag: {storage}"] = (str(bag), None, recorded.Options(topic="/cam/image_raw"))
    return sources


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("sequence", type=Path, help="a vigil simulate --frames sequence folder")
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--family", default="tag36h11")
    ap.add_argument("--tag-size", type=float, default=1.0)
    args = ap.parse_args()
    seq = args.sequence
    cam = Camera.load(seq / "camera.xml").to_dict()
    k = [cam["px"], 0, cam["u0"], 0, cam["py"], cam["v0"], 0, 0, 1]
    imgs = frames(seq)
    h, w = imgs[0][0].shape
    n, half = len(imgs), len(imgs) // 2
    tags = (args.family, args.tag_size)

    def read(spec, camera, opts):
        src = recorded.open_source(spec, camera, opts)
        return sum(1 for _ in src.frames())

    def track(spec, camera, opts):
        return len(track_sequence(spec, camera, tags=tags, quiet=True, options=opts)["frames"])

    with tempfile.TemporaryDirectory() as tmp:
        full = write_sources(Path(tmp) / "full", seq, imgs, k)
        short = write_sources(Path(tmp) / "half", seq, imgs[:half], k)
        best = {}
        for _ in range(args.rounds):
            for what, fn in (("read", read), ("track", track)):
                for name in full:
                    for m, src in ((n, full[name]), (half, short[name])):
                        t0 = time.process_time()
                        assert fn(*src) == m
                        dt = time.process_time() - t0
                        key = (what, name, m)
                        best[key] = min(best.get(key, float("inf")), dt)

    def slope(what, name):
        return (best[(what, name, n)] - best[(what, name, half)]) / (n - half)

    png_read, png_track = slope("read", "PNG folder"), slope("track", "PNG folder")
    print(f"{n} and {half} frames of {w}×{h}, CPU time, best of {args.rounds} rounds each")
    print("| source | reading ms per frame | tracking ms per frame | added to the PNG folder's "
          "time per frame | fixed cost (open) ms |")  # fmt: skip
    print("|---|---|---|---|---|")
    for name in full:
        r, t = slope("read", name), slope("track", name)
        fixed = best[("track", name, n)] - n * t
        added = 100 * (r - png_read) / png_track
        print(f"| {name} | {r * 1e3:.3f} | {t * 1e3:.3f} | {added:+.1f} % | {fixed * 1e3:.0f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
