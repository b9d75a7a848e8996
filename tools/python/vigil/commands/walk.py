"""``vigil walk``: footprints → whole-body walking motion (pattern, stack of tasks, multibody ZMP)."""

from __future__ import annotations

import argparse
import sys

from vigil.errors import UserError

HELP = """\
INPUT is {"footprints": [{"foot": "left"|"right", "x": m, "y": m, "theta": rad}, ...]} in the world
frame; the first two footprints are the initial stance. A `vigil plan` plan or a `vigil synth
--json` path works too: both carry the planner's footprints. Writes OUT/trajectory.npz, summary.json,
zmp.png, replay.mp4 and replay.png. Exit status: 0 done, 1 done but a tracking error exceeded its
tolerance (summary.json: "tracking_ok": false, with the worst misses), 2 bad input.
Example:
  vigil walk footprints.json -o out/walk
"""


def register(sub) -> None:
    p = sub.add_parser(
        "walk",
        help="turn footprints into whole-body motion (ZMP preview control + stack of tasks)",
        description="Whole-body walking of the hrp2c humanoid along a footprint list: ZMP pattern, "
        "stack-of-tasks tracking, multibody ZMP check, ZMP/CoM figure and replay video.",
        epilog=HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "input", metavar="INPUT.json", help="footprint list (or a Plan with `footprints`)"
    )
    p.add_argument("-o", "--output", required=True, metavar="DIR", help="output folder")
    p.add_argument(
        "--model", metavar="MJCF", help="robot MJCF (default: datasets/robots/hrp2c/hrp2c.xml)"
    )
    p.add_argument("--step-period", type=float, metavar="S", help="seconds per step (default 0.8)")
    p.add_argument(
        "--step-height", type=float, metavar="M", help="swing-foot apex height (default 0.05)"
    )
    p.add_argument(
        "--planar-com", action="store_true", help="track the CoM's ground projection only (2-D)"
    )
    p.add_argument("--no-video", action="store_true", help="skip the replay video and frame")
    p.add_argument(
        "--every", type=int, default=8, metavar="K", help="render every K-th sample (default 8)"
    )
    p.add_argument(
        "--size",
        default="320x240",
        choices=("320x240", "640x480"),
        help="replay size (default 320x240)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar or report")
    p.set_defaults(func=run)


def run(args) -> int:
    from vigil import walk

    if args.every < 1:
        raise UserError(f"--every: must be a positive integer, got {args.every}")
    width, height = (int(v) for v in args.size.split("x"))
    options = {}
    if args.model:
        options["mjcf"] = args.model
    summary = walk.run(
        args.input,
        args.output,
        step_period=args.step_period,
        step_height=args.step_height,
        planar_com=args.planar_com,
        video=not args.no_video,
        every=args.every,
        size=(width, height),
        quiet=args.quiet,
        **options,
    )
    m = summary["margins"]
    err = summary["max_tracking_error"]
    limits = summary["joint_limits"]
    if not args.quiet:
        print(
            f"{summary['samples']} samples ({summary['duration']:.2f} s): feet within "
            f"{1e3 * err['foot_position']:.3f} mm / {err['foot_rotation']:.2e} rad, CoM within "
            f"{1e3 * err['com']:.3f} mm; joint limits {'respected' if limits['respected'] else 'EXCEEDED'} "
            f"(min clearance {limits['min_clearance']:.4f} rad, {limits['joint']})"
        )
        print(
            f"ZMP margin to the support polygon: cart-table {1e3 * m['cart_table']['worst']:.1f} mm, "
            f"multibody {1e3 * m['multibody']['worst']:.1f} mm (t = {m['multibody']['time']:.2f} s)"
        )
        print(f"wrote {args.output}/")
    if m["multibody"]["worst"] < 0:
        print(
            f"vigil walk: the multibody ZMP leaves the support polygon by "
            f"{-1e3 * m['multibody']['worst']:.1f} mm at t = {m['multibody']['time']:.2f} s "
            f"({m['multibody']['negative_samples']} samples)",
            file=sys.stderr,
        )
    if not summary["tracking_ok"]:
        worst = summary["worst_misses"][0]
        print(
            f"vigil walk: {summary['misses']} tracking misses beyond tolerance; worst: {worst['task']} at "
            f"sample {worst['sample']} (t = {worst['time']:.3f} s): {1e3 * worst['position']:.2f} mm, "
            f"{worst['rotation']:.4f} rad",
            file=sys.stderr,
        )
        return 1
    return 0
