"""The robot's body against the planner's reduced model: a disc of radius ``robot.radius``
centred on the plan's path (``docs/planner.md``), of which only the soles collide in MuJoCo.

Measured here, from the simulated world's geoms:

- **body clearance**: the smallest signed distance between any robot geom and any obstacle
  geom, MuJoCo's own (``mujoco.mj_geomDistance``; negative = penetration). The obstacle geoms
  have ``contype = 0``, so contacts would never report them. A lower bound per pair (the robot
  geom's bounding sphere against the obstacle's bounding box) orders the pairs, and the exact
  query runs only on the pairs whose bound is below the best distance found so far: the minimum
  is exact, and a tick usually costs one or two queries.
- **walking extent**: the largest horizontal distance from the reduced model's centre to any
  point of any robot geom, exact for boxes, spheres and capsules (the farthest point of a convex
  primitive is on a vertex or an end cap) and an upper bound within 0.5 mm for cylinders (their
  rims replaced by circumscribed 32-gons).
- **head camera**: the camera's horizontal offset from the same centre and its height.

The centre is the point of the plan's path nearest the pelvis (the whole path, as a
polyline). The planner keeps every path point at least ``robot.radius`` from the obstacles, so
a body point within the radius of *some* path point is clear of them: the distance to the
nearest path point bounds the body's distance to the path from above, and the extent is
measured the safe way round. The head camera's offset is its distance to the nearest point of
the part of the path that the current guiding landmark guides: the planner promises that
landmark seen from every camera position within ``robot.camera_offset`` of those points.

``python -m vigil.clearance measure SCENE… -o FILE`` runs ``vigil simulate`` on each scene and
writes the largest values as the robot's body properties (``datasets/robots/hrp2c/
hrp2c.body.json``); ``vigil simulate`` refuses a scene whose ``robot.radius`` is below the
walking extent recorded there.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

BODY_FORMAT = "vigil.robot-body"
_CYLINDER_SIDES = 32


def body_file(mjcf: str | Path) -> Path:
    """Where the body properties of the robot ``mjcf`` live: ``NAME.body.json`` beside it."""
    mjcf = Path(mjcf)
    return mjcf.with_name(mjcf.stem + ".body.json")


def read_body(mjcf: str | Path) -> dict[str, Any] | None:
    """The robot's recorded body properties (:func:`body_file`), or None when it has none."""
    path = body_file(mjcf)
    if not path.is_file():
        return None
    doc = json.loads(path.read_text())
    numbers = ("walking_extent_m", "standing_extent_m")
    if doc.get("format") != BODY_FORMAT or not all(isinstance(doc.get(k), float) for k in numbers):
        raise ValueError(f"{path}: not a {BODY_FORMAT} file with {' and '.join(numbers)}")
    return doc


def robot_geoms(model, root: int) -> list[int]:
    """The geoms of the robot rooted at body ``root``."""
    return [g for g in range(model.ngeom) if model.body_rootid[model.geom_bodyid[g]] == root]


def closest_approach(model, data, robot: list[int], obstacles: list[int]):
    """(distance, robot geom, obstacle geom) of the closest robot–obstacle pair at ``data``'s
    kinematics (``mj_kinematics`` done): MuJoCo's signed distance, negative when they overlap.
    None without a pair.

    Each pair's lower bound is the distance from the robot geom's centre to the obstacle's
    bounding box (``geom_aabb``, in the obstacle's frame) less the robot geom's bounding
    radius; the exact query runs on the pairs in the order of their bounds until the next
    bound is no smaller than the best distance found."""
    import mujoco

    if not robot or not obstacles:
        return None
    r, o = np.asarray(robot), np.asarray(obstacles)
    rot = data.geom_xmat[o].reshape(-1, 3, 3)
    local = np.einsum("oji,roj->roi", rot, data.geom_xpos[r][:, None, :] - data.geom_xpos[o])
    box = model.geom_aabb[o]
    outside = np.maximum(np.abs(local - box[:, :3]) - box[:, 3:], 0.0)
    bound = np.linalg.norm(outside, axis=2) - model.geom_rbound[r][:, None]
    order = np.argsort(bound, axis=None)
    best = (math.inf, -1, -1)
    for flat in order:
        i, j = divmod(int(flat), len(o))
        if bound[i, j] >= best[0]:
            break
        # distmax beyond the pair's centre distance: the query returns the true distance
        reach = float(np.linalg.norm(data.geom_xpos[r[i]] - data.geom_xpos[o[j]]))
        dist = mujoco.mj_geomDistance(model, data, int(r[i]), int(o[j]), reach + 1.0, None)
        if dist < best[0]:
            best = (float(dist), int(r[i]), int(o[j]))
    return best


