"""``vigil track``: track landmarks through a recorded image sequence."""

from __future__ import annotations

import sys
from pathlib import Path

from vigil.errors import UserError
from vigil.output import write_json


def run(args) -> int:
    from vigil import overlay
    from vigil.track import load_camera, track_sequence
    from vigil.video import VideoWriter

    if (args.tags is None) == (args.model is None):
        raise UserError(
            "give either --tags FAMILY (with --tag-size) or --model FILE.cao (with --init)"
        )
    tags = None
    if args.tags is not None:
        if args.tag_size is None:
            raise UserError("--tags needs --tag-size M (side of the tag's black square, metres)")
        if not args.tag_size > 0:
            raise UserError(f"--tag-size must be positive, got {args.tag_size}")
        tags = (args.tags, args.tag_size)
    model = None
    if args.model is not None:
        if args.init is None:
            raise UserError("--model needs --init FILE.pos (initial pose)")
        settings = Path(args.tracker_settings or args.camera)
        model = (settings, Path(args.model), Path(args.init))
    writer = VideoWriter(args.video, fps=15.0, order="bgr") if args.video else None
    model_camera = None
    model_lines = None

    def on_frame(image, record):
        nonlocal model_camera, model_lines
        if writer is None:
            return
        if model is not None and model_camera is None:
            model_camera = load_camera(model[0])
            try:
                model_lines = overlay.load_model_lines(model[1])
            except (OSError, ValueError, RuntimeError) as err:
                raise UserError(str(err)) from err
        frame = overlay.draw_frame(image, record, camera, args.tag_size, model_camera, model_lines)
        writer.write(frame)

    camera = load_camera(args.camera)
    try:
        result = track_sequence(
            args.sequence,
            args.camera,
            tags=tags,
            model=model,
            quiet=args.quiet,
            on_frame=on_frame,
            reinit=not args.no_reinit,
        )
    except BaseException:
        if writer is not None:
            writer.abort()
        raise
    if writer is not None:
        writer.close()
    write_json(args.output, result)
    if not args.quiet:
        frames = result["frames"]
        n_det = sum(len(f["detections"]) for f in frames)
        lost = sum(1 for f in frames if f["model"] is not None and f["model"]["lost"])
        msg = f"track: {len(frames)} frames, {n_det} tag detections"
        if model is not None:
            msg += f", model lost in {lost} frames"
        print(f"{msg} -> {args.output}", file=sys.stderr)
    return 0


def register(sub) -> None:
    p = sub.add_parser(
        "track",
        help="track AprilTags or a CAD model through an image sequence",
        description="Track landmarks through SEQUENCE (a folder of images, a pattern such as "
        "'dir/image%%04d.pgm', or a glob) and write track.json; optionally an overlay MP4.",
    )
    p.add_argument("sequence", metavar="SEQUENCE", help="folder, %%0Nd pattern or glob of images")
    p.add_argument(
        "--camera", required=True, metavar="FILE", help="camera: ViSP XML or OpenCV YAML"
    )
    p.add_argument("--tags", metavar="FAMILY", help="AprilTag family to track, e.g. tag36h11")
    p.add_argument("--tag-size", type=float, metavar="M", help="side of the tag's black square, m")
    p.add_argument("--model", metavar="FILE.cao", help="CAD model to track with ViSP")
    p.add_argument("--init", metavar="FILE.pos", help="initial pose of the model (ViSP .pos)")
    p.add_argument(
        "--tracker-settings",
        metavar="FILE.xml",
        help="ViSP tracker settings for --model (default: the --camera file)",
    )
    p.add_argument(
        "--no-reinit",
        action="store_true",
        help="do not re-initialise a lost model at its last good pose",
    )
    p.add_argument("-o", "--output", required=True, metavar="track.json", help="output JSON")
    p.add_argument("--video", metavar="out.mp4", help="also write an overlay video")
    p.add_argument("--quiet", action="store_true", help="no progress bar or summary")
    p.set_defaults(func=run)
