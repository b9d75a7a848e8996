"""Four AprilTag detectors on the same frames, single thread, decimate 1 and 2.

    .venv/bin/python bench/apriltag_compare.py [--repeats N]

- vigil: ``vigil._core.vision.detect_apriltags`` (Rust over Debian's libapriltag 3.3; zero-copy
  from the NumPy array), timed from Python, so its figure includes the Python call.
- libapriltag C: ``bench/apriltag_raw.c``, compiled here against the same library and timed in
  C: the baseline for vigil's overhead.
- ViSP: ``vpDetectorAprilTag`` through ``vigil._core.visp.detect_apriltags_visp``.
- OpenCV: ``cv2.aruco.ArucoDetector`` with ``DICT_APRILTAG_36h11`` and AprilTag corner refinement.

Frames: ViSP's AprilTag benchmark images (640×480 and 1920×1080, five tag36h11 tags each) and
``AprilTag/AprilTag.pgm``, with their ground-truth corners where ViSP ships them (not for
1920×1080) (Debian ``visp-images-data``). Corner
error: mean distance from each detected corner to the nearest true corner of the same id.
Prints a Markdown table of the best ms/frame over all runs (the least disturbed by other
processes on a shared machine); the detectors alternate in rounds.
"""

from __future__ import annotations

import argparse
import subprocess
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

from vigil._core import vision, visp

ROOT = Path("/usr/share/visp-images-data/ViSP-images/AprilTag")
HERE = Path(__file__).resolve().parent


def read_truth(path: Path | None, swap: bool = False) -> dict[int, np.ndarray | None]:
    """Corners per id from ViSP's files (an id line, then four ``u v`` lines). The 1920×1080
    benchmark image has no corner file: its ids 0–4 are known, its corners are not.
    ``AprilTag/ground_truth_detection.txt`` lists (row, column): ``swap`` turns it to (u, v).
    The files are in libapriltag's pixel convention; the corners come back in vigil's."""
    if path is None:
        return dict.fromkeys(range(5))
    lines = [ln.split() for ln in path.read_text().splitlines() if ln.strip()]
    out = {}
    for k in range(0, len(lines), 5):
        tag_id = int(lines[k][0].split("_")[-1])
        corners = np.array([[float(a), float(b)] for a, b in lines[k + 1 : k + 5]])
        corners = corners[:, ::-1] if swap else corners
        out[tag_id] = corners + vision.LIBAPRILTAG_TO_PIXEL_CENTRE
    return out


FRAMES = [
    (
        "640x480",
        ROOT / "benchmark/640x480/tag36_11_640x480.png",
        ROOT / "benchmark/640x480/corners_tag36_11.txt",
        False,
    ),
    (
        "1920x1080",
        ROOT / "benchmark/1920x1080/tag36_11_1920x1080.png",
        None,
        False,
    ),
    ("AprilTag.pgm", ROOT / "AprilTag.pgm", ROOT / "ground_truth_detection.txt", True),
]


def corner_error(found: dict[int, np.ndarray], truth: dict[int, np.ndarray]) -> float:
    errs = []
    for tag_id, corners in found.items():
        if truth.get(tag_id) is not None:
            d = np.linalg.norm(corners[:, None, :] - truth[tag_id][None, :, :], axis=2)
            errs.append(d.min(axis=1).mean())
    return float(np.mean(errs)) if errs else float("nan")


def timed(fn, repeats: int):
    fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append((time.perf_counter() - t0) * 1e3)
    return min(times), out


def run_vigil(gray, decimate, repeats):
    ms, dets = timed(
        lambda: vision.detect_apriltags(gray, family="tag36h11", decimate=decimate), repeats
    )
    return ms, {d["id"]: np.asarray(d["corners"], float) for d in dets}


def run_visp(gray, decimate, repeats):
    ms, dets = timed(lambda: visp.detect_apriltags_visp(gray, "tag36h11", decimate), repeats)
    return ms, {d["id"]: np.asarray(d["corners"], float) for d in dets}


