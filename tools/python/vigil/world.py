"""The simulated world: a scene file composed with the robot into one MuJoCo model.

:func:`build` turns a scene (``docs/scene-format.md``) into a :class:`World` with MuJoCo's
model-editing API (``mujoco.MjSpec``), never with XML templates: a textured floor, the obstacle
prisms at their heights, the bounds as marks on the floor, one AprilTag panel per tag landmark
(libapriltag's own tag image on a white board), one textured box per model landmark (with the
ViSP ``.cao`` model of that same box), a light under which the detector works (shadows off unless
asked), an ``observer`` camera on a mocap body for outside views and synthetic sequences, and
the robot MJCF attached at its start pose with ``MjSpec.attach``. ``World.model`` is the compiled
``MjModel``; :meth:`World.save` writes ``world.xml`` and the files it needs into a folder.

Frames (``docs/world.md``): world z up, metres, radians. A landmark's frame is the printed tag's
frame (ViSP's): x to the right and y up as seen from the front, z out of the face along the
landmark's facing. Camera poses are in the optical convention of :mod:`vigil.render`.

:class:`SequenceWriter` writes rendered frames as a recorded sequence that ``vigil track``
reads (images, ``camera.xml``, ``timestamps.txt``) with a ground-truth record per frame
(:meth:`World.truth`).
"""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import tempfile
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Self

import numpy as np

from vigil import render
from vigil.errors import finite_fields

ROBOT_ROOT = "pelvis"
"""Fallback name of the robot's root body when its MJCF names none (custom text
``root_body``)."""
OBSERVER = "observer"
OCCLUDER = "occluder"
"""A mocap panel (0.5 m wide, 1.9 m tall) that a run can move across the camera's view; it is
parked below the floor until placed."""
OCCLUDER_PARK = (0.0, 0.0, -50.0)
"""Name of the mocap body and of its camera that look at the world from outside."""
BOARD_THICKNESS = 0.01
"""Thickness of the white board a tag is printed on (metres)."""
MODEL_STANDOFF = 0.003
"""How far a model landmark mounted on an obstacle face stands off it (metres): its front face
coplanar with the face would flicker in the render (depth fighting)."""
TAG_THICKNESS = 0.002
"""Thickness of the printed tag panel (metres)."""
TAG_EMISSION = 0.25
"""Emission of tag panels and boards, so that white stays white at grazing light."""
FLOOR_MARGIN = 4.0
"""How far (metres) the floor extends beyond the bounds."""

_FACE_FIELDS = ("visible", "inside", "in_front", "unoccluded", "incidence_deg", "size_px")


@dataclass(frozen=True)
class TagFace:
    """One printed tag of a landmark (a free-standing board has two, back to back; a tag column
    four)."""

    geom: str
    """Name of the panel geom; its +z face carries the tag."""
    family: str
    tag_id: int
    size: float
    """Side of the tag's detected square (metres)."""
    side: str
    """``front`` (along the landmark's facing) or ``back``; on a tag column ``east``,
    ``north``, ``west`` or ``south``."""


@dataclass(frozen=True)
class ModelBox:
    """The box of a model landmark and its ViSP model."""

    geom: str
    centre: np.ndarray
    """Centre of the box in the landmark frame (metres)."""
    half: np.ndarray
    """Half extents along the landmark frame's axes (metres)."""
    source: Path
    """The scene's ``.cao`` file whose bounding box the box is."""

    def corners(self) -> np.ndarray:
        """The 8 corners in the landmark frame, in the order of :meth:`cao`."""
        lo, hi = self.centre - self.half, self.centre + self.half
        return np.array(
            [
                [lo[0], lo[1], lo[2]],
                [hi[0], lo[1], lo[2]],
                [hi[0], hi[1], lo[2]],
                [lo[0], hi[1], lo[2]],
                [lo[0], lo[1], hi[2]],
                [hi[0], lo[1], hi[2]],
                [hi[0], hi[1], hi[2]],
                [lo[0], hi[1], hi[2]],
            ]
        )

    def front(self) -> np.ndarray:
        """The corners of the face along the landmark's facing (+z), counter-clockwise seen
        from the front (landmark frame)."""
        return self.corners()[[4, 5, 6, 7]]

    FACE_NORMALS = ((0, 0, -1), (0, 0, 1), (0, -1, 0), (0, 1, 0), (-1, 0, 0), (1, 0, 0))
    """Outward normals of the faces in :meth:`cao`'s order (landmark frame)."""

    def face_points(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """(centre, outward normal) of each face in :meth:`cao`'s order (landmark frame)."""
        return [
            (self.centre + self.half * np.asarray(n, float), np.asarray(n, float))
            for n in self.FACE_NORMALS
        ]

    def cao(self, name: str, keep: Sequence[bool] | None = None) -> str:
        """ViSP's ``.cao`` text of the box (object frame = landmark frame; faces listed
        counter-clockwise seen from outside, as ViSP's visibility test expects). ``keep``
        (one flag per face, in :attr:`FACE_NORMALS`' order) leaves out the faces buried in an
        obstacle (a closet on a wall): the tracker would look for their edges where the
        rendered world has none."""
        lines = [
            "V1",
            f"# {name}: a box generated by vigil.world from the geometry it renders",
            "# 3D points",
            "8",
        ]
        lines += [" ".join(repr(float(v)) for v in p) for p in self.corners()]
        faces = [
            (0, 3, 2, 1),  # z = lo (back)
            (4, 5, 6, 7),  # z = hi (front)
            (0, 1, 5, 4),  # y = lo (bottom)
            (2, 3, 7, 6),  # y = hi (top)
            (0, 4, 7, 3),  # x = lo
            (1, 2, 6, 5),  # x = hi
        ]
        if keep is not None:
            faces = [f for f, k in zip(faces, keep, strict=True) if k]
        lines += ["# 3D lines", "0", "# Faces from 3D lines", "0", "# Faces from 3D points"]
        lines += [str(len(faces))] + ["4 " + " ".join(str(i) for i in f) for f in faces]
        lines += ["# 3D cylinders", "0", "# 3D circles", "0"]
        return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class Landmark:
    """A landmark as built into the world."""

    index: int
    """Position in the scene's landmark list."""
    name: str
    kind: str
    """``apriltag`` or ``model``."""
    position: np.ndarray
    """Origin of the landmark frame in the world (the scene's position; metres)."""
    rotation: np.ndarray
    """R_world_landmark: columns x (right as seen from the front), y (up), z (facing)."""
    facing: float
    """Heading of the landmark frame's z axis (radians)."""
    facing_rule: str
    """Where the facing came from: ``scene`` (``facing_deg`` or the obstacle face it sits
    on), ``room centre`` or ``start`` (free-standing landmarks; see ``docs/world.md``)."""
    mounted: bool
    """Whether it sits on an obstacle face."""
    max_incidence: float
    """Largest viewing angle off a face normal at which the scene counts it as seen (radians)."""
    faces: tuple[TagFace, ...] = ()
    box: ModelBox | None = None

    def pose(self) -> np.ndarray:
        """world_T_landmark (4×4)."""
        out = np.eye(4)
        out[:3, :3] = self.rotation
        out[:3, 3] = self.position
        return out


_RIMS: dict[str, float] = {}


def _rim(family: str) -> float:
    """A tag family's whole image across over its detected square (``total_width /
    width_at_border``)."""
    rim = _RIMS.get(family)
    if rim is None:
        layout = render.tag_layout(family)
        rim = _RIMS[family] = layout.total_width / layout.width_at_border
    return rim


def _grid(corners: np.ndarray, rim: float, n: int) -> np.ndarray:
    """An n × n grid of points (n² × 3) over the quadrilateral ``corners`` (4×3, in order
    round it) scaled about its centre to halfway between itself and ``rim`` times itself: for
    a tag, its outer ring runs along the middle of the white border (a ray to the image's very
    edge says hidden when an obstacle's edge clips the border's outer rim, which the detector
    does without; a panel over the border's middle loses the tag)."""
    centre = corners.mean(axis=0)
    c = centre + 0.5 * (1.0 + rim) * (corners - centre)
    s = np.linspace(0.0, 1.0, n)
    u, v = np.meshgrid(s, s)
    u, v = u.ravel()[:, None], v.ravel()[:, None]
    return (1 - u) * (1 - v) * c[0] + u * (1 - v) * c[1] + u * v * c[2] + (1 - u) * v * c[3]


def _slug(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]", "_", name) or "landmark"


def _quat(rotation: np.ndarray) -> list[float]:
    import mujoco

    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.asarray(rotation, float).ravel())
    return q.tolist()