class Extent:
    """The horizontal reach of a set of geoms from a vertical axis: each geom as the points
    whose farthest one bounds it (box corners, capsule and sphere centres padded by the
    radius, cylinder rims as circumscribed polygons)."""

    def __init__(self, model, geoms: list[int]):
        import mujoco

        t = mujoco.mjtGeom
        local, owner, pad = [], [], []
        for g in geoms:
            kind, size = int(model.geom_type[g]), model.geom_size[g]
            if kind == t.mjGEOM_BOX:
                pts = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
                pts = pts * size[:3]
                rad = 0.0
            elif kind == t.mjGEOM_SPHERE:
                pts, rad = np.zeros((1, 3)), float(size[0])
            elif kind == t.mjGEOM_CAPSULE:
                pts, rad = np.array([[0, 0, -size[1]], [0, 0, size[1]]]), float(size[0])
            elif kind == t.mjGEOM_CYLINDER:
                a = np.linspace(0.0, 2 * math.pi, _CYLINDER_SIDES, endpoint=False)
                ring = size[0] / math.cos(math.pi / _CYLINDER_SIDES)
                circle = np.c_[ring * np.cos(a), ring * np.sin(a)]
                pts = np.vstack([np.c_[circle, np.full(len(a), z)] for z in (-size[1], size[1])])
                rad = 0.0
            else:
                name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom {g}"
                raise ValueError(f"{name}: geom type {kind} not supported by the extent")
            local.append(pts)
            owner += [g] * len(pts)
            pad += [rad] * len(pts)
        self.local = np.vstack(local)
        self.owner = np.asarray(owner)
        self.pad = np.asarray(pad)

    def at(self, data, *centres) -> list[tuple[float, int]]:
        """Per centre (x, y): the largest horizontal distance from the vertical through it to
        the geoms, and the geom that reaches it."""
        world = np.einsum("pij,pj->pi", data.geom_xmat[self.owner].reshape(-1, 3, 3), self.local)
        world += data.geom_xpos[self.owner]
        out = []
        for c in centres:
            reach = np.hypot(world[:, 0] - c[0], world[:, 1] - c[1]) + self.pad
            k = int(np.argmax(reach))
            out.append((float(reach[k]), int(self.owner[k])))
        return out


class Polyline:
    """The path ``xy`` (N, 2) as a polyline, its segments computed once; with ``keep`` (N,
    booleans), only the segments both of whose samples are kept (a lone kept sample counts as
    a point). :meth:`point` is the closest point to ``p``."""

    def __init__(self, xy: np.ndarray, keep: np.ndarray | None = None):
        a, b = xy[:-1], xy[1:]
        if keep is not None:
            both = keep[:-1] & keep[1:]
            a, b = a[both], b[both]
            if len(a) == 0:
                a = b = xy[keep]
        self.a, self.d = a, b - a
        n2 = np.einsum("ij,ij->i", self.d, self.d)
        self.n2 = np.where(n2 > 0.0, n2, 1.0)

    def point(self, p: np.ndarray) -> np.ndarray:
        a, d = self.a, self.d
        u = np.einsum("ij,ij->i", p - a, d) / self.n2
        c = a + np.clip(u, 0.0, 1.0)[:, None] * d
        return c[int(np.argmin(np.einsum("ij,ij->i", c - p, c - p)))]