def run_opencv(gray, decimate, repeats):
    params = cv2.aruco.DetectorParameters()
    params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_APRILTAG
    params.aprilTagQuadDecimate = float(decimate)
    detector = cv2.aruco.ArucoDetector(
        cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_APRILTAG_36h11), params
    )
    ms, (corners, ids, _) = timed(lambda: detector.detectMarkers(gray), repeats)
    ids = [] if ids is None else ids.ravel().tolist()
    # ArUco's AprilTag refinement reports libapriltag's pixel convention (its corners match the
    # benchmark's unconverted ground truth to 0.15 px): converted like libapriltag's.
    shift = vision.LIBAPRILTAG_TO_PIXEL_CENTRE
    return ms, {i: c.reshape(4, 2).astype(float) + shift for i, c in zip(ids, corners, strict=True)}


def run_raw(binary: Path, pgm: Path, decimate, repeats):
    out = subprocess.run(
        [str(binary), str(pgm), str(decimate), str(repeats)],
        check=True,
        capture_output=True,
        text=True,
    )
    lines = out.stdout.split("\n")
    found = {}
    for ln in lines[1:]:
        if ln.strip():
            v = ln.split()
            corners = np.array([float(x) for x in v[1:]]).reshape(4, 2)
            # libapriltag's own convention, converted to vigil's as vigil's detector does
            found[int(v[0])] = corners + vision.LIBAPRILTAG_TO_PIXEL_CENTRE
    return float(lines[0]), found


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=10, help="timed runs per round")
    ap.add_argument("--rounds", type=int, default=5, help="rounds alternating the detectors")
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        binary = Path(tmp) / "apriltag_raw"
        flags = subprocess.run(
            ["pkg-config", "--cflags", "--libs", "apriltag"],
            check=True,
            capture_output=True,
            text=True,
        ).stdout.split()
        subprocess.run(
            [
                "cc",
                "-O2",
                str(HERE / "apriltag_raw.c"),
                "-o",
                str(binary),
                *flags,
                "-lapriltag-utils",
            ],
            check=True,
        )
        for label, image_path, truth_path, swap in FRAMES:
            truth = read_truth(truth_path, swap)
            gray = np.ascontiguousarray(cv2.imread(str(image_path), cv2.IMREAD_GRAYSCALE))
            pgm = Path(tmp) / f"{label}.pgm"
            cv2.imwrite(str(pgm), gray)
            for decimate in (1, 2):
                # Rounds alternate the detectors so that a burst of load from other
                # processes hits them alike; each keeps its best time over all rounds.
                results = {}
                for _ in range(args.rounds):
                    this_round = {
                        "vigil": run_vigil(gray, decimate, args.repeats),
                        "libapriltag C": run_raw(binary, pgm, decimate, args.repeats),
                        "ViSP": run_visp(gray, decimate, args.repeats),
                        "OpenCV ArUco": run_opencv(gray, decimate, args.repeats),
                    }
                    for name, (ms, found) in this_round.items():
                        if name not in results or ms < results[name][0]:
                            results[name] = (ms, found)
                base = results["libapriltag C"][0]
                for name, (ms, found) in results.items():
                    hit = len(set(found) & set(truth))
                    false = len(set(found) - set(truth))
                    rows.append(
                        (
                            label,
                            decimate,
                            name,
                            ms,
                            ms / base,
                            f"{hit}/{len(truth)}",
                            false,
                            corner_error(found, truth),
                        )
                    )
    print(
        "| frame | decimate | detector | ms/frame | × libapriltag C | found | false | corner error px |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(
            f"| {r[0]} | {r[1]} | {r[2]} | {r[3]:.2f} | {r[4]:.3f} | {r[5]} | {r[6]} | {r[7]:.4f} |"
        )


if __name__ == "__main__":
    main()