def _yaw_quat(theta: float) -> list[float]:
    return [math.cos(theta / 2.0), 0.0, 0.0, math.sin(theta / 2.0)]


def facing_rotation(heading: float) -> np.ndarray:
    """R_world_landmark of an upright landmark whose z axis points along ``heading``: z =
    (cos, sin, 0), y = world up, x = y × z (right as seen from the front)."""
    c, s = math.cos(heading), math.sin(heading)
    return np.array([[-s, 0.0, c], [c, 0.0, s], [0.0, 1.0, 0.0]])


def _ccw(polygon: np.ndarray) -> np.ndarray:
    x, y = polygon[:, 0], polygon[:, 1]
    area = 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    return polygon if area > 0 else polygon[::-1].copy()


def _mounting(xy: np.ndarray, obstacles: list[dict]) -> tuple[bool, float | None]:
    """Whether ``xy`` lies on an obstacle face, and that face's outward normal heading: the
    scene validator's rule (``vigil._core.scene.mounting``, within ``FACE_TOLERANCE`` of the
    nearest edge of a counter-clockwise polygon)."""
    from vigil._core import scene as core_scene

    polygons = [_ccw(np.asarray(o["polygon"], float)).tolist() for o in obstacles]
    face = core_scene.mounting((float(xy[0]), float(xy[1])), polygons)
    if face is None:
        return False, None
    return True, float(face["normal"])


def _is_convex(poly: np.ndarray) -> bool:
    n = len(poly)
    for k in range(n):
        a, b, c = poly[k], poly[(k + 1) % n], poly[(k + 2) % n]
        if (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]) < -1e-12:
            return False
    return True


def _rectangle(poly: np.ndarray) -> tuple[np.ndarray, np.ndarray, float] | None:
    """(centre, half extents, yaw) when ``poly`` (ccw) is a rectangle, else None."""
    if len(poly) != 4:
        return None
    edges = np.roll(poly, -1, axis=0) - poly
    for k in range(4):
        if abs(np.dot(edges[k], edges[(k + 1) % 4])) > 1e-9 * np.dot(edges[k], edges[k]):
            return None
    yaw = math.atan2(edges[0][1], edges[0][0])
    half = 0.5 * np.array([np.linalg.norm(edges[0]), np.linalg.norm(edges[1])])
    return poly.mean(axis=0), half, yaw


def _triangulate(poly: np.ndarray) -> list[np.ndarray]:
    """Ear clipping of a simple ccw polygon into ccw triangles."""
    index = list(range(len(poly)))
    triangles = []

    def inside(p, a, b, c):
        def cross(o, u, v):
            return (u[0] - o[0]) * (v[1] - o[1]) - (u[1] - o[1]) * (v[0] - o[0])

        return cross(a, b, p) >= 0 and cross(b, c, p) >= 0 and cross(c, a, p) >= 0

    while len(index) > 3:
        for k in range(len(index)):
            i, j, m = index[k - 1], index[k], index[(k + 1) % len(index)]
            a, b, c = poly[i], poly[j], poly[m]
            if (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) <= 1e-12:
                continue  # reflex or flat
            others = [poly[t] for t in index if t not in (i, j, m)]
            if any(inside(p, a, b, c) for p in others):
                continue
            triangles.append(np.array([a, b, c]))
            del index[k]
            break
        else:  # only for degenerate input, which the scene loader rejects
            raise ValueError("cannot triangulate the polygon (is it simple?)")
    triangles.append(poly[index])
    return triangles


def prism_pieces(polygon, height: float) -> list[dict[str, Any]]:
    """How an obstacle is built: one box for a rectangle, one convex mesh prism for another
    convex polygon, one prism per ear-clipped triangle for a non-convex one. Each piece is
    ``{"type": "box", "centre", "half", "yaw"}`` or ``{"type": "mesh", "vertices": (2k, 3)}``."""
    poly = _ccw(np.asarray(polygon, float))
    rect = _rectangle(poly)
    if rect is not None:
        centre, half, yaw = rect
        return [{"type": "box", "centre": centre, "half": half, "yaw": yaw}]
    parts = [poly] if _is_convex(poly) else _triangulate(poly)
    pieces = []
    for part in parts:
        bottom = np.column_stack([part, np.zeros(len(part))])
        top = np.column_stack([part, np.full(len(part), float(height))])
        pieces.append({"type": "mesh", "vertices": np.vstack([bottom, top])})
    return pieces


def _noise_texture(colour: tuple[int, int, int], seed: int, size: int = 128) -> np.ndarray:
    """A lightly speckled RGB texture (uint8) of ``colour``: textured, without lines that a
    moving-edge tracker could take for the box's edges."""
    rng = np.random.default_rng(seed)
    noise = rng.normal(0.0, 10.0, (size, size, 1))
    return np.clip(np.asarray(colour, float)[None, None, :] + noise, 0, 255).astype(np.uint8)


_MODEL_COLOURS = ((150, 108, 66), (62, 64, 70), (120, 140, 110), (140, 90, 100))