def path_point(xy: np.ndarray, p: np.ndarray, keep: np.ndarray | None = None) -> np.ndarray:
    """The closest point to ``p`` of the path ``xy`` (N, 2) as a polyline; with ``keep`` (N,
    booleans), of the segments both of whose samples are kept (a lone kept sample counts as a
    point): :class:`Polyline`'s."""
    return Polyline(xy, keep).point(p)


@dataclass
class _Extreme:
    value: float
    t: float | None = None
    geom: str | None = None
    other: str | None = None


class BodyMonitor:
    """Per control tick, at a configuration q: the body's clearance to the obstacles, its
    walking extent and the head camera's offset and height about the plan's path point (see
    the module doc). Keeps the extremes and a per-tick series for the plots."""

    def __init__(self, world, camera: str, radius: float, path_xy, path_landmark):
        import mujoco

        self.path_xy = np.asarray(path_xy, float)
        """The plan's samples (N, 2) and the landmark guiding each (N,)."""
        self.path_landmark = np.asarray(path_landmark, int)
        self.radius = radius
        """The scene's ``robot.radius`` (for the plots)."""
        self.mj = mujoco
        self.model = world.model
        self.data = mujoco.MjData(world.model)
        root = world.root_body()
        self.robot = robot_geoms(world.model, root)
        self.obstacles = [world.model.geom(n).id for names in world.obstacles for n in names]
        self.extent = Extent(world.model, self.robot)
        self.camera = world.model.camera(camera).id
        self.t: list[float] = []
        self.clearance: list[float] = []
        self.reach: list[float] = []
        self.min_clearance = _Extreme(math.inf)
        self.max_extent = _Extreme(-math.inf)
        self.max_camera = _Extreme(-math.inf)
        self.camera_z = [math.inf, -math.inf]
        self._path = Polyline(self.path_xy)
        self._per_landmark: dict[int, Polyline] = {}
        """The path's segments, and those guided by each landmark, computed once."""

    @staticmethod
    def _geom_name(model, g: int) -> str:
        """The geom's name, or its body's name and its index."""
        import mujoco

        return mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or (
            f"{mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, model.geom_bodyid[g])}/geom{g}"
        )

    def _name(self, g: int) -> str:
        return self._geom_name(self.model, g)

    def update(self, t: float, q: np.ndarray, guiding: int) -> None:
        """At time ``t`` and configuration ``q``, with landmark ``guiding`` guiding."""
        mj, data = self.mj, self.data
        data.qpos[:] = q
        mj.mj_kinematics(self.model, data)
        self.t.append(t)
        near = closest_approach(self.model, data, self.robot, self.obstacles)
        if near is not None:
            self.clearance.append(near[0])
            if near[0] < self.min_clearance.value:
                self.min_clearance = _Extreme(near[0], t, near[1], near[2])
        centre_xy = self._path.point(np.asarray(q[:2], float))
        [(reach, g)] = self.extent.at(data, centre_xy)
        self.reach.append(reach)
        if reach > self.max_extent.value:
            self.max_extent = _Extreme(reach, t, g)
        mj.mj_camlight(self.model, data)
        cam = data.cam_xpos[self.camera]
        path = self._per_landmark.get(guiding)
        if path is None:
            path = self._per_landmark[guiding] = Polyline(
                self.path_xy, self.path_landmark == guiding
            )
        seen = path.point(cam[:2])
        offset = float(np.hypot(cam[0] - seen[0], cam[1] - seen[1]))
        if offset > self.max_camera.value:
            self.max_camera = _Extreme(offset, t)
        self.camera_z = [min(self.camera_z[0], float(cam[2])), max(self.camera_z[1], float(cam[2]))]

    def summary(self) -> dict[str, Any]:
        """``body_clearance``, ``walking_extent`` and ``head_camera`` for ``metrics.json``."""
        c, e = self.min_clearance, self.max_extent
        clearance = None
        if c.geom is not None:
            clearance = {
                "min_m": c.value,
                "t": c.t,
                "geom": self._name(c.geom),
                "obstacle": self._name(c.other),
            }
        return {
            "body_clearance": clearance,
            "walking_extent": {
                "max_m": e.value,
                "t": e.t,
                "geom": self._name(e.geom),
                "radius_m": self.radius,
            },
            "head_camera": {
                "offset_max_m": self.max_camera.value,
                "t": self.max_camera.t,
                "height_m": list(self.camera_z),
            },
        }


