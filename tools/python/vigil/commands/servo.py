"""``vigil servo``: visual servoing, offline, on a recorded image sequence."""

from __future__ import annotations

import sys

from vigil import landmark_args
from vigil.errors import UserError
from vigil.output import write_json


def _adaptive(text: str) -> tuple[float, float, float]:
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        values = ()
    if len(values) != 3:
        raise UserError(f"--adaptive-gain {text!r}: expected three numbers L0,LINF,SLOPE0")
    return values


def _depth(text: str) -> str | float:
    if text in ("current", "desired", "mean"):
        return text
    try:
        return float(text)
    except ValueError:
        raise UserError(
            f"--depth {text!r}: expected current, desired, mean or a depth in metres"
        ) from None


def run(args) -> int:
    from vigil import recorded
    from vigil.servo_sequence import ServoOptions, draw, parse_pose, servo_sequence
    from vigil.video import VideoWriter

    tags, model = landmark_args.read(args, target=True)
    if (args.desired_pose is None) == (args.desired_image is None):
        raise UserError("give either --desired-pose X,Y,Z,RX,RY,RZ or --desired-image FILE")
    desired_pose = parse_pose(args.desired_pose) if args.desired_pose is not None else None
    options = ServoOptions(
        law=args.law,
        inverse=args.inverse,
        gain=args.gain,
        adaptive=_adaptive(args.adaptive_gain) if args.adaptive_gain else None,
        depth=_depth(args.depth),
    )
    source = recorded.open_source(args.sequence, args.camera, landmark_args.source_options(args))
    camera = source.camera
    writer = VideoWriter(args.video, fps=15.0, order="bgr") if args.video else None

    def on_frame(image, frame):
        if writer is not None:
            writer.write(draw(image, frame, camera))

    try:
        result = servo_sequence(
            args.sequence,
            args.camera,
            source=source,
            tags=tags,
            model=model,
            desired_pose=desired_pose,
            desired_image=args.desired_image,
            options=options,
            quiet=args.quiet,
            on_frame=on_frame,
        )
    except BaseException:
        if writer is not None:
            writer.abort()
        raise
    if writer is not None:
        writer.close()
    write_json(args.output, result)
    recorded.print_warnings(source, "servo")
    if not args.quiet:
        frames = result["frames"]
        norms = [f["error_norm"] for f in frames if f["error_norm"] is not None]
        msg = f"servo: {len(frames)} frames, servoed in {len(norms)}"
        if norms:
            msg += f"; ‖e‖ first {norms[0]:.4g}, last {norms[-1]:.4g}"
        print(f"{msg} -> {args.output}", file=sys.stderr)
    return 0


def register(sub) -> None:
    p = sub.add_parser(
        "servo",
        help="run the visual servo offline on a recorded image sequence",
        description="Track the landmark through SEQUENCE and, on every frame, compute the "
        "servo's features, error and camera velocity towards the desired features; write "
        "servo.json and optionally an overlay MP4 (current features green, desired red, "
        "error vectors yellow).",
    )
    landmark_args.add(p, target=True)
    p.add_argument(
        "--desired-pose",
        metavar="X,Y,Z,RX,RY,RZ",
        help="the landmark's pose in the desired camera frame (ViSP's cdMo): translation in "
        "metres, θu rotation vector in radians",
    )
    p.add_argument(
        "--desired-image",
        metavar="FILE",
        help="an image of the landmark where it should be: its pose there gives the desired "
        "features",
    )
    p.add_argument(
        "--law",
        choices=("current", "desired", "mean"),
        default="current",
        help="interaction matrix L̂: at the current features, the desired ones or their mean "
        "(default: current)",
    )
    p.add_argument(
        "--inverse",
        choices=("pinv", "transpose"),
        default="pinv",
        help="pseudo-inverse or transpose of L̂ (default: pinv)",
    )
    p.add_argument("--gain", type=float, default=0.5, metavar="λ", help="constant gain, 1/s")
    p.add_argument(
        "--adaptive-gain",
        metavar="L0,LINF,SLOPE0",
        help="ViSP's adaptive gain λ(‖L̂⁺e‖∞) instead of --gain: λ0, λ∞ and the slope λ′0",
    )
    p.add_argument(
        "--depth",
        default="current",
        metavar="current|desired|mean|Z",
        help="the depths of the current features in L̂ (default: each point's, from the pose)",
    )
    p.add_argument("-o", "--output", required=True, metavar="servo.json", help="output JSON")
    p.add_argument("--video", metavar="out.mp4", help="also write an overlay video")
    p.add_argument("--quiet", action="store_true", help="no progress bar or summary")
    p.set_defaults(func=run)