@dataclass
class World:
    """A built world: the spec, its compiled model and what was put where."""

    spec: Any
    """The ``mujoco.MjSpec`` (textures refer to PNGs in :attr:`assets`)."""
    model: Any
    """The compiled ``mujoco.MjModel``."""
    scene: dict[str, Any]
    """The scene as :func:`vigil.scene.load` returns it (SI units, radians)."""
    start: tuple[float, float, float]
    """The robot's start pose (x, y, heading) in the world."""
    landmarks: list[Landmark]
    obstacles: list[list[str]]
    """Per scene obstacle, the names of its geoms."""
    robot_mjcf: Path
    robot_name: str
    assets: Path
    """The folder holding the texture PNGs (owned by this world; removed by :meth:`close`)."""
    home_key: str | None = "home"
    _tmp: Any = field(default=None, repr=False)

    # --- the robot ---------------------------------------------------------------------

    def root_body(self) -> int:
        from vigil import robot

        return robot._root_body(self.model)

    def home_qpos(self) -> np.ndarray:
        """The robot's home keyframe at the start pose (the model's ``qpos0`` if it has none)."""
        if self.home_key is None:
            return self.model.qpos0.copy()
        return self.model.key(self.home_key).qpos.copy()

    def start_transform(self) -> np.ndarray:
        """world_T_start (4×4): the robot's own frame moved to the start pose."""
        x, y, theta = self.start
        out = np.eye(4)
        c, s = math.cos(theta), math.sin(theta)
        out[:2, :2] = [[c, -s], [s, c]]
        out[:2, 3] = [x, y]
        return out

    def robot_export(self) -> dict[str, Any]:
        """The robot's kinematic model in :func:`vigil.robot.export`'s format, read from this
        compiled world (the world's own cameras and bodies are left out; the root body and
        the free joint's values are where the world placed them)."""
        from vigil import robot

        return robot.export_model(
            self.model, source="world.xml", name=self.robot_name, root=self.root_body()
        )

    # --- geometry ----------------------------------------------------------------------

    def _static_data(self):
        import mujoco

        data = mujoco.MjData(self.model)
        data.qpos[:] = self.home_qpos()
        mujoco.mj_kinematics(self.model, data)
        return data

    def face_pose(self, face: TagFace, data=None) -> np.ndarray:
        """world_T_panel (4×4) of a tag face: its geom's frame (on the printed +z face)."""
        data = self._static_data() if data is None else data
        gid = self.model.geom(face.geom).id
        out = np.eye(4)
        out[:3, :3] = data.geom_xmat[gid].reshape(3, 3)
        out[:3, 3] = data.geom_xpos[gid] + out[:3, 2] * (TAG_THICKNESS / 2.0)
        return out

    def face_corners(self, face: TagFace, data=None) -> np.ndarray:
        """World corners (4×3) of a face's detected square in libapriltag's order."""
        pose = self.face_pose(face, data)
        local = render.tag_corners(face.size, 0.0)
        return local @ pose[:3, :3].T + pose[:3, 3]

    # --- the observer camera -----------------------------------------------------------

    def place_observer(self, data, position, target) -> None:
        """Moves the ``observer`` camera (a mocap body) to ``position`` looking at ``target``
        (world, metres) with the image's up towards world +z; runs ``mj_kinematics``."""
        import mujoco

        eye = np.asarray(position, float)
        z = np.asarray(target, float) - eye
        z /= np.linalg.norm(z)
        x = np.cross(z, [0.0, 0.0, 1.0])
        if np.linalg.norm(x) < 1e-9:
            raise ValueError("observer: cannot look straight up or down (the image up is +z)")
        x /= np.linalg.norm(x)
        optical = np.column_stack([x, np.cross(z, x), z])
        body = self.model.body(OBSERVER)
        mocap = int(self.model.body_mocapid[body.id])
        data.mocap_pos[mocap] = eye
        data.mocap_quat[mocap] = _quat(optical @ render.OPTICAL_FROM_MUJOCO)
        mujoco.mj_kinematics(self.model, data)
        mujoco.mj_camlight(self.model, data)

    def place_occluder(self, data, xy, heading: float) -> None:
        """Stands the ``occluder`` panel (built with ``occluder=True``) at ``xy`` (world,
        metres) with its face across ``heading`` (radians); ``xy=None`` parks it out of sight.
        The caller runs MuJoCo's position stage afterwards."""
        mocap = int(self.model.body_mocapid[self.model.body(OCCLUDER).id])
        if xy is None:
            data.mocap_pos[mocap] = OCCLUDER_PARK
            return
        data.mocap_pos[mocap] = [float(xy[0]), float(xy[1]), 0.0]
        data.mocap_quat[mocap] = _yaw_quat(heading)

    def outside_view(self, size: tuple[int, int] = (800, 600), data=None) -> np.ndarray:
        """An RGB picture of the world from the ``observer`` camera above the corner of the
        bounds at their minimum, looking at their centre, with the robot at home at its start
        (``data`` if given: its state is drawn and the observer moved)."""
        import mujoco

        lo = np.asarray(self.scene["bounds"]["min"], float)
        hi = np.asarray(self.scene["bounds"]["max"], float)
        eye = [*(lo - 0.1 * (hi - lo)), 0.4 * float(np.max(hi - lo))]
        with render.Renderer(self.model, data, offsamples=4) as renderer:
            if data is None:
                renderer.data.qpos[:] = self.home_qpos()
            mujoco.mj_kinematics(self.model, renderer.data)
            self.place_observer(renderer.data, eye, [*(0.5 * (lo + hi)), 0.7])
            return renderer.camera(OBSERVER, size=size).image

    # --- ground truth ------------------------------------------------------------------

    def _ray_clear(self, data, origin, point, allowed: set[int], exclude_body: int) -> bool:
        import mujoco

        vec = np.asarray(point, float) - origin
        dist = float(np.linalg.norm(vec))
        hit = np.array([-1], dtype=np.int32)
        d = mujoco.mj_ray(self.model, data, origin, vec / dist, None, 1, exclude_body, hit)
        return hit[0] < 0 or hit[0] in allowed or d >= dist - 1e-4

    def _rays_clear(self, data, origin, points, allowed: set[int], exclude_body: int) -> bool:
        """:meth:`_ray_clear` for every point, in one ``mj_multiRay`` from ``origin``."""
        import mujoco

        vec = np.asarray(points, float) - origin
        dist = np.linalg.norm(vec, axis=1)
        unit = np.ascontiguousarray(vec / dist[:, None]).ravel()
        n = len(dist)
        hit = np.full(n, -1, dtype=np.int32)
        d = np.zeros(n)
        cutoff = float(dist.max()) + 1.0
        mujoco.mj_multiRay(
            self.model, data, origin, unit, None, 1, exclude_body, hit, d, None, n, cutoff
        )
        return all(
            h < 0 or h in allowed or di >= li - 1e-4
            for h, di, li in zip(hit.tolist(), d.tolist(), dist.tolist(), strict=True)
        )

    GRID = 5
    """Occlusion rays per side of the grid over a face's whole image (:meth:`_face_truth`)."""

    def _face_truth(
        self, frame, data, corners_world, normal, allowed, exclude, max_inc, across=False, rim=1.0
    ):
        """One face's visibility record. ``corners_world`` (4×3) is the detected square (a
        tag's black square; a model's face); ``rim`` scales it about its centre to the whole
        printed image (a tag family's ``total_width / width_at_border``: the white border the
        detector needs too; 1 for a model face). ``unoccluded``: rays from the optical centre
        to the square's corners and to a ``GRID`` × ``GRID`` grid over the image out to the
        middle of its white border (:func:`_grid`) meet nothing else first, cast only for a face in front, inside the image and within the
        incidence limit (None otherwise: not visible whatever they meet), in one
        ``mj_multiRay``."""
        eye = frame.position
        optical = (corners_world - eye) @ frame.rotation
        record: dict[str, Any] = {"corners_world": corners_world.tolist()}
        centre = corners_world.mean(axis=0)
        to_eye = eye - centre
        incidence = math.degrees(
            math.acos(np.clip(np.dot(normal, to_eye) / np.linalg.norm(to_eye), -1.0, 1.0))
        )
        record["incidence_deg"] = incidence
        record["in_front"] = bool(np.all(optical[:, 2] > 1e-6))
        if record["in_front"]:
            uv = frame.project(corners_world)
            record["corners"] = uv.tolist()
            record["inside"] = bool(
                np.all((uv >= -0.5) & (uv <= np.array([frame.width, frame.height]) - 0.5))
            )
            sides = np.linalg.norm(uv - np.roll(uv, -1, axis=0), axis=1)
            # a tag's shortest side; a model's width across (its bottom and top edges), the
            # extent its scene `width` gives the planner's size rule
            record["size_px"] = float(sides[[0, 2]].min() if across else sides.min())
        else:
            record["corners"] = None
            record["inside"] = False
            record["size_px"] = 0.0
        within = incidence <= math.degrees(max_inc) + 1e-9
        if record["in_front"] and record["inside"] and within:
            points = np.vstack([corners_world, _grid(corners_world, rim, self.GRID)])
            record["unoccluded"] = self._rays_clear(data, eye, points, allowed, exclude)
        else:
            record["unoccluded"] = None
        record["visible"] = bool(
            record["inside"] and record["unoccluded"] and within and record["size_px"] >= 20.0
        )
        return record

    def truth(self, frame: render.CameraFrame, data, camera_body: int = -1) -> dict[str, Any]:
        """Ground truth of one rendered frame: the camera pose (world_T_optical), and per
        landmark its pose and, per tag face (or the model box's front face), the corners
        projected in vigil's pixel-centre convention and the visibility tests: ``in_front``,
        ``inside`` the image, ``unoccluded`` (a ray from the optical centre to each corner
        meets nothing else first, nor rays to a grid over the tag's image out to the middle of
        its white border; ``camera_body`` is left out; None when not tested: behind, outside the image
        or beyond the incidence limit), ``incidence_deg`` (angle
        between the face normal and the direction to the camera), ``size_px`` (shortest side
        of the projected square; for a model's face the shorter of its bottom and top edges,
        the width the scene gives the planner) and ``visible`` = inside, unoccluded, incidence within the
        landmark's limit and at least 20 px across. ``data`` holds the state rendered."""
        out: dict[str, Any] = {"camera_pose": frame.pose().tolist(), "landmarks": []}
        for lm in self.landmarks:
            entry: dict[str, Any] = {
                "name": lm.name,
                "kind": lm.kind,
                "pose": lm.pose().tolist(),
                "faces": [],
            }
            if lm.kind == "apriltag":
                board = {self.model.geom(f"board:{_slug(lm.name)}").id}
                for face in lm.faces:
                    gid = self.model.geom(face.geom).id
                    pose = self.face_pose(face, data)
                    rec = self._face_truth(
                        frame,
                        data,
                        self.face_corners(face, data),
                        pose[:3, 2],
                        {gid} | board,
                        camera_body,
                        lm.max_incidence,
                        rim=_rim(face.family),
                    )
                    entry["faces"].append(
                        {
                            "geom": face.geom,
                            "family": face.family,
                            "id": face.tag_id,
                            "side": face.side,
                            **rec,
                        }
                    )
            else:
                assert lm.box is not None
                gid = self.model.geom(lm.box.geom).id
                front = lm.box.front() @ lm.rotation.T + lm.position
                rec = self._face_truth(
                    frame,
                    data,
                    front,
                    lm.rotation[:, 2],
                    {gid},
                    camera_body,
                    lm.max_incidence,
                    across=True,
                )
                c_t_o = np.linalg.inv(frame.pose()) @ lm.pose()
                entry["cMo"] = c_t_o.tolist()
                entry["faces"].append({"geom": lm.box.geom, "side": "front", **rec})
            entry["visible"] = any(f["visible"] for f in entry["faces"])
            out["landmarks"].append(entry)
        return out

    # --- output ------------------------------------------------------------------------

    def cao_files(self) -> dict[str, str]:
        """File name → ``.cao`` text of each model landmark's box."""
        return {
            f"{_slug(lm.name)}.cao": lm.box.cao(lm.name, self._faces_in_the_open(lm))
            for lm in self.landmarks
            if lm.box is not None
        }

    def _faces_in_the_open(self, lm: Landmark) -> list[bool]:
        """Per face of a model's box, whether it lies outside every obstacle: its centre moved
        1 cm out along its normal is not inside an obstacle's prism."""
        from matplotlib.path import Path as Polygon

        prisms = [
            (Polygon(np.asarray(o["polygon"], float)), float(o["height"]))
            for o in self.scene["obstacles"]
        ]
        out = []
        for centre, normal in lm.box.face_points():
            p = lm.rotation @ (centre + 0.01 * normal) + lm.position
            out.append(
                not any(poly.contains_point(p[:2]) and 0.0 <= p[2] <= h for poly, h in prisms)
            )
        return out

    def initial_poses(self) -> dict[str, str]:
        """File name → ViSP ``.pos`` text (cMo of each model landmark as the robot's head
        camera sees it at home at the start pose: tx ty tz θux θuy θuz)."""
        import cv2
        import mujoco

        out = {}
        models = [lm for lm in self.landmarks if lm.box is not None]
        cam = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_CAMERA, "head_camera")
        if not models or cam < 0:
            return out
        data = self._static_data()
        mujoco.mj_camlight(self.model, data)
        w_t_c = np.eye(4)
        w_t_c[:3, :3] = data.cam_xmat[cam].reshape(3, 3) @ render.OPTICAL_FROM_MUJOCO
        w_t_c[:3, 3] = data.cam_xpos[cam]
        for lm in models:
            c_t_o = np.linalg.inv(w_t_c) @ lm.pose()
            rvec, _ = cv2.Rodrigues(c_t_o[:3, :3])
            values = [*c_t_o[:3, 3], *rvec.ravel()]
            out[f"{_slug(lm.name)}.pos"] = "\n".join(repr(float(v)) for v in values) + "\n"
        return out

    def to_xml(self, asset_dir: str | Path | None = None) -> str:
        """``world.xml``'s text with the texture files named relative to it (the PNGs must
        be in ``asset_dir``, default :attr:`assets`, when MuJoCo writes it)."""
        copy = self.spec.copy()
        for texture in copy.textures:
            if texture.file:
                texture.file = Path(texture.file).name
        copy.modelfiledir = str(Path(asset_dir or self.assets).resolve()) + os.sep
        return _without_prefix_warning(copy.to_xml)

    def save(self, directory: str | Path) -> Path:
        """Writes ``world.xml`` (loadable standalone in MuJoCo), its texture PNGs, the
        ``.cao`` and ``.pos`` files of the model landmarks and ``robot.model.json`` (the
        robot as exported from this world) into ``directory``. Everything is written into a
        temporary folder beside it first; a new folder is then renamed into place, an existing
        one receives the files by rename. Returns the path of ``world.xml``."""
        from vigil import robot

        directory = Path(directory)
        directory.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f".{directory.name}.partial-", dir=directory.parent))
        try:
            for png in sorted(self.assets.glob("*.png")):
                shutil.copyfile(png, staging / png.name)
            (staging / "world.xml").write_text(self.to_xml(staging))
            for name, text in {**self.cao_files(), **self.initial_poses()}.items():
                (staging / name).write_text(text)
            (staging / "robot.model.json").write_text(robot.to_json(self.robot_export()))
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(staging, 0o777 & ~umask)
            if not directory.exists():
                os.rename(staging, directory)
            else:
                for item in sorted(staging.iterdir()):
                    os.replace(item, directory / item.name)
        finally:
            shutil.rmtree(staging, ignore_errors=True)
        return directory / "world.xml"

    def close(self) -> None:
        """Removes the temporary folder of the texture PNGs (the compiled model keeps its
        pixels)."""
        if self._tmp is not None:
            self._tmp.cleanup()
            self._tmp = None

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