_ARM_LINKS = ("shoulder_roll_link", "upper_arm", "forearm", "wrist_yaw_link", "wrist_pitch_link")


def arm_self_clearance(model, root: int, q: np.ndarray) -> dict[str, Any]:
    """The smallest MuJoCo distance between an arm geom (shoulder roll link to hand) and a robot
    geom of the torso, the head or the legs (the shoulder's own sphere, which the arm turns in,
    left out) over the configurations ``q`` (N, nq): the arms clear of the body."""
    import mujoco

    def body(g):
        return mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, model.geom_bodyid[g]) or ""

    geoms = robot_geoms(model, root)
    arms = [g for g in geoms if body(g).endswith(_ARM_LINKS) or body(g).endswith("_hand")]
    rest = [g for g in geoms if g not in arms and not body(g).endswith("shoulder_pitch_link")]
    if not arms:
        raise ValueError("no arm geoms (bodies named *_upper_arm, *_forearm, *_hand, …)")
    data = mujoco.MjData(model)
    best = (1.0, -1, -1, -1)  # the arms stay within 1 m of the body
    for k, qk in enumerate(q):
        data.qpos[:] = qk
        mujoco.mj_kinematics(model, data)
        for a in arms:
            for b in rest:
                d = mujoco.mj_geomDistance(model, data, a, b, best[0], None)
                if d < best[0]:
                    best = (float(d), a, b, k)
    name = BodyMonitor._geom_name
    return {
        "min_m": best[0],
        "arm": name(model, best[1]),
        "body": name(model, best[2]),
        "sample": best[3],
    }


# --- the robot's body properties -----------------------------------------------------------


def gaze_yaw_reach(model, camera: str) -> tuple[float, float, list[str]]:
    """How far the joints between the robot's root and ``camera`` can turn it about the
    vertical: the sums of the lower and of the upper limits (radians) of the limited hinge
    joints on that chain whose axis is vertical at the model's reference pose, and their names.
    A joint without limits counts as a full turn either way."""
    import mujoco

    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    lo = hi = 0.0
    names = []
    body = int(model.cam_bodyid[model.camera(camera).id])
    while body > 0:
        for j in range(model.body_jntadr[body], model.body_jntadr[body] + model.body_jntnum[body]):
            if model.jnt_type[j] != mujoco.mjtJoint.mjJNT_HINGE:
                continue
            axis = data.xaxis[j]
            if abs(axis[2]) < 1.0 - 1e-6:  # not a yaw joint
                continue
            sign = 1.0 if axis[2] > 0 else -1.0
            if model.jnt_limited[j]:
                a, b = (sign * float(v) for v in model.jnt_range[j])
                lo, hi = lo + min(a, b), hi + max(a, b)
            else:
                lo, hi = lo - math.pi, hi + math.pi
            names.append(mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j))
        body = int(model.body_parentid[body])
    return lo, hi, names[::-1]


def standing_extent(mjcf: str | Path) -> tuple[float, str]:
    """The robot standing in its walking keyframe (``walk``, else ``home``: the pose the stepper
    places on the path's start): the largest horizontal distance from the midpoint of its
    ``left_foot`` and ``right_foot`` sites to any of its geoms, and that geom. No disc smaller
    than this holds the robot, even before it moves."""
    import mujoco

    from vigil import robot

    model = mujoco.MjModel.from_xml_path(str(mjcf))
    d = mujoco.MjData(model)
    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_KEY, k) for k in range(model.nkey)]
    key = "walk" if "walk" in names else "home"
    mujoco.mj_resetDataKeyframe(model, d, model.key(key).id)
    mujoco.mj_kinematics(model, d)
    centre = 0.5 * (d.site("left_foot").xpos + d.site("right_foot").xpos)
    [(reach, g)] = Extent(model, robot_geoms(model, robot._root_body(model))).at(d, centre[:2])
    return reach, BodyMonitor._geom_name(model, g)


