"""Robot models for vigil's whole-body stage: MuJoCo's compiled model exported to JSON.

The Rust crate ``vigil-wholebody`` does not parse MJCF: it reads the JSON written here from
MuJoCo's *compiled* model (``mjModel``), so that body frames, inertias (after
``inertiafromgeom``), joint addresses and limits are exactly MuJoCo's. Regenerate the committed
file without make::

    .venv/bin/python -m vigil.robot export datasets/robots/hrp2c/hrp2c.xml

and render a picture of the model in its home pose::

    .venv/bin/python -m vigil.robot render datasets/robots/hrp2c/hrp2c.xml -o docs/img/hrp2c.png
    .venv/bin/python -m vigil.robot render datasets/robots/hrp2c/hrp2c.xml \
        --camera head_camera -o docs/img/hrp2c_head_camera.png

Conventions in the JSON (``format`` = ``vigil.robot-model``, ``version`` = 1): SI units and
radians; positions and quaternions of bodies, sites and cameras are in the parent body's frame;
quaternions are (w, x, y, z) like MuJoCo's; joint axes and anchors are in the joint's body
frame; ``qpos``/``qvel`` addresses are MuJoCo's (a free joint takes 7 ``qpos`` entries, position
then quaternion w, x, y, z, and 6 ``qvel`` entries, linear velocity in the world frame then
angular velocity in the body frame).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

FORMAT = "vigil.robot-model"
VERSION = 1

_JOINT_TYPES = {0: "free", 1: "ball", 2: "slide", 3: "hinge"}


def _name(model, obj, index: int) -> str:
    import mujoco

    return mujoco.mj_id2name(model, obj, index) or ""


def _floats(values) -> list[float]:
    return [float(v) for v in values]


def _root_body(model) -> int:
    """The robot's root body: named by the MJCF text ``root_body`` when present, otherwise the
    first child of the world that carries a free joint."""
    import mujoco

    text_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TEXT, "root_body")
    if text_id >= 0:
        start = model.text_adr[text_id]
        name = bytes(model.text_data[start : start + model.text_size[text_id] - 1]).decode()
        body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
        if body < 0:
            raise ValueError(f"custom text root_body names body {name!r}, which does not exist")
        return body
    for body in range(1, model.nbody):
        free = model.body_jntnum[body] > 0 and model.jnt_type[model.body_jntadr[body]] == 0
        if model.body_parentid[body] == 0 and free:
            return body
    raise ValueError("no root body: no custom text root_body and no free joint under the world")


def _numeric(model, name: str) -> list[float] | None:
    import mujoco

    index = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, name)
    if index < 0:
        return None
    start = model.numeric_adr[index]
    return _floats(model.numeric_data[start : start + model.numeric_size[index]])


def export(mjcf_path: str | Path) -> dict:
    """The compiled MuJoCo model of ``mjcf_path`` as a JSON-ready dict (see the module doc)."""
    import mujoco

    path = Path(mjcf_path)
    model = mujoco.MjModel.from_xml_path(str(path))
    return export_model(model, source=path.name)


def export_model(model, *, source: str, name: str | None = None, root: int | None = None) -> dict:
    """A compiled ``MjModel`` as the JSON-ready dict of :func:`export`. In a world that holds
    more than the robot (``vigil.world``), ``root`` is the robot's root body: only the world
    body, the robot's subtree and the sites and cameras on it are exported (bodies renumbered
    in order), and every joint must belong to the robot. ``name`` replaces the model's
    name."""
    import mujoco

    obj = mujoco.mjtObj
    root = _root_body(model) if root is None else root
    keep = [0] + [b for b in range(1, model.nbody) if model.body_rootid[b] == root]
    new_index = {b: k for k, b in enumerate(keep)}
    for j in range(model.njnt):
        if int(model.jnt_bodyid[j]) not in new_index:
            raise ValueError(
                f"joint {_name(model, obj.mjOBJ_JOINT, j)!r} is not on the robot rooted at body "
                f"{_name(model, obj.mjOBJ_BODY, root)!r}: the export holds the robot's joints only"
            )
    bodies = [
        {
            "name": _name(model, obj.mjOBJ_BODY, b),
            "parent": new_index[int(model.body_parentid[b])] if b > 0 else None,
            "pos": _floats(model.body_pos[b]),
            "quat": _floats(model.body_quat[b]),
            "mass": float(model.body_mass[b]),
            "inertia": {
                "com": _floats(model.body_ipos[b]),
                "quat": _floats(model.body_iquat[b]),
                "diagonal": _floats(model.body_inertia[b]),
            },
        }
        for b in keep
    ]
    joints = []
    for j in range(model.njnt):
        kind = _JOINT_TYPES[int(model.jnt_type[j])]
        limited = bool(model.jnt_limited[j])
        joints.append(
            {
                "name": _name(model, obj.mjOBJ_JOINT, j),
                "type": kind,
                "body": new_index[int(model.jnt_bodyid[j])],
                "pos": _floats(model.jnt_pos[j]),
                "axis": _floats(model.jnt_axis[j]),
                "range": _floats(model.jnt_range[j]) if limited else None,
                "qposadr": int(model.jnt_qposadr[j]),
                "dofadr": int(model.jnt_dofadr[j]),
            }
        )
    sites = [
        {
            "name": _name(model, obj.mjOBJ_SITE, s),
            "body": new_index[int(model.site_bodyid[s])],
            "pos": _floats(model.site_pos[s]),
            "quat": _floats(model.site_quat[s]),
        }
        for s in range(model.nsite)
        if int(model.site_bodyid[s]) in new_index and model.site_bodyid[s] != 0
    ]
    cameras = []
    for c in range(model.ncam):
        if int(model.cam_bodyid[c]) not in new_index or model.cam_bodyid[c] == 0:
            continue
        camera = _name(model, obj.mjOBJ_CAMERA, c)
        if int(model.cam_mode[c]) != int(mujoco.mjtCamLight.mjCAMLIGHT_FIXED):
            raise ValueError(f"{source}: camera {camera!r}: only fixed cameras are supported")
        cameras.append(
            {
                "name": camera,
                "body": new_index[int(model.cam_bodyid[c])],
                "pos": _floats(model.cam_pos[c]),
                "quat": _floats(model.cam_quat[c]),
                "fovy_deg": float(model.cam_fovy[c]),
                "resolution": [int(v) for v in model.cam_resolution[c]],
            }
        )
    actuators = [
        {
            "name": _name(model, obj.mjOBJ_ACTUATOR, a),
            "joint": int(model.actuator_trnid[a][0]),
            "kp": float(model.actuator_gainprm[a][0]),
            "ctrlrange": _floats(model.actuator_ctrlrange[a]),
        }
        for a in range(model.nu)
    ]
    keyframes = {
        _name(model, obj.mjOBJ_KEY, k) or f"key{k}": _floats(model.key_qpos[k])
        for k in range(model.nkey)
    }
    if name is None:
        name = model.names[: model.names.index(b"\0")].decode() if model.names else ""
    return {
        "format": FORMAT,
        "version": VERSION,
        "source": source,
        "mujoco_version": mujoco.__version__,
        "name": name,
        "root_body": new_index[root],
        "sole": _numeric(model, "sole_size"),
        "nq": int(model.nq),
        "nv": int(model.nv),
        "qpos0": _floats(model.qpos0),
        "bodies": bodies,
        "joints": joints,
        "sites": sites,
        "cameras": cameras,
        "actuators": actuators,
        "keyframes": keyframes,
    }


def to_json(model: dict) -> str:
    """``model`` as the text committed next to the MJCF: one line per key, and per body, joint,
    site, camera, actuator and keyframe (floats round-trip exactly)."""
    lines = []
    for key, value in model.items():
        if isinstance(value, list) and value and isinstance(value[0], dict):
            items = ",\n".join(f"  {json.dumps(item)}" for item in value)
            lines.append(f"{json.dumps(key)}: [\n{items}\n ]")
        elif isinstance(value, dict) and value:
            items = ",\n".join(f"  {json.dumps(k)}: {json.dumps(v)}" for k, v in value.items())
            lines.append(f"{json.dumps(key)}: {{\n{items}\n }}")
        else:
            lines.append(f"{json.dumps(key)}: {json.dumps(value)}")
    return "{\n " + ",\n ".join(lines) + "\n}\n"


def json_path(mjcf_path: str | Path) -> Path:
    """Where the exported JSON of ``mjcf_path`` lives: ``NAME.model.json`` beside it."""
    path = Path(mjcf_path)
    return path.with_name(path.stem + ".model.json")


def render(
    mjcf_path: str | Path,
    out: str | Path,
    width: int = 640,
    height: int = 480,
    camera_name: str | None = None,
) -> Path:
    """Renders the model in its first keyframe as PNG: from a free camera looking at the root
    body, or from the model's camera ``camera_name`` at its own resolution. The robot stands
    on the floor of an empty :mod:`vigil.world` at the origin (its MJCF holds no floor or
    light)."""
    from vigil.render import Renderer, select_backend

    select_backend()  # before MuJoCo is first imported
    import matplotlib.image
    import mujoco

    from vigil import world

    stage = world.build(None, robot=mjcf_path, start=(0.0, 0.0, 0.0), observer=False)
    model = stage.model
    stage.close()

    with Renderer(model) as renderer:
        if model.nkey:
            mujoco.mj_resetDataKeyframe(model, renderer.data, 0)
        renderer.set_configuration(renderer.data.qpos)
        if camera_name is None:
            pixels = renderer.view(
                lookat=renderer.data.xpos[_root_body(model)] + [0.0, 0.0, 0.1],
                distance=2.6,
                azimuth=150.0,
                elevation=-12.0,
                size=(width, height),
            )
        else:
            pixels = renderer.camera(camera_name).image
    out = Path(out)
    matplotlib.image.imsave(out, pixels)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m vigil.robot", description=__doc__.split("\n")[0]
    )
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("export", help="write NAME.model.json beside the MJCF (or -o PATH)")
    p.add_argument("mjcf")
    p.add_argument("-o", "--output")
    p = sub.add_parser("render", help="render the home pose as a PNG")
    p.add_argument("mjcf")
    p.add_argument("-o", "--output", required=True)
    p.add_argument("--camera", help="render from this model camera instead of from outside")
    args = parser.parse_args(argv)
    if args.command == "export":
        out = Path(args.output) if args.output else json_path(args.mjcf)
        out.write_text(to_json(export(args.mjcf)))
    else:
        out = render(args.mjcf, args.output, camera_name=args.camera)
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