_EMPTY_PREFIX = "Attaching a spec with an empty prefix"


def _without_prefix_warning(call):
    """Runs ``call()`` with MuJoCo's warning about attaching with an empty prefix dropped: the
    robot is attached without a prefix on purpose (its joints, sites and camera keep their
    names, which nothing else in the world uses). MuJoCo's default handler would print it and
    append it to ``MUJOCO_LOG.TXT`` in the current folder; any other MuJoCo warning becomes a
    Python warning."""
    import mujoco

    def handler(message: str) -> None:
        if _EMPTY_PREFIX not in message:
            warnings.warn(f"MuJoCo: {message}", stacklevel=2)

    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(handler)
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message=_EMPTY_PREFIX)
            return call()
    finally:
        mujoco.set_mju_user_warning(previous)


def compile_spec(spec):
    """``spec.compile()`` for a spec holding the attached robot (e.g. ``World.spec`` with more
    added to it), without MuJoCo's warning about the robot's empty prefix."""
    return _without_prefix_warning(spec.compile)


def _landmark_error(lm: dict, index: int, reason: str) -> ValueError:
    return ValueError(f"landmark[{index}] {lm.get('name', '?')!r}: {reason}")


def _load_scene(scene) -> dict[str, Any]:
    from vigil import scene as scene_mod

    if isinstance(scene, str | Path):
        return scene_mod.load(scene)
    if isinstance(scene, dict):
        return scene
    raise TypeError(f"scene: expected a path or a loaded scene dict, got {type(scene).__name__}")


