"""``vigil plan SCENE.toml -o plan.json``: a path among obstacles that keeps a landmark in view,
with its gaze schedule and footprints (paper §4.3–4.4)."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from vigil.commands.synth import numbers
from vigil.errors import UserError

HELP = """\
Poses are X,Y,DEG (metres, metres, degrees); negative values are written as they are.
Exit status: 0 with a path, 1 when there is none (plan.json is written with its reason),
2 on bad input (nothing is written).
Examples:
  vigil plan datasets/scenes/two_landmarks.toml -o out/plan.json --png out/plan.png
  vigil plan datasets/scenes/obstacles.toml -o plan.json --start 7.5,0.6,120 --goal 1,2,60 --seed 3
"""


def register(sub) -> None:
    p = sub.add_parser(
        "plan",
        help="plan a path among obstacles keeping a landmark in view, with gaze schedule and footprints",
        description="Plans from the scene's [query] (or --start/--goal) a collision-free path "
        "that keeps at least one landmark in the field of view, in range and unoccluded, and "
        "writes plan.json (segments, samples, gaze schedule, footprints, statistics).",
        epilog=HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("scene", metavar="SCENE.toml", help="scene file")
    p.add_argument(
        "-o", "--output", required=True, metavar="PLAN.json", help="where to write the plan"
    )
    p.add_argument("--png", metavar="FILE", help="also draw the plan (Fig. 6 style) as PNG")
    p.add_argument("--svg", metavar="FILE", help="also draw the plan as SVG")
    p.add_argument("--start", metavar="X,Y,DEG", help="start pose (default: the scene's query)")
    p.add_argument("--goal", metavar="X,Y,DEG", help="goal pose (default: the scene's query)")
    p.add_argument("--seed", type=int, metavar="N", help="shortcut seed (default: the scene's)")
    p.add_argument(
        "--time-limit", type=float, default=None, metavar="S", help="query time limit in seconds"
    )
    p.set_defaults(func=run)


def _pose(text: str | None, name: str):
    if text is None:
        return None
    x, y, deg = numbers(text, name, (3,))
    return (x, y, math.radians(deg))


def run(args) -> int:
    from vigil.output import write_json
    from vigil.planner import Planner

    start, goal = _pose(args.start, "start"), _pose(args.goal, "goal")
    if args.seed is not None and args.seed < 0:
        raise UserError(f"--seed: must be a non-negative integer, got {args.seed}")
    for opt in ("png", "svg"):
        path = getattr(args, opt)
        if path is not None and Path(path).suffix != f".{opt}":
            raise UserError(f"--{opt}: the file name must end in .{opt}, got {path}")
    try:
        planner = Planner(args.scene)
    except ValueError as err:
        raise UserError(str(err)) from None
    if planner.query() is None and (start is None or goal is None):
        raise UserError(f"{args.scene}: the scene has no [query]; give --start and --goal")
    query = planner.query()
    start = start if start is not None else query[0]
    goal = goal if goal is not None else query[1]
    try:
        plan = planner.plan(start, goal, seed=args.seed, time_limit=args.time_limit)
    except ValueError as err:
        raise UserError(f"{args.scene}: {err}") from None
    doc = plan.to_json()
    figures = [Path(p) for p in (args.png, args.svg) if p is not None]
    if figures:
        from vigil.plotting.plan import plan_figure
        from vigil.plotting.synthesis import save

        title = f"{Path(args.scene).name}: " + (
            f"cost {plan.cost:.2f} m, {plan.backward_fraction * 100:.0f} % backward, "
            f"{len(plan.switches())} switch(es)"
            if plan.ok
            else "no path"
        )
        for target in figures:
            fig = plan_figure(planner.scene, planner.geometry(), doc, start, goal, title)
            save(fig, target)
    write_json(args.output, doc)
    if plan.ok:
        print(
            f"plan: cost {plan.cost:.3f} m, length {plan.length:.3f} m, "
            f"backward {plan.backward_fraction * 100:.1f} %, {len(plan.segments)} segments, "
            f"{len(plan.switches())} switches, {len(plan.footprints)} footprints, "
            f"query {doc['stats']['time_ms']['query']:.1f} ms -> {args.output}"
        )
        return 0
    print(f"plan: no path ({plan.reason}) -> {args.output}", file=sys.stderr)
    return 1
