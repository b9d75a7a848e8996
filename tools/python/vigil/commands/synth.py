"""``vigil synth``: the optimal free-space path between two poses keeping a landmark in view."""

from __future__ import annotations

import argparse
import json
import math
import sys

from vigil.errors import UserError

HELP = """\
Numbers are comma-separated; negative values are written as they are (--fov -20,35).
Angles are degrees on the command line and radians in the JSON output.
Examples:
  vigil synth --start 3,0,180 --goal 0,2,-90 --landmark 0,0 --fov 30 --q 2.3
  vigil synth --start -3,1,0 --goal 2,2,200 --landmark 0,0 --fov -20,35 --q 1 --json
"""


def register(sub) -> None:
    p = sub.add_parser(
        "synth",
        help="optimal path between two poses keeping a landmark in the field of view (paper §4.2)",
        description="Optimal free-space synthesis: the cheapest path (spirals S±, lines L, rotations R) "
        "from START to GOAL that keeps LANDMARK within the field of view, backward metres costing Q.",
        epilog=HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "--start", required=True, metavar="X,Y,THETA_DEG", help="start pose (m, m, degrees)"
    )
    p.add_argument(
        "--goal", required=True, metavar="X,Y,THETA_DEG", help="goal pose (m, m, degrees)"
    )
    p.add_argument("--landmark", required=True, metavar="X,Y", help="landmark position (m)")
    p.add_argument(
        "--fov",
        required=True,
        metavar="DEG[,DEG]",
        help="field of view: '30' means |φ| ≤ 30°, '-20,35' means -20° ≤ φ ≤ 35° (φ: landmark bearing, "
        "counter-clockwise from the heading)",
    )
    p.add_argument("--q", required=True, type=str, metavar="Q", help="backward penalty Q ≥ 1")
    p.add_argument(
        "--range",
        metavar="RMIN,RMAX",
        help="sensor distance limits (m); default r_min = 1%% of the smaller start/goal distance, no r_max",
    )
    p.add_argument(
        "--step-length", type=float, default=0.2, metavar="M", help="footprints: step length (0.2)"
    )
    p.add_argument(
        "--step-width", type=float, default=0.19, metavar="M", help="footprints: feet apart (0.19)"
    )
    p.add_argument(
        "--max-turn", type=float, default=0.3, metavar="RAD", help="footprints: turn per step (0.3)"
    )
    p.add_argument(
        "--json",
        action="store_true",
        help="print JSON (angles in radians, with the footprints `vigil walk` reads) instead of text",
    )
    p.set_defaults(func=run)


def numbers(text: str, name: str, counts: tuple[int, ...]) -> list[float]:
    """The comma-separated finite numbers of ``--name``, checking how many there are."""
    parts = [p.strip() for p in text.split(",")]
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise UserError(
            f"--{name}: expected {' or '.join(map(str, counts))} comma-separated numbers, got {text!r}"
        ) from None
    if len(values) not in counts:
        raise UserError(
            f"--{name}: expected {' or '.join(map(str, counts))} comma-separated numbers, got {len(values)}"
        )
    for v in values:
        if not math.isfinite(v):
            raise UserError(f"--{name}: {v} is not a finite number")
    return values


def run(args) -> int:
    from vigil import synthesis

    sx, sy, st = numbers(args.start, "start", (3,))
    gx, gy, gt = numbers(args.goal, "goal", (3,))
    landmark = numbers(args.landmark, "landmark", (2,))
    fov_deg = numbers(args.fov, "fov", (1, 2))
    fov = (-abs(fov_deg[0]), abs(fov_deg[0])) if len(fov_deg) == 1 else (fov_deg[0], fov_deg[1])
    (q,) = numbers(args.q, "q", (1,))
    r_min = r_max = None
    if args.range is not None:
        r_min, r_max = numbers(args.range, "range", (2,))
    try:
        path = synthesis.shortest(
            start=(sx, sy, math.radians(st)),
            goal=(gx, gy, math.radians(gt)),
            landmark=landmark,
            fov=(math.radians(fov[0]), math.radians(fov[1])),
            q=q,
            r_min=r_min,
            r_max=r_max,
        )
    except ValueError as err:
        raise UserError(str(err)) from None
    samples = path.sample(0.01, math.radians(1.0))
    for name in ("step_length", "step_width", "max_turn"):
        value = getattr(args, name)
        if not (math.isfinite(value) and 0 < value < 10):
            raise UserError(f"--{name.replace('_', '-')}: must be a positive number, got {value}")
    if args.json:
        feet = path.footprints(args.step_length, args.step_width, args.max_turn)
        doc = {
            "word": path.word,
            "cost": path.cost,
            "length": path.length,
            "optimality": path.optimality,
            "segments": [
                {k: s[k] for k in ("kind", "sign", "direction", "length", "cost")}
                for s in path.segments
            ],
            "samples": [[float(v) for v in row[:4]] + [int(row[4])] for row in samples],
            "footprints": [f.to_dict() for f in feet],
        }
        json.dump(doc, sys.stdout)
        sys.stdout.write("\n")
        return 0
    opt = path.optimality
    print(f"word:    {path.word or '(no motion)'}")
    print(f"cost:    {path.cost:.6f} m  (backward metres × {q:g})")
    print(f"length:  {path.length:.6f} m")
    if opt["kind"] == "optimal":
        print("optimal: yes")
    else:
        print(
            f"optimal: no optimum exists within r ≥ {opt['r_min']:.4g} m; this path is within "
            f"{opt['excess_bound']:.4g} m of the infimum (ε-optimal)"
        )
    print(
        f"{'#':>3}  {'kind':<7}{'sign':<5}{'direction':<10}{'length [m]':>11}{'cost [m]':>11}  end (x, y, θ°)"
    )
    for i, s in enumerate(path.segments):
        ex, ey, et = s["end"]
        print(
            f"{i:>3}  {s['kind']:<7}{s['sign'] or '':<5}{s['direction']:<10}{s['length']:>11.4f}{s['cost']:>11.4f}"
            f"  ({ex:.3f}, {ey:.3f}, {math.degrees(et):.1f})"
        )
    print(
        f"samples: {len(samples)} (every ≤ 1 cm of travel and ≤ 1° of rotation; --json prints them)"
    )
    return 0