def _free_facing(position: np.ndarray, scene: dict) -> tuple[float, str]:
    """The front of a free-standing landmark: towards the centre of the bounds or, for a
    landmark at the centre, towards the query's start."""
    lo, hi = np.asarray(scene["bounds"]["min"]), np.asarray(scene["bounds"]["max"])
    to_centre = 0.5 * (lo + hi) - position[:2]
    if np.linalg.norm(to_centre) > 1e-6:
        return math.atan2(to_centre[1], to_centre[0]), "room centre"
    query = scene.get("query")
    if query:
        to_start = np.asarray(query["start"][:2]) - position[:2]
        if np.linalg.norm(to_start) > 1e-6:
            return math.atan2(to_start[1], to_start[0]), "start"
    return 0.0, "world x"


def _check_landmarks(scene: dict) -> None:
    """Every landmark the renderer cannot draw is a ValueError naming it (before anything is
    built)."""
    from vigil._core import vision

    for i, lm in enumerate(scene.get("landmarks", [])):
        kind = lm.get("kind") or {}
        if kind.get("kind") == "apriltag":
            try:
                for tag_id in kind["ids"]:
                    vision.tag_image(kind["family"], int(tag_id))  # the family and the id
            except (ValueError, KeyError) as err:
                raise _landmark_error(lm, i, f"cannot draw tag: {err}") from err
            if not kind.get("size", 0) > 0:
                raise _landmark_error(lm, i, f"tag size must be positive, got {kind.get('size')}")
        elif kind.get("kind") == "model":
            path = Path(str(kind.get("model", "")))
            if not path.is_file():
                raise _landmark_error(lm, i, f"model file {str(path)!r} does not exist")
        else:
            raise _landmark_error(lm, i, f"unknown landmark kind {kind.get('kind')!r}")


def build(
    scene,
    *,
    robot: str | Path | None = None,
    start: tuple[float, float, float] | None = None,
    shadows: bool = False,
    observer: bool = True,
    occluder: bool = False,
    dynamics: bool = False,
    patches: Sequence[FloorPatch] = (),
) -> World:
    """Builds the world of ``scene`` (a scene file, or the dict :func:`vigil.scene.load`
    returns) with the robot MJCF ``robot`` (default hrp2c) attached at ``start`` = (x, y,
    heading in radians) (default: the scene's query start, else the centre of the bounds
    facing +x). ``scene=None`` builds an empty room around the origin: a 20 m × 20 m floor
    without bound marks (a stage for the robot alone: ``vigil walk``'s replay, pictures).

    Raises ValueError naming the landmark for a landmark that cannot be drawn (an unknown
    tag family or an id out of range, a model file that does not exist), before anything is
    built or written; ValueError from the scene loader for an invalid scene file.

    ``dynamics=True`` builds the world dynamic mode simulates (:func:`dynamic_options`): the
    physics options, and every robot geom colliding with the floor, the obstacles and the
    walls (kinematic mode's world collides nothing but the soles with the floor), and the
    floor patches ``patches`` (:class:`FloorPatch`: a slippery patch, to make the robot drift)."""
    render.select_backend()
    import mujoco

    from vigil import data as vigil_data

    marks = scene is not None
    if scene is None:
        scene = {
            "source": None,
            "bounds": {"min": [-6.0, -6.0], "max": [6.0, 6.0]},
            "landmarks": [],
            "obstacles": [],
            "query": None,
        }
    scene = _load_scene(scene)
    _check_landmarks(scene)
    robot_path = Path(robot) if robot is not None else vigil_data.robot_mjcf()
    if not robot_path.is_file():
        raise ValueError(f"robot: {robot_path}: no such MJCF file")
    lo, hi = np.asarray(scene["bounds"]["min"], float), np.asarray(scene["bounds"]["max"], float)
    if start is None:
        query = scene.get("query")
        start = tuple(query["start"]) if query else (*(0.5 * (lo + hi)), 0.0)
    start = tuple(float(v) for v in start)
    if len(start) != 3 or not all(math.isfinite(v) for v in start):
        raise ValueError(f"start: expected finite (x, y, heading), got {start}")

    tmp = tempfile.TemporaryDirectory(prefix="vigil-world-")
    assets = Path(tmp.name)
    try:
        spec = mujoco.MjSpec()
        spec.modelname = "vigil-world"
        robot_spec = mujoco.MjSpec.from_file(str(robot_path))
        spec.option.timestep = robot_spec.option.timestep
        spec.option.gravity = robot_spec.option.gravity
        _visual(spec, shadows)
        _floor(spec, lo, hi, marks)
        obstacles = _obstacles(spec, scene["obstacles"])
        landmarks = _landmarks(spec, scene, assets)
        _light(spec, lo, hi, shadows)
        frame = spec.worldbody.add_frame(pos=[start[0], start[1], 0.0], quat=_yaw_quat(start[2]))
        if dynamics:
            _collide_robot(robot_spec)
        _without_prefix_warning(lambda: spec.attach(robot_spec, frame=frame, prefix=""))
        if dynamics:
            dynamic_options(spec)
            _collide_obstacles(spec, obstacles)
        for i, patch in enumerate(patches):
            patch.add(spec, i)
        if observer:
            body = spec.worldbody.add_body(name=OBSERVER, mocap=True, pos=[lo[0], lo[1], 3.0])
            body.add_camera(name=OBSERVER, fovy=60.0, resolution=[320, 240])
        if occluder:
            body = spec.worldbody.add_body(name=OCCLUDER, mocap=True, pos=list(OCCLUDER_PARK))
            body.add_geom(
                name=OCCLUDER,
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=[0.25, 0.03, 0.95],
                pos=[0.0, 0.0, 0.95],
                rgba=[0.35, 0.30, 0.28, 1.0],
                contype=0,
                conaffinity=0,
            )
        # The attached keyframes get their values at the first compile; move them, compile again.
        _without_prefix_warning(spec.compile)
        home_key = _place_keyframes(spec, start)
        model = _without_prefix_warning(spec.compile)
    except BaseException:
        tmp.cleanup()
        raise
    return World(
        spec=spec,
        model=model,
        scene=scene,
        start=start,
        landmarks=landmarks,
        obstacles=obstacles,
        robot_mjcf=robot_path,
        robot_name=robot_spec.modelname,
        assets=assets,
        home_key=home_key,
        _tmp=tmp,
    )


PHYSICS_TIMESTEP = 0.001
"""Dynamic mode's physics step, seconds (1 kHz; five per 200 Hz control tick)."""
IMPRATIO = 10.0
"""Ratio of the frictional to the normal constraint impedance (MuJoCo's ``impratio``): above 1
the elliptic friction cone's tangential forces are stiffer, so a sole in stance does not creep
(docs/dynamics.md, "Contacts")."""
SOLVER_ITERATIONS = 50
"""Newton solver iterations per physics step (MuJoCo's default 100 is a bound; a walking
step converges in a few)."""

ROBOT_BODY_GROUP = 2
"""Collision bit of the robot's body geoms (contype): they collide with what has this bit in
its conaffinity (floor, obstacles), not with each other."""


