"""The landmark options ``vigil track`` and ``vigil servo`` share: a tag family and size (and,
for the servo, the target tag) or a CAD model with its initial pose, read and checked once."""

from __future__ import annotations

from pathlib import Path

from vigil.errors import UserError


def add(p, target: bool = False) -> None:
    """Adds SEQUENCE, --camera, the bag options (--topic, --camera-info-topic, --stamp,
    --start, --end), --tags, --tag-size, (--target), --model, --init and --tracker-settings to
    parser ``p``."""
    p.add_argument(
        "sequence",
        metavar="SEQUENCE",
        help="folder, %%0Nd pattern or glob of images; a ROS bag (.bag, rosbag2 directory, "
        ".mcap); or a video (.mp4, .mkv, .avi)",
    )
    p.add_argument(
        "--camera",
        metavar="FILE",
        help="camera: ViSP XML, OpenCV YAML or ROS camera_info YAML (for a bag, default: its "
        "CameraInfo topic)",
    )
    p.add_argument("--topic", metavar="T", help="a bag's image topic (default: its only one)")
    p.add_argument(
        "--camera-info-topic",
        metavar="T",
        help="a bag's CameraInfo topic (default: camera_info beside the image topic)",
    )
    p.add_argument(
        "--stamp",
        choices=("header", "bag"),
        default="header",
        help="a bag's frame times: the messages' header stamps (default) or the bag's",
    )
    p.add_argument(
        "--start", type=float, metavar="S", help="bags and videos: from S s after the first frame"
    )
    p.add_argument(
        "--end", type=float, metavar="S", help="bags and videos: up to S s after the first frame"
    )
    p.add_argument("--tags", metavar="FAMILY", help="AprilTag family, e.g. tag36h11")
    p.add_argument("--tag-size", type=float, metavar="M", help="side of the tag's black square, m")
    if target:
        p.add_argument("--target", type=int, metavar="ID", help="id of the tag to servo on")
    p.add_argument("--model", metavar="FILE.cao", help="CAD model to track with ViSP")
    p.add_argument("--init", metavar="FILE.pos", help="initial pose of the model (ViSP .pos)")
    p.add_argument(
        "--tracker-settings",
        metavar="FILE.xml",
        help="ViSP tracker settings for --model (default: the --camera file)",
    )


def read(args, target: bool = False):
    """``(tags, model)`` from parsed ``args``: tags = (family, size[, target id]) or None,
    model = (settings, .cao, .pos) or None; exactly one is given. UserError otherwise."""
    tag_needs = "--tag-size and --target" if target else "--tag-size"
    if (args.tags is None) == (args.model is None):
        raise UserError(
            f"give either --tags FAMILY (with {tag_needs}) or --model FILE.cao (with --init)"
        )
    if args.tags is not None:
        if args.tag_size is None:
            raise UserError("--tags needs --tag-size M (side of the tag's black square, metres)")
        if target and args.target is None:
            raise UserError("--tags needs --target ID (the tag to servo on)")
        if not args.tag_size > 0:
            raise UserError(f"--tag-size must be positive, got {args.tag_size}")
        tags = (args.tags, args.tag_size) + ((args.target,) if target else ())
        return tags, None
    if args.init is None:
        raise UserError("--model needs --init FILE.pos (initial pose)")
    settings = args.tracker_settings
    if settings is None:
        if args.camera is None or Path(args.camera).suffix.lower() != ".xml":
            raise UserError(
                "--model needs ViSP tracker settings: --tracker-settings FILE.xml (or a ViSP "
                "XML --camera)"
            )
        settings = args.camera
    return None, (Path(settings), Path(args.model), Path(args.init))


def source_options(args):
    """The :class:`vigil.recorded.Options` of parsed ``args``."""
    from vigil.recorded import Options

    return Options(
        topic=args.topic,
        camera_info_topic=args.camera_info_topic,
        stamp=args.stamp,
        start=args.start,
        end=args.end,
    )
