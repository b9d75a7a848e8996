"""``vigil world SCENE.toml -o DIR``: the MuJoCo world of a scene, written for MuJoCo's viewer."""

from __future__ import annotations

import math
import sys

from vigil.errors import UserError


def _start(text: str) -> tuple[float, float, float]:
    try:
        x, y, heading = (float(v) for v in text.split(","))
    except ValueError as err:
        raise UserError(f"--start: expected X,Y,HEADING_DEG, got {text!r}") from err
    return x, y, math.radians(heading)


def _picture(built, out: str) -> None:
    import os
    import tempfile
    from pathlib import Path

    import cv2

    out_path = Path(out)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{out_path.name}.", suffix=".png", dir=out_path.parent)
    os.close(fd)
    try:
        if not cv2.imwrite(tmp, built.outside_view()[..., ::-1]):
            raise UserError(f"{out_path}: cannot write PNG", exit_code=1)
        os.replace(tmp, out_path)
    finally:
        Path(tmp).unlink(missing_ok=True)


def run(args) -> int:
    from vigil import render

    try:
        render.select_backend()  # before MuJoCo is first imported
    except render.RenderError as err:
        raise UserError(str(err)) from err
    from vigil import scene, world

    start = _start(args.start) if args.start else None
    try:
        loaded = scene.load(args.scene)
    except ValueError as err:  # the loader's messages name the file, line and field
        raise UserError(str(err)) from err
    try:
        built = world.build(loaded, start=start, shadows=args.shadows)
    except ValueError as err:
        raise UserError(f"{args.scene}: {err}") from err
    try:
        path = built.save(args.output)
        if args.picture:
            _picture(built, args.picture)
    finally:
        built.close()
    if not args.quiet:
        names = ", ".join(
            f"{lm.name} ({lm.kind}, facing {math.degrees(lm.facing):.1f}° from "
            f"the {lm.facing_rule})"
            for lm in built.landmarks
        )
        print(
            f"world: {built.model.ngeom} geoms, landmarks: {names or 'none'}; robot at "
            f"({built.start[0]:g}, {built.start[1]:g}, {math.degrees(built.start[2]):g}°) -> "
            f"{path}\nview it: python -m mujoco.viewer --mjcf {path}",
            file=sys.stderr,
        )
    return 0


def register(sub) -> None:
    p = sub.add_parser(
        "world",
        help="build the MuJoCo world of a scene (floor, obstacles, landmarks, robot)",
        description="Compose SCENE.toml and the hrp2c robot into one MuJoCo model and write "
        "DIR/world.xml with the textures, the .cao/.pos files of the model landmarks and "
        "robot.model.json beside it (written into a temporary folder, then moved in). "
        "Exit status 2 for a scene or landmark that cannot be built; nothing is written then.",
    )
    p.add_argument("scene", metavar="SCENE.toml", help="scene file")
    p.add_argument("-o", "--output", required=True, metavar="DIR", help="output folder")
    p.add_argument(
        "--start",
        metavar="X,Y,HEADING_DEG",
        help="robot start pose (default: the scene's query start)",
    )
    p.add_argument("--shadows", action="store_true", help="cast shadows (slower to render)")
    p.add_argument(
        "--picture", metavar="PNG", help="also write an outside view with the robot at its start"
    )
    p.add_argument("--quiet", action="store_true", help="print nothing on success")
    p.set_defaults(func=run)