@dataclass(frozen=True)
class FloorPatch:
    """A rectangle of floor (world x0 ≤ x ≤ x1, y0 ≤ y ≤ y1, metres) with sliding friction
    ``friction`` instead of the soles' 1.0: a box :data:`PATCH_THICKNESS` thick on the floor,
    whose friction wins over the sole's (MuJoCo's geom ``priority``). Tinted blue."""

    x0: float
    y0: float
    x1: float
    y1: float
    friction: float

    @staticmethod
    def parse(text: str) -> FloorPatch:
        """``X0,Y0,X1,Y1,MU``; raises ValueError naming the field."""
        values = finite_fields("--slippery", text, ("X0", "Y0", "X1", "Y1", "MU"))
        x0, y0, x1, y1, mu = values
        if not (x0 < x1 and y0 < y1):
            raise ValueError(f"--slippery {text}: expected X0 < X1 and Y0 < Y1")
        if not 0.0 <= mu <= 1.0:
            raise ValueError(f"--slippery {text}: MU must lie in [0, 1], got {mu}")
        return FloorPatch(x0, y0, x1, y1, mu)

    def add(self, spec, index: int) -> None:
        import mujoco

        spec.worldbody.add_geom(
            name=f"patch{index}",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[0.5 * (self.x1 - self.x0), 0.5 * (self.y1 - self.y0), 0.5 * PATCH_THICKNESS],
            pos=[0.5 * (self.x0 + self.x1), 0.5 * (self.y0 + self.y1), 0.5 * PATCH_THICKNESS],
            rgba=[0.45, 0.62, 0.85, 1.0],
            friction=[self.friction, 0.005 * self.friction, 0.0001],
            priority=1,
            contype=1,
            conaffinity=1 | ROBOT_BODY_GROUP,
        )


PATCH_THICKNESS = 0.001
"""A floor patch's thickness, metres (the soles stand on it, 1 mm above the floor)."""


def dynamic_options(spec) -> None:
    """The physics options of dynamic mode on ``spec`` (``docs/dynamics.md``): 1 kHz steps,
    the ``implicitfast`` integrator (joint damping and the servos' velocity gains implicit),
    the elliptic friction cone, ``impratio`` :data:`IMPRATIO`, the Newton solver."""
    import mujoco

    o = spec.option
    o.timestep = PHYSICS_TIMESTEP
    o.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    o.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    o.impratio = IMPRATIO
    o.solver = mujoco.mjtSolver.mjSOL_NEWTON
    o.iterations = SOLVER_ITERATIONS


def _collide_robot(robot_spec) -> None:
    """Every robot geom that does not collide yet (all but the soles) collides with the floor
    and the obstacles, not with the robot's other geoms."""
    for g in robot_spec.geoms:
        if g.contype == 0 and g.conaffinity == 0:
            g.contype = ROBOT_BODY_GROUP
            g.conaffinity = 0


def _collide_obstacles(spec, obstacles: list[list[str]]) -> None:
    """The floor and the obstacles collide with the soles (bit 1) and the body (bit 2)."""
    names = {"floor"} | {n for group in obstacles for n in group}
    for g in spec.geoms:
        if g.name in names:
            g.contype = 1
            g.conaffinity = 1 | ROBOT_BODY_GROUP


def _visual(spec, shadows: bool) -> None:
    vis = spec.visual
    vis.global_.offwidth, vis.global_.offheight = 640, 480
    vis.headlight.ambient = [0.35, 0.35, 0.35]
    vis.headlight.diffuse = [0.45, 0.45, 0.45]
    vis.headlight.specular = [0.0, 0.0, 0.0]
    vis.quality.shadowsize = 2048 if shadows else 0
    vis.map.znear = 0.01


def _light(spec, lo, hi, shadows: bool) -> None:
    import mujoco

    centre = 0.5 * (lo + hi)
    spec.worldbody.add_light(
        name="sun",
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
        pos=[centre[0], centre[1], 6.0],
        dir=[0.3, 0.2, -1.0],
        diffuse=[0.5, 0.5, 0.5],
        specular=[0.0, 0.0, 0.0],
        castshadow=shadows,
    )


def _floor(spec, lo, hi, marks: bool) -> None:
    import mujoco

    spec.add_texture(
        name="sky",
        type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        width=64,
        height=64,
        rgb1=[0.55, 0.65, 0.78],
        rgb2=[0.93, 0.95, 0.98],
    )
    spec.add_texture(
        name="grid",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        width=256,
        height=256,
        rgb1=[0.80, 0.80, 0.78],
        rgb2=[0.66, 0.66, 0.64],
    )
    floor = spec.add_material(name="floor", texuniform=True, texrepeat=[1.0, 1.0])
    floor.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "grid"  # 1 m squares
    centre, half = 0.5 * (lo + hi), 0.5 * (hi - lo) + FLOOR_MARGIN
    spec.worldbody.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        # the third size is the plane's rendering grid: 1 m cells draw the same checker as
        # 5 cm cells at half the cost per frame on a software renderer
        size=[half[0], half[1], 1.0],
        pos=[centre[0], centre[1], 0.0],
        material="floor",
        contype=1,
        conaffinity=1,
    )
    if not marks:
        return
    spec.add_material(name="bounds", rgba=[0.65, 0.12, 0.10, 1.0])
    width, thick = 0.04, 0.002
    edges = {
        "south": ([0.5 * (lo[0] + hi[0]), lo[1]], [0.5 * (hi[0] - lo[0]) + width / 2, width / 2]),
        "north": ([0.5 * (lo[0] + hi[0]), hi[1]], [0.5 * (hi[0] - lo[0]) + width / 2, width / 2]),
        "west": ([lo[0], 0.5 * (lo[1] + hi[1])], [width / 2, 0.5 * (hi[1] - lo[1]) + width / 2]),
        "east": ([hi[0], 0.5 * (lo[1] + hi[1])], [width / 2, 0.5 * (hi[1] - lo[1]) + width / 2]),
    }
    for name, (xy, half_xy) in edges.items():
        spec.worldbody.add_geom(
            name=f"bounds:{name}",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[half_xy[0], half_xy[1], thick / 2],
            pos=[xy[0], xy[1], thick / 2],
            material="bounds",
            contype=0,
            conaffinity=0,
        )


def _obstacles(spec, obstacles: list[dict]) -> list[list[str]]:
    import mujoco

    spec.add_material(name="obstacle", rgba=[0.72, 0.66, 0.58, 1.0], specular=0.0)
    names = []
    for i, obstacle in enumerate(obstacles):
        height = float(obstacle["height"])
        pieces = prism_pieces(obstacle["polygon"], height)
        geoms = []
        for k, piece in enumerate(pieces):
            name = f"obstacle{i}" if len(pieces) == 1 else f"obstacle{i}.{k}"
            if piece["type"] == "box":
                spec.worldbody.add_geom(
                    name=name,
                    type=mujoco.mjtGeom.mjGEOM_BOX,
                    size=[*piece["half"], height / 2],
                    pos=[*piece["centre"], height / 2],
                    quat=_yaw_quat(piece["yaw"]),
                    material="obstacle",
                    contype=0,
                    conaffinity=0,
                )
            else:
                spec.add_mesh(name=name, uservert=piece["vertices"].ravel().tolist())
                spec.worldbody.add_geom(
                    name=name,
                    type=mujoco.mjtGeom.mjGEOM_MESH,
                    meshname=name,
                    material="obstacle",
                    contype=0,
                    conaffinity=0,
                )
            geoms.append(name)
        names.append(geoms)
    return names


