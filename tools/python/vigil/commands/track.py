"""``vigil track``: track landmarks through a recorded image sequence."""

from __future__ import annotations

import sys

from vigil import landmark_args
from vigil.errors import UserError
from vigil.output import write_json


def run(args) -> int:
    from vigil import overlay, recorded
    from vigil.track import load_camera, track_sequence
    from vigil.video import VideoWriter

    tags, model = landmark_args.read(args)
    source = recorded.open_source(args.sequence, args.camera, landmark_args.source_options(args))
    camera = source.camera
    writer = VideoWriter(args.video, fps=15.0, order="bgr") if args.video else None
    model_camera = None
    model_lines = None

    def on_frame(image, record):
        nonlocal model_camera, model_lines
        if writer is None:
            return
        if model is not None and model_camera is None:
            # from a bag or a video the model tracker sees undistorted frames with the
            # source's intrinsics
            model_camera = (
                load_camera(model[0]) if source.kind == "folder" else camera.undistorted()
            )
            try:
                model_lines = overlay.load_model_lines(model[1])
            except (OSError, ValueError, RuntimeError) as err:
                raise UserError(str(err)) from err
        frame = overlay.draw_frame(image, record, camera, args.tag_size, model_camera, model_lines)
        writer.write(frame)

    try:
        result = track_sequence(
            args.sequence,
            args.camera,
            source=source,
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
    recorded.print_warnings(source, "track")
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
        "'dir/image%%04d.pgm', a glob, a ROS bag or a video) and write track.json; optionally "
        "an overlay MP4.",
    )
    landmark_args.add(p)
    p.add_argument(
        "--no-reinit",
        action="store_true",
        help="do not re-initialise a lost model at its last good pose",
    )
    p.add_argument("-o", "--output", required=True, metavar="track.json", help="output JSON")
    p.add_argument("--video", metavar="out.mp4", help="also write an overlay video")
    p.add_argument("--quiet", action="store_true", help="no progress bar or summary")
    p.set_defaults(func=run)
