"""``vigil camera convert``: a camera file from one format into another (ViSP XML, OpenCV
YAML, ROS camera_info YAML)."""

from __future__ import annotations

import sys


def run(args) -> int:
    from vigil import camera_files

    fmt = camera_files.format_of(args.output, args.format)
    cam = camera_files.read(args.input, args.name)
    written = camera_files.write(cam, args.output, fmt, name=args.camera_name)
    if not args.quiet:
        print(f"camera: {args.input} -> {args.output} ({written})", file=sys.stderr)
    return 0


def register(sub) -> None:
    p = sub.add_parser(
        "camera",
        help="camera files: convert between ViSP XML, OpenCV YAML and ROS camera_info YAML",
        description="Camera files in ViSP's XML, OpenCV's YAML and ROS's camera_info YAML "
        "(docs/recorded-data.md).",
    )
    actions = p.add_subparsers(dest="action", metavar="ACTION", required=True)
    c = actions.add_parser(
        "convert",
        help="convert IN into OUT",
        description="Read the camera of IN (any of the three formats) and write it to OUT in "
        "the format its extension names (.xml ViSP, .yml OpenCV, .yaml ROS) or --format.",
    )
    c.add_argument("input", metavar="IN", help="camera file to read")
    c.add_argument("output", metavar="OUT", help="camera file to write")
    c.add_argument("--format", choices=("visp", "opencv", "ros"), help="format of OUT")
    c.add_argument("--name", metavar="NAME", help="the camera of IN to read (ViSP XML)")
    c.add_argument("--camera-name", default="camera", metavar="NAME", help="name written in OUT")
    c.add_argument("--quiet", action="store_true", help="no summary")
    c.set_defaults(func=run)
