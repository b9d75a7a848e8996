"""``vigil figure``: the documentation's figures (PNG and SVG under docs/img/)."""

from __future__ import annotations

import math
from pathlib import Path

from vigil.errors import UserError


def register(sub) -> None:
    p = sub.add_parser("figure", help="render a documentation figure (PNG + SVG)")
    figs = p.add_subparsers(dest="figure", metavar="FIGURE", required=True)
    r = figs.add_parser(
        "synthesis-regions",
        help="plane partition by optimal word for a fixed start and landmark (paper Fig. 2)",
    )
    r.add_argument(
        "--fov",
        default="30",
        metavar="DEG[,DEG]",
        help="'30' = |φ| ≤ 30°; '-20,35' = -20° ≤ φ ≤ 35°",
    )
    r.add_argument("--q", type=float, default=1.0, help="backward penalty Q ≥ 1")
    r.add_argument(
        "--extent",
        type=float,
        default=3.0,
        help="half-width of the plotted square (start distances)",
    )
    r.add_argument("--resolution", type=int, default=700, help="goals per side of the grid")
    r.add_argument(
        "-o", "--output", required=True, type=Path, help="file (.png/.svg) or stem (both)"
    )
    r.set_defaults(func=run_regions)
    q = figs.add_parser(
        "q-effect",
        help="one query at Q = 1 and Q > 1, with footprints, and its backward part against Q "
        "(paper Fig. 3)",
    )
    q.add_argument("--fov", default="60", metavar="DEG[,DEG]")
    q.add_argument("--q", type=float, default=2.3, help="the second backward penalty")
    q.add_argument("--start", default="3,0,180", metavar="X,Y,THETA_DEG")
    q.add_argument("--goal", default="-1.5,2.598,-60", metavar="X,Y,THETA_DEG")
    q.add_argument("--landmark", default="0,0", metavar="X,Y")
    q.add_argument("--step-length", type=float, default=0.2, help="metres")
    q.add_argument("--step-width", type=float, default=0.19, help="metres")
    q.add_argument(
        "--sweep", default="1,4", metavar="QMIN,QMAX", help="range of Q for the lower panel"
    )
    q.add_argument(
        "-o", "--output", required=True, type=Path, help="file (.png/.svg) or stem (both)"
    )
    q.set_defaults(func=run_q_effect)
    pp = figs.add_parser(
        "paper",
        help="from a `vigil simulate` run: humanoid snapshots along the walk (paper Fig. 7), a "
        "top view with the gaze rays (Fig. 10), head-camera frames at each switch (Fig. 9, 12)",
    )
    pp.add_argument("scene", type=Path, help="the scene file the run simulated")
    pp.add_argument("run", type=Path, help="the `vigil simulate` output folder")
    pp.add_argument("-o", "--output", required=True, type=Path, help="folder for the PNGs")
    pp.set_defaults(func=run_paper)


def _fov(text: str) -> tuple[float, float]:
    from vigil.commands.synth import numbers

    values = numbers(text, "fov", (1, 2))
    lo, hi = (-abs(values[0]), abs(values[0])) if len(values) == 1 else values
    return math.radians(lo), math.radians(hi)


def _pose(text: str, name: str, n: int) -> tuple[float, ...]:
    from vigil.commands.synth import numbers

    v = numbers(text, name, (n,))
    return (v[0], v[1], math.radians(v[2])) if n == 3 else (v[0], v[1])


def run_regions(args) -> int:
    from vigil.plotting import synthesis as plots

    if args.q < 1 or not math.isfinite(args.q):
        raise UserError(f"--q: the backward penalty must be at least 1, got {args.q}")
    if args.resolution < 10 or args.extent <= 0:
        raise UserError("--resolution must be ≥ 10 and --extent positive")
    try:
        fig = plots.regions_figure(_fov(args.fov), args.q, args.extent, args.resolution)
    except ValueError as err:
        raise UserError(str(err)) from None
    for f in plots.save(fig, args.output):
        print(f)
    return 0


def run_q_effect(args) -> int:
    from vigil.commands.synth import numbers
    from vigil.plotting import synthesis as plots

    q_lo, q_hi = numbers(args.sweep, "sweep", (2,))
    if not (1 <= q_lo < q_hi and math.isfinite(q_hi)):
        raise UserError(f"--sweep: expected 1 <= QMIN < QMAX, got {args.sweep}")
    if args.q < 1 or not math.isfinite(args.q):
        raise UserError(f"--q: the backward penalty must be at least 1, got {args.q}")
    try:
        fig = plots.q_effect_figure(
            _fov(args.fov),
            args.q,
            _pose(args.start, "start", 3),
            _pose(args.goal, "goal", 3),
            _pose(args.landmark, "landmark", 2),
            args.step_length,
            args.step_width,
            (q_lo, q_hi),
        )
    except ValueError as err:
        raise UserError(str(err)) from None
    for f in plots.save(fig, args.output):
        print(f)
    return 0


def run_paper(args) -> int:
    from vigil import paper_figures, scene

    try:
        loaded = scene.read(args.scene)
    except ValueError as err:
        raise UserError(str(err)) from None
    for f in paper_figures.make(args.run, args.output, loaded):
        print(f)
    return 0