def measure(scenes: list[Path], seconds: float | None) -> dict[str, Any]:
    """Runs ``vigil simulate`` (no videos, no recording, the radius check off) on ``scenes``
    and returns the largest walking extent and camera offset and the camera's height range."""
    from vigil import render

    render.select_backend()  # before MuJoCo is first imported
    import mujoco

    from vigil import data, robot, simulate

    runs = []
    with tempfile.TemporaryDirectory(prefix="vigil-body-") as tmp:
        for k, scene in enumerate(scenes):
            opt = simulate.Options(
                seconds=seconds, videos=False, rerun=False, quiet=True, check_extent=False
            )
            out = Path(tmp) / f"run{k}"
            m = simulate.run(scene, out, opt)
            q = np.load(out / "trajectory.npz")["q"][::10]  # 20 Hz
            model = mujoco.MjModel.from_xml_path(str(out / "world.xml"))
            arms = arm_self_clearance(model, robot._root_body(model), q)
            runs.append(
                {
                    "scene": scene.name,
                    "simulated_seconds": m["simulated_seconds"],
                    "walking_extent_m": m["walking_extent"]["max_m"],
                    "head_camera_offset_m": m["head_camera"]["offset_max_m"],
                    "head_camera_height_m": m["head_camera"]["height_m"],
                    "body_clearance_m": (m["body_clearance"] or {}).get("min_m"),
                    "arm_self_clearance_m": arms["min_m"],
                    "arm_self_clearance_pair": [arms["arm"], arms["body"]],
                }
            )
    return {
        "format": BODY_FORMAT,
        "walking_extent_m": max(r["walking_extent_m"] for r in runs),
        "standing_extent_m": standing_extent(data.robot_mjcf())[0],
        "head_camera_offset_m": max(r["head_camera_offset_m"] for r in runs),
        "head_camera_height_m": [
            min(r["head_camera_height_m"][0] for r in runs),
            max(r["head_camera_height_m"][1] for r in runs),
        ],
        "arm_self_clearance_m": min(r["arm_self_clearance_m"] for r in runs),
        "definition": "walking_extent_m, head_camera_offset_m: largest horizontal distance from "
        "the nearest point of the plan's path (vigil.clearance) to any robot geom / to the head "
        "camera over vigil simulate's walks; standing_extent_m: the same standing in the walking "
        "keyframe, about the soles' midpoint (standing_extent); arm_self_clearance_m: smallest MuJoCo distance of an "
        "arm to the torso, head or legs (20 Hz)",
        "command": "python -m vigil.clearance measure "
        + " ".join(f"datasets/scenes/{s.name}" for s in scenes)
        + (f" --seconds {seconds:g}" if seconds is not None else "")
        + " -o datasets/robots/hrp2c/hrp2c.body.json",
        "runs": runs,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m vigil.clearance",
        description="measure the robot's walking extent and head-camera offset",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("measure", help="simulate SCENEs and write the body properties")
    p.add_argument("scenes", nargs="+", type=Path, metavar="SCENE.toml")
    p.add_argument("--seconds", type=float, help="simulate at most this long per scene")
    p.add_argument("-o", "--output", required=True, type=Path)
    args = parser.parse_args(argv)
    doc = measure(args.scenes, args.seconds)
    args.output.write_text(json.dumps(doc, indent=1) + "\n")
    print(
        f"walking extent {doc['walking_extent_m']:.3f} m, head camera offset "
        f"{doc['head_camera_offset_m']:.3f} m -> {args.output}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
