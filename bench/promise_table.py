"""The paper's promise on every shipped scene with a query: runs ``vigil simulate SCENE -o DIR
--no-video --no-rerun --quiet`` on each and prints one Markdown row per scene — goal error, the
share of frames with some landmark in view and with the guiding one, the longest stretch with
none, the guiding landmark's detection ratio of its in-view frames, the closest body–obstacle
approach, the walking extent and the head camera's offset against the scene's radius and
camera offset, the multibody ZMP margin and the real-time factor.

    .venv/bin/python bench/promise_table.py [SCENE.toml …] [--keep DIR] [--json OUT]

Without scenes it runs every ``datasets/scenes/*.toml`` that has a ``[query]``.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def _scenes(given: list[str]) -> list[Path]:
    if given:
        return [Path(s) for s in given]
    out = []
    for p in sorted((REPO / "datasets/scenes").glob("*.toml")):
        if "query" in tomllib.loads(p.read_text()):
            out.append(p)
    return out


def _row(name: str, scene: dict, m: dict) -> str:
    v = m["in_view"]
    gap = v["longest_gap"]
    gap_text = "none" if gap is None else f"{gap['seconds']:.2f} s at t = {gap['t_start']:.1f} s"
    body = m["body_clearance"]
    clearance = "no obstacle" if body is None else f"{100 * body['min_m']:+.1f} cm"
    robot = scene["robot"]
    return (
        f"| `{name}` | {100 * m['goal']['position_error']:.1f} cm | "
        f"{100 * v['any_share']:.2f} % | {100 * v['guiding_share']:.2f} % | {gap_text} | "
        f"{100 * v['guiding_detected_share']:.2f} % | "
        f"{clearance} | "
        f"{m['walking_extent']['max_m']:.3f} / {robot['radius']} m | "
        f"{m['head_camera']['offset_max_m']:.3f} / {robot.get('camera_offset', 0.0)} m | "
        f"{100 * m['zmp_margin']['multibody_min']:.1f} cm | {m['real_time_factor']:.2f}× |"
    )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scenes", nargs="*")
    ap.add_argument("--keep", help="keep each run's output under this folder")
    ap.add_argument("--json", help="write every run's metrics.json, by scene, to this file")
    args = ap.parse_args()
    vigil = REPO / ".venv/bin/vigil"
    root = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="vigil-promise-"))
    root.mkdir(parents=True, exist_ok=True)
    rows, all_metrics, failed = [], {}, 0
    for path in _scenes(args.scenes):
        out = root / path.stem
        cmd = [str(vigil), "simulate", str(path), "-o", str(out)]
        cmd += ["--no-video", "--no-rerun", "--quiet"]
        res = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if res.returncode != 0:
            print(f"{path.name}: exit {res.returncode}: {res.stderr.strip()}", file=sys.stderr)
            failed += 1
            continue
        m = json.loads((out / "metrics.json").read_text())
        all_metrics[path.name] = m
        rows.append(_row(path.name, tomllib.loads(path.read_text()), m))
        print(rows[-1], flush=True)
    print()
    print(
        "| scene | goal error | some landmark in view | guiding in view | longest stretch "
        "without one | guiding detected of in view | closest body–obstacle | walking extent / "
        "radius | head camera offset / camera_offset | multibody ZMP margin | real-time factor |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    print("\n".join(rows))
    if args.json:
        Path(args.json).write_text(json.dumps(all_metrics, indent=1))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