def _landmarks(spec, scene: dict, assets: Path) -> list[Landmark]:
    import cv2
    import mujoco

    from vigil._core import visp

    built = []
    slugs: set[str] = set()
    spec.add_material(name="board", rgba=[1, 1, 1, 1], specular=0.0, emission=TAG_EMISSION)
    spec.add_material(name="post", rgba=[0.35, 0.35, 0.38, 1.0])
    for i, lm in enumerate(scene["landmarks"]):
        slug = _slug(lm["name"])
        if slug in slugs:
            raise _landmark_error(lm, i, f"its file name {slug!r} is taken by another landmark")
        slugs.add(slug)
        kind = lm["kind"]
        position = np.asarray(lm["position"], float)
        mounted, face_normal = _mounting(position[:2], scene["obstacles"])
        if lm.get("facing") is not None:
            heading, rule = float(lm["facing"]), "scene"
        elif face_normal is not None:
            heading, rule = face_normal, "scene"
        else:
            heading, rule = _free_facing(position, scene)
        rotation = facing_rotation(heading)
        normal = rotation[:, 2]
        common = {
            "index": i,
            "name": lm["name"],
            "position": position,
            "rotation": rotation,
            "facing": heading,
            "facing_rule": rule,
            "mounted": mounted,
            "max_incidence": float(lm.get("max_incidence") or math.pi / 2),
        }
        if kind["kind"] == "apriltag" and lm.get("column") is not None:
            built.append(_tag_column(spec, lm, slug, common, assets))
        elif kind["kind"] == "apriltag":
            family, tag_id, size = kind["family"], int(kind["ids"][0]), float(kind["size"])
            board_half = 0.5 * _board_side(family, size)
            sides = [("front", rotation)]
            if mounted:  # the board's back on the obstacle's face
                board_centre = position + normal * (BOARD_THICKNESS / 2)
            else:  # a free-standing board centred on the landmark's position
                board_centre = position
            if rule != "scene":  # no facing: a point seen from every side, printed on both
                back = rotation @ np.diag([-1.0, 1.0, -1.0])  # turned about the up axis
                sides.append(("back", back))
            spec.worldbody.add_geom(
                name=f"board:{slug}",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=[board_half, board_half, BOARD_THICKNESS / 2],
                pos=board_centre.tolist(),
                quat=_quat(rotation),
                material="board",
                contype=0,
                conaffinity=0,
            )
            faces = []
            for side, rot in sides:
                name = f"tag:{slug}" if side == "front" else f"tag:{slug}:back"
                centre = board_centre + rot[:, 2] * (BOARD_THICKNESS + TAG_THICKNESS) / 2
                faces.append(
                    _print_tag(spec, name, family, tag_id, size, side, centre, rot, assets)
                )
            if not mounted:
                _post(spec, slug, position, position[2] - board_half)
            built.append(Landmark(kind="apriltag", faces=tuple(faces), **common))
        else:
            if mounted:  # the front face a little off the obstacle's, not in the same plane
                position = position + normal * MODEL_STANDOFF
                common = {**common, "position": position}
            source = Path(kind["model"])  # the loader joined it with the scene's folder
            try:
                lines = np.asarray(visp.model_lines(source), float).reshape(-1, 3)
            except (OSError, ValueError, RuntimeError) as err:
                raise _landmark_error(lm, i, f"model {str(source)!r}: {err}") from err
            if len(lines) == 0:
                raise _landmark_error(lm, i, f"model {str(source)!r} has no lines or faces")
            lo, hi = lines.min(axis=0), lines.max(axis=0)
            if np.any(hi - lo <= 1e-6):
                raise _landmark_error(lm, i, f"model {str(source)!r} is flat: {hi - lo}")
            box = ModelBox(f"model:{slug}", 0.5 * (lo + hi), 0.5 * (hi - lo), source)
            texture = assets / f"model-{slug}.png"
            if kind.get("texture"):  # the scene's picture (a screen's image), BGR as read
                picture = cv2.imread(str(kind["texture"]), cv2.IMREAD_COLOR)
                if picture is None or picture.size == 0:
                    raise _landmark_error(
                        lm, i, f"texture {str(kind['texture'])!r} cannot be read as an image"
                    )
            else:
                colour = _MODEL_COLOURS[i % len(_MODEL_COLOURS)]
                picture = _noise_texture(colour, seed=i)[..., ::-1]
            if not cv2.imwrite(str(texture), picture):
                raise OSError(f"{texture}: cannot write the model texture")
            spec.add_texture(name=box.geom, type=mujoco.mjtTexture.mjTEXTURE_2D, file=str(texture))
            material = spec.add_material(name=box.geom, specular=0.0, shininess=0.0)
            material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = box.geom
            spec.worldbody.add_geom(
                name=box.geom,
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=box.half.tolist(),
                pos=(position + rotation @ box.centre).tolist(),
                quat=_quat(rotation),
                material=box.geom,
                contype=0,
                conaffinity=0,
            )
            built.append(Landmark(kind="model", box=box, **common))
    return built


def _board_side(family: str, size: float) -> float:
    """Side of the board printed with a tag whose detected square is ``size`` (the tag image
    and its quiet margin, as the scene validator sizes a tag column)."""
    from vigil._core import vision

    grid = vision.family_grid(family)
    return size / grid["width_at_border"] * grid["board_cells"]


def _print_tag(spec, name, family, tag_id, size, side, centre, rot, assets: Path) -> TagFace:
    """One printed tag panel (``render.add_tag``) at ``centre`` turned by ``rot``, its texture a
    PNG under ``assets``; returns its :class:`TagFace`."""
    render.add_tag(
        spec,
        name=name,
        family=family,
        tag_id=tag_id,
        size=size,
        pos=tuple(centre.tolist()),
        quat=tuple(_quat(rot)),
        thickness=TAG_THICKNESS,
        emission=TAG_EMISSION,
        texture_file=assets / f"{name.replace(':', '-')}.png",
    )
    return TagFace(name, family, tag_id, size, side)


def _post(spec, slug: str, position: np.ndarray, bottom: float) -> None:
    """The post a free-standing landmark stands on, up to its ``bottom`` (none below 5 cm)."""
    import mujoco

    if bottom > 0.05:
        spec.worldbody.add_geom(
            name=f"post:{slug}",
            type=mujoco.mjtGeom.mjGEOM_CYLINDER,
            size=[0.02, bottom / 2, 0],
            pos=[position[0], position[1], bottom / 2],
            material="post",
            contype=0,
            conaffinity=0,
        )


def _tag_column(spec, lm: dict, slug: str, common: dict, assets: Path) -> Landmark:
    """A tag column: a square white column (side ``2 · lm["column"]``, as the scene validator
    sized it) standing on a post, a tag on each of its four faces, which look east, north, west
    and south in the order of ``ids``. The landmark frame is the column's centre, facing east."""
    import mujoco

    kind = lm["kind"]
    family, size = kind["family"], float(kind["size"])
    half = float(lm["column"])
    position = np.asarray(lm["position"], float)
    spec.worldbody.add_geom(
        name=f"board:{slug}",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[half, half, half],
        pos=position.tolist(),
        material="board",
        contype=0,
        conaffinity=0,
    )
    faces = []
    for side, heading, tag_id in zip(
        ("east", "north", "west", "south"),
        (0.0, 0.5 * math.pi, math.pi, -0.5 * math.pi),
        kind["ids"],
        strict=True,
    ):
        rot = facing_rotation(heading)
        name = f"tag:{slug}:{side}"
        centre = position + rot[:, 2] * (half + TAG_THICKNESS / 2)
        faces.append(_print_tag(spec, name, family, int(tag_id), size, side, centre, rot, assets))
    _post(spec, slug, position, position[2] - half)
    common = {**common, "rotation": facing_rotation(0.0), "facing": 0.0, "facing_rule": "column"}
    return Landmark(kind="apriltag", faces=tuple(faces), **common)


def _place_keyframes(spec, start) -> str | None:
    """Moves the free joint of every keyframe by the start pose (``attach`` leaves keyframe
    values as they were in the robot's own frame); returns the home key's name."""
    import mujoco

    x, y, theta = start
    c, s = math.cos(theta), math.sin(theta)
    yaw = np.array(_yaw_quat(theta))
    names = []
    for key in spec.keys:
        qpos = np.array(key.qpos, float)
        if len(qpos) >= 7:
            px, py = qpos[0], qpos[1]
            qpos[0], qpos[1] = x + c * px - s * py, y + s * px + c * py
            out = np.zeros(4)
            mujoco.mju_mulQuat(out, yaw, qpos[3:7])
            qpos[3:7] = out
            key.qpos = qpos.tolist()
        names.append(key.name)
    if "home" in names:
        return "home"
    return names[0] if names else None


# --- synthetic sequences ---------------------------------------------------------------


def camera_xml(camera, name: str = "camera") -> str:
    """A ViSP camera file (``vpXmlParserCamera`` layout, no distortion) of ``camera``
    (:class:`vigil._core.camera.Camera`), in vigil's pixel-centre convention."""
    d = camera.to_dict()
    if d.get("distortion"):
        raise ValueError("camera_xml: only cameras without distortion are written")
    return (
        '<?xml version="1.0"?>\n'
        "<!-- written by vigil.world: an ideal pinhole camera, pixel (0, 0) at the centre of the"
        " top-left pixel -->\n"
        "<root>\n  <camera>\n"
        f"    <name>{name}</name>\n"
        f"    <image_width>{d['width']}</image_width>\n"
        f"    <image_height>{d['height']}</image_height>\n"
        "    <model>\n      <type>perspectiveProjWithoutDistortion</type>\n"
        f"      <px>{d['px']!r}</px>\n      <py>{d['py']!r}</py>\n"
        f"      <u0>{d['u0']!r}</u0>\n      <v0>{d['v0']!r}</v0>\n"
        "    </model>\n  </camera>\n</root>\n"
    )


def tracker_xml(camera) -> str:
    """Settings for ViSP's model-based tracker (``vigil track --tracker-settings``) with the
    intrinsics of ``camera`` and moving-edge, KLT and face-visibility parameters chosen for
    vigil's rendered boxes (see ``docs/world.md``)."""
    d = camera.to_dict()
    if d.get("distortion"):
        raise ValueError("tracker_xml: only cameras without distortion are written")
    return f"""<?xml version="1.0"?>
<!-- written by vigil.world: ViSP model-based tracker settings for a rendered sequence -->
<conf>
  <ecm>
    <mask><size>5</size><nb_mask>180</nb_mask></mask>
    <range><tracking>8</tracking></range>
    <contrast><edge_threshold>5000</edge_threshold><mu1>0.5</mu1><mu2>0.5</mu2></contrast>
    <sample><step>4</step></sample>
  </ecm>
  <klt>
    <mask_border>5</mask_border><max_features>300</max_features><window_size>5</window_size>
    <quality>0.01</quality><min_distance>5</min_distance><harris>0.01</harris>
    <size_block>3</size_block><pyramid_lvl>3</pyramid_lvl>
  </klt>
  <camera>
    <u0>{d["u0"]!r}</u0><v0>{d["v0"]!r}</v0><px>{d["px"]!r}</px><py>{d["py"]!r}</py>
  </camera>
  <face>
    <angle_appear>70</angle_appear><angle_disappear>80</angle_disappear>
    <near_clipping>0.1</near_clipping><far_clipping>30</far_clipping>
    <fov_clipping>0</fov_clipping>
  </face>
</conf>
"""


class SequenceWriter:
    """Writes rendered frames as a recorded sequence: ``frame00000.png``, … (gray),
    ``camera.xml``, ``timestamps.txt`` (``FILE SECONDS``), ``ground_truth.json`` (one
    record per frame, :meth:`World.truth`) and ``tracker.xml`` (:func:`tracker_xml`, for
    model landmarks). ``vigil track DIR --camera DIR/camera.xml`` reads it as it reads a
    recording.

    ``camera`` is the intrinsics every frame must have (:class:`vigil._core.camera.Camera`);
    ``world`` gives the ground truth (none is recorded without it). Frames go into a staging
    folder beside ``directory``, which appears only when :meth:`close` succeeds (a context
    manager closes on success and aborts on an exception)."""

    PATTERN = "frame%05d.png"

    def __init__(self, directory: str | Path, camera, *, world: World | None = None):
        self.directory = Path(directory)
        if self.directory.exists() and any(self.directory.iterdir()):
            raise FileExistsError(f"{self.directory}: exists and is not empty")
        self.camera = camera
        self.world = world
        self.directory.parent.mkdir(parents=True, exist_ok=True)
        self._staging = Path(
            tempfile.mkdtemp(prefix=f".{self.directory.name}.partial-", dir=self.directory.parent)
        )
        self._frames: list[dict[str, Any]] = []
        self._stamps: list[tuple[str, float]] = []

    def add(self, frame: render.CameraFrame, t: float, data=None, camera_body: int = -1) -> dict:
        """Writes one frame taken at time ``t`` (seconds, increasing); ``data`` is the MjData
        it was rendered from (needed for the ground truth). Returns its ground-truth record."""
        import cv2

        if self._staging is None:
            raise ValueError("SequenceWriter: already closed")
        if frame.intrinsics().to_dict() != self.camera.to_dict():
            raise ValueError(
                f"frame {len(self._frames)}: intrinsics {frame.intrinsics().to_dict()} differ "
                f"from the sequence's camera {self.camera.to_dict()}"
            )
        if self._stamps and not t > self._stamps[-1][1]:
            raise ValueError(f"frame {len(self._frames)}: time {t} does not increase")
        index = len(self._frames)
        name = self.PATTERN % index
        image = frame.image
        if image.ndim == 3:
            image = cv2.cvtColor(image, cv2.COLOR_RGB2GRAY)
        if not cv2.imwrite(str(self._staging / name), image):
            raise OSError(f"{self._staging / name}: cannot write PNG")
        record: dict[str, Any] = {"index": index, "file": name, "t": float(t)}
        if self.world is not None:
            if data is None:
                raise ValueError("SequenceWriter.add: the ground truth needs the MjData rendered")
            record.update(self.world.truth(frame, data, camera_body))
        self._frames.append(record)
        self._stamps.append((name, float(t)))
        return record

    def close(self) -> Path:
        """Writes the camera, stamps and ground truth, and moves the sequence into place."""
        if self._staging is None:
            return self.directory
        staging = self._staging
        (staging / "camera.xml").write_text(camera_xml(self.camera))
        (staging / "tracker.xml").write_text(tracker_xml(self.camera))
        (staging / "timestamps.txt").write_text(
            "# frame file, seconds\n" + "".join(f"{n} {t!r}\n" for n, t in self._stamps)
        )
        truth = {
            "format": "vigil.sequence-truth",
            "version": 1,
            "pixels": "vigil's pixel-centre convention: (0, 0) is the centre of the top-left pixel",
            "poses": "4x4 row-major; camera_pose is world_T_optical (x right, y down, z forward)",
            "camera": self.camera.to_dict(),
            "frames": self._frames,
        }
        with open(staging / "ground_truth.json", "w") as f:
            json.dump(truth, f, indent=1)
            f.write("\n")
        if self.directory.exists():
            self.directory.rmdir()  # empty, checked on opening
        os.rename(staging, self.directory)
        self._staging = None
        return self.directory

    def abort(self) -> None:
        """Drops everything written so far."""
        if self._staging is not None:
            shutil.rmtree(self._staging, ignore_errors=True)
            self._staging = None

    def __enter__(self) -> Self:
        return self

    def __exit__(self, exc_type, *exc: object) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()
