"""What ``vigil simulate`` only records, beside the loop: the per-frame ground truth
(``World.truth``), the body against the planner's disc every control tick
(``clearance.BodyMonitor``), the recorded sequence (``--frames``), ``camera.mp4`` (the head
camera with its overlay), ``outside.mp4`` (a chase view with the plan drawn on the floor) and
the Rerun recording.

:class:`Recorder` does the work; :class:`Worker` runs it in a process of its own (the
``spawn`` start method: MuJoCo's GL contexts must not be forked) fed through a bounded queue,
so a slow recording slows the loop and nothing is dropped; :class:`Inline` runs it in the
loop's process (the same records, for tests that patch the ground truth). The loop sends one
message per head-camera frame: the control ticks since the previous frame (their time,
configuration and guiding landmark) and the frame (its stamp, image, camera pose and the
loop's record). At the end the recorder hands back what ``frames.json``, ``metrics.json`` and
``plots.png`` need: the ground truth per frame, the body monitor's summary and series, and the
seconds it spent per piece.
"""

from __future__ import annotations

import contextlib
import itertools
import math
import multiprocessing
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from vigil import clearance

HEAD_CAMERA = "head_camera"
QUEUE_FRAMES = 16
"""Messages (head-camera frames) in flight to the worker before the loop waits."""
PIECES = (
    "truth",
    "body",
    "sequence",
    "overlay",
    "camera_encode",
    "outside_render",
    "outside_encode",
    "rerun",
)
"""The recorder's pieces in ``time_per_stage.recording`` (wall seconds in the recorder), with
``cpu``: its CPU seconds (in the worker: the worker process's, every thread)."""


@dataclass(frozen=True)
class Setup:
    """Everything the recorder needs to rebuild the world and open its outputs (picklable)."""

    scene_path: str
    start: tuple[float, float, float]
    occluder: tuple[float, float] | None
    staging: str
    names: list[str]
    size: tuple[int, int]
    """The head camera's image (width, height)."""
    plan: dict[str, Any]
    """The plan's ``samples`` and ``footprints`` (``plan.json``)."""
    radius: float
    camera_hz: float
    outside_hz: float
    outside_size: tuple[int, int]
    videos: bool
    rerun: bool
    frames: bool
    path_landmark: list[int] = field(default_factory=list)
    dynamics: bool = False
    """The world is dynamic mode's (``world.build(dynamics=True)``)."""
    patches: list[tuple[float, float, float, float, float]] = field(default_factory=list)
    """Floor patches (x0, y0, x1, y1, friction): ``world.FloorPatch``."""
    pushes: list[tuple[float, float, float, float, float]] = field(default_factory=list)
    """Dynamic mode's pushes on the pelvis, (t, fx, fy, fz, duration): drawn in the outside
    view."""


def record_truth(truth: dict[str, Any], k: int) -> dict[str, Any]:
    """A frame's ``truth`` and ``camera_pose`` for ``frames.json`` from ``World.truth``, with
    landmark ``k`` guiding."""
    gt = truth["landmarks"][k]
    face = _front_face(gt)
    every_visible = [bool(lm["visible"]) for lm in truth["landmarks"]]
    return {
        "truth": {
            "any_visible": any(every_visible),
            "landmarks_visible": every_visible,
            "visible": bool(face["visible"]) if face else False,
            "corners": face["corners"] if face else None,
            "inside": bool(face["inside"]) if face else False,
            "unoccluded": face["unoccluded"] if face else None,
            "size_px": face["size_px"] if face else None,
            "incidence_deg": face["incidence_deg"] if face else None,
        },
        "camera_pose": truth["camera_pose"],
    }


def _yaw(q: np.ndarray) -> float:
    """Heading of the floating base from its quaternion (w, x, y, z) in qpos[3:7]."""
    w, x, y, z = q[3:7]
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def _front_face(gt: dict[str, Any]) -> dict[str, Any] | None:
    faces = gt.get("faces") or []
    for f in faces:
        if f.get("visible"):
            return f
    return faces[0] if faces else None


class RecordingError(Exception):
    """The recorder failed: ``path`` (a file, or None) and ``reason`` (the OS's, or the
    exception's text)."""

    def __init__(self, path: str | None, reason: str, kind: str = "OSError"):
        super().__init__(f"{path}: {reason}" if path else reason)
        self.path, self.reason, self.kind = path, reason, kind


class Recorder:
    """Does the recording of one run (in the worker or inline)."""

    def __init__(self, setup: Setup):
        import mujoco

        from vigil import render, world

        self.setup = setup
        self.mj = mujoco
        self.times = dict.fromkeys(PIECES, 0.0)
        self._cpu0 = time.process_time()
        self.w = world.build(
            Path(setup.scene_path),
            start=setup.start,
            occluder=setup.occluder is not None,
            dynamics=setup.dynamics,
            patches=[world.FloorPatch(*p) for p in setup.patches],
        )
        self.landmarks = self.w.scene["landmarks"]
        self.data = mujoco.MjData(self.w.model)
        xy = np.array([[s["x"], s["y"]] for s in setup.plan["samples"]], float)
        self.body = clearance.BodyMonitor(
            self.w, HEAD_CAMERA, setup.radius, xy, np.asarray(setup.path_landmark, int)
        )
        self.truths: list[dict[str, Any]] = []
        self.staging = Path(setup.staging)
        self.seq = None
        self.cam_video = self.out_video = None
        self.outside = None
        self.rr = None
        if setup.videos:
            from vigil.video import VideoWriter

            # ultrafast: x264 at a third of veryfast's time per frame, the files a little larger;
            # one thread: the worker has one core, and x264's threads only contend for it
            self.cam_video = VideoWriter(
                self.staging / "camera.mp4",
                fps=setup.camera_hz,
                preset="ultrafast",
                threads=1,
                make_parent=False,
            )
            self.out_video = VideoWriter(
                self.staging / "outside.mp4",
                fps=setup.outside_hz,
                preset="ultrafast",
                threads=1,
                make_parent=False,
            )
            self.outside = _OutsideView(self.w, setup)
        self.outside_clock = None
        if setup.rerun:
            self.rr = Rerun(self.staging / "run.rrd", self.w.scene, setup.plan)
        self._render = render

    # --- per message -------------------------------------------------------------------

    def handle(self, msg: dict[str, Any]) -> None:
        if self.outside_clock is None and "dt" in msg:
            from vigil.simulate import _Clock

            self.outside_clock = _Clock(self.setup.outside_hz, msg["dt"])
        ticks = msg.get("ticks")
        if ticks is not None:
            self.ticks(*ticks)
        if msg.get("frame") is not None:
            self.frame(msg["frame"])

    def ticks(self, t: np.ndarray, q: np.ndarray, k: np.ndarray) -> None:
        with self._writing():
            self._ticks(t, q, k)

    def _ticks(self, t: np.ndarray, q: np.ndarray, k: np.ndarray) -> None:
        self._output = None
        for ti, qi, ki in zip(t, q, k, strict=True):
            t1 = time.perf_counter()
            self.body.update(float(ti), qi, int(ki))
            self.times["body"] += time.perf_counter() - t1
            if self.outside is not None:
                stamp = self.outside_clock.due(float(ti))
                if stamp is not None:
                    self._outside_frame(float(ti), stamp, qi, int(ki))

    def _state(self, t: float, q: np.ndarray, k: int, data) -> None:
        """``data`` at tick time ``t``, configuration ``q``, landmark ``k`` guiding: the
        state the loop rendered (the occluder placed as the loop placed it)."""
        mj = self.mj
        data.qpos[:] = q
        mj.mj_kinematics(self.w.model, data)
        mj.mj_comPos(self.w.model, data)
        mj.mj_camlight(self.w.model, data)
        if self.setup.occluder is not None:
            from vigil.simulate import _move_occluder

            _move_occluder(self.w, data, self.setup.occluder, t, self.landmarks[k])

    def frame(self, f: dict[str, Any]) -> None:
        with self._writing():
            self._frame(f)

    @contextlib.contextmanager
    def _writing(self):
        """A failure of an output named by the output's final name (what the user gets) with
        the OS's reason."""
        self._output: Path | None = None
        try:
            yield
        except Exception as err:
            if self._output is None or not (isinstance(err, OSError) or _is_av_error(err)):
                raise
            reason = getattr(err, "strerror", None) or str(err)
            raise OSError(getattr(err, "errno", None), reason, str(self._output)) from err

    def _frame(self, f: dict[str, Any]) -> None:
        times = self.times
        t1 = time.perf_counter()
        self._state(f["tick_t"], f["q"], f["k"], self.data)
        image = f["image"]
        frame = self._render.CameraFrame(
            image=image,
            rotation=f["rotation"],
            position=f["position"],
            fovy=f["fovy"],
            width=image.shape[1],
            height=image.shape[0],
        )
        truth = self.w.truth(frame, self.data)
        record = {**f["record"], **record_truth(truth, f["k"])}
        self.truths.append({"truth": record["truth"], "camera_pose": record["camera_pose"]})
        t2 = time.perf_counter()
        times["truth"] += t2 - t1
        if self.setup.frames:
            from vigil import world

            self._output = self.staging / "sequence"
            if self.seq is None:
                if not self.staging.is_dir():  # the writer would make it again
                    raise FileNotFoundError(
                        2, "the folder being written disappeared", str(self.staging)
                    )
                self.seq = world.SequenceWriter(
                    self.staging / "sequence", frame.intrinsics(), world=self.w
                )
            self.seq.add(frame, record["t"], self.data)
            t3 = time.perf_counter()
            times["sequence"] += t3 - t2
            t2 = t3
        if self.cam_video is not None:
            from vigil.simulate import _camera_overlay

            img = _camera_overlay(image, record, frame.intrinsics(), self.setup.names[f["k"]])
            t3 = time.perf_counter()
            times["overlay"] += t3 - t2
            self._output = self.cam_video.path
            self.cam_video.write(img)
            t2 = time.perf_counter()
            times["camera_encode"] += t2 - t3
        if self.rr is not None:
            self._output = self.rr.path
            self.rr.frame(record["t"], f["q"], frame, image, record)
            times["rerun"] += time.perf_counter() - t2

    def _outside_frame(self, t: float, stamp: float, q: np.ndarray, k: int) -> None:
        t1 = time.perf_counter()
        data = self.outside.data
        self._state(t, q, k, data)
        image = self.outside.draw(stamp, k)
        t2 = time.perf_counter()
        self.times["outside_render"] += t2 - t1
        self._output = self.out_video.path
        self.out_video.write(image)
        self._output = None
        self.times["outside_encode"] += time.perf_counter() - t2

    # --- the end -------------------------------------------------------------------------

    def finish(self) -> dict[str, Any]:
        """Closes every output (renamed to its final name) and returns the records."""
        with self._writing():
            self._finish()
        self.close()
        b = self.body
        return {
            "truths": self.truths,
            "body": {
                "summary": b.summary(),
                "t": list(b.t),
                "clearance": list(b.clearance),
                "reach": list(b.reach),
                "radius": b.radius,
            },
            "times": {**self.times, "cpu": time.process_time() - self._cpu0},
        }

    def _finish(self) -> None:
        t1 = time.perf_counter()
        for v in (self.cam_video, self.out_video):
            if v is not None:
                self._output = v.path
                v.close()
        t2 = time.perf_counter()
        self.times["camera_encode"] += t2 - t1
        if self.seq is not None:
            self._output = self.staging / "sequence"
            self.seq.close()
            t3 = time.perf_counter()
            self.times["sequence"] += t3 - t2
            t2 = t3
        if self.rr is not None:
            self._output = self.rr.path
            self.rr.close()
            self.times["rerun"] += time.perf_counter() - t2
        self._output = None

    def abort(self) -> None:
        """Drops the outputs not complete (no file is left under its final name)."""
        for v in (self.cam_video, self.out_video):
            if v is not None:
                with contextlib.suppress(Exception):  # its folder may be gone already
                    v.abort()
        if self.seq is not None:
            self.seq.abort()
        if self.rr is not None:
            self.rr.abort()
        self.close()

    def close(self) -> None:
        if self.outside is not None:
            self.outside.close()
            self.outside = None
        self.w.close()


class _OutsideView:
    """``outside.mp4``'s view: a chase camera behind and above the robot, to its right, that
    follows its heading smoothed over :attr:`FOLLOW` seconds and looks ahead of it, with the
    plan drawn on the floor (the path, and the footprints coloured by foot: left blue, right
    red), the gaze ray from the head camera to the guiding landmark, every landmark marked
    (the guiding one in green, the others in grey) and the time and guiding landmark written
    in the corner. Reflections and the skybox are not drawn (cheaper, and not needed)."""

    BEHIND, SIDE, HEIGHT, AHEAD = 3.2, 1.1, 2.5, 1.2
    """Where the camera rides (metres behind, to the right of and above the pelvis's floor
    point) and how far ahead of the robot it looks."""
    FOLLOW = 1.0
    """Time constant (seconds) of the camera's heading following the robot's."""
    SLICES = (12, 8)
    """Slices and stacks of the round geoms as this view draws them (MuJoCo's default 28,
    16)."""
    DRAWN = 8.0
    """The path is drawn within this distance (metres) of the robot; the footprints and the
    floor grid within ``NEAR`` (each decoration costs the renderer)."""
    NEAR = 5.0
    PATH_RGBA = (1.0, 0.55, 0.0, 1.0)
    FOOT_RGBA: ClassVar[dict[str, tuple]] = {
        "left": (0.2, 0.45, 1.0, 1.0),
        "right": (1.0, 0.25, 0.25, 1.0),
    }
    GAZE_RGBA = (1.0, 0.9, 0.0, 1.0)
    PUSH_RGBA = (0.9, 0.1, 0.9, 1.0)
    PUSH_SCALE = 1.0 / 100.0
    """Length of a push's arrow, metres per newton."""
    PUSH_SHOWN = 0.4
    """A push's arrow stays this long at least (seconds; a 0.1 s push lasts one outside frame
    at 10 fps)."""
    GUIDING_RGBA = (0.1, 0.95, 0.2, 1.0)
    OTHER_RGBA = (0.6, 0.6, 0.6, 1.0)

    def __init__(self, w, setup: Setup):
        import mujoco

        from vigil import render

        self.mj = mujoco
        self.w = w
        self.setup = setup
        self.size = setup.outside_size
        # the recorder's own model: coarser round geoms for this view alone (a third of its
        # rendering time with llvmpipe; the geometry the ground truth casts rays on is exact)
        w.model.vis.quality.numslices, w.model.vis.quality.numstacks = self.SLICES
        self.renderer = render.Renderer(w.model, mujoco.MjData(w.model), offsamples=0)
        self.data = self.renderer.data
        self.cam = self.renderer.camera_id(_observer())
        self.head = w.model.camera(HEAD_CAMERA).id
        self.heading: float | None = None
        self.last: float | None = None
        self.floor = self._floor_geoms(setup.plan)
        self.floor_geom = w.model.geom("floor").id if _has_geom(w.model, "floor") else -1
        self.landmarks = [np.asarray(lm.position, float) for lm in w.landmarks]
        self.pelvis = w.root_body()

    def _floor_geoms(self, plan: dict[str, Any]) -> list[tuple]:
        """(type, size, pos, mat, rgba) or ("line", width, a, b, rgba) of the plan's path
        (samples at least 20 cm apart) and footprints."""
        mj = self.mj
        out: list[tuple] = []
        xy = np.array([[s["x"], s["y"]] for s in plan["samples"]], float)
        keep = [xy[0]]
        for p in xy[1:]:
            if np.linalg.norm(p - keep[-1]) >= 0.2:
                keep.append(p)
        if len(keep) == 1 or np.linalg.norm(xy[-1] - keep[-1]) > 0:
            keep.append(xy[-1])
        for a, b in itertools.pairwise(keep):
            if np.linalg.norm(b - a) > 1e-6:
                out.append(("line", 4.0, [*a, 0.02], [*b, 0.02], self.PATH_RGBA))
        for f in plan["footprints"]:
            c, s_ = math.cos(f["theta"]), math.sin(f["theta"])
            mat = np.array([[c, -s_, 0.0], [s_, c, 0.0], [0.0, 0.0, 1.0]]).ravel()
            rgba = self.FOOT_RGBA.get(f["foot"], (0.8, 0.8, 0.8, 1.0))
            size = [0.115, 0.06, 0.003]
            out.append((mj.mjtGeom.mjGEOM_BOX, size, [f["x"], f["y"], 0.006], mat, rgba))
        return out

    def _add(self, scn, kind, size, pos, mat, rgba) -> None:
        if scn.ngeom >= scn.maxgeom:
            return
        g = scn.geoms[scn.ngeom]
        self.mj.mjv_initGeom(
            g,
            kind,
            np.asarray(size, float),
            np.asarray(pos, float),
            np.asarray(mat, float),
            np.asarray(rgba, np.float32),
        )
        scn.ngeom += 1

    def _connect(self, scn, width, a, b, rgba, kind=None) -> None:
        if scn.ngeom >= scn.maxgeom:
            return
        mj = self.mj
        kind = mj.mjtGeom.mjGEOM_CAPSULE if kind is None else kind
        g = scn.geoms[scn.ngeom]
        mj.mjv_initGeom(
            g,
            kind,
            np.zeros(3),
            np.zeros(3),
            np.eye(3).ravel(),
            np.asarray(rgba, np.float32),
        )
        mj.mjv_connector(g, kind, width, np.asarray(a, float), np.asarray(b, float))
        scn.ngeom += 1

    GRID_RGBA = (0.45, 0.45, 0.45, 1.0)
    FLOOR_RGBA = (0.78, 0.78, 0.76, 1.0)

    def _plain_floor(self, scn, here: np.ndarray) -> None:
        """The floor drawn without its texture (half the view's rendering time on a CPU) and
        a 1 m grid of lines around the robot instead."""
        mj = self.mj
        for i in range(scn.ngeom):
            g = scn.geoms[i]
            if g.objtype == mj.mjtObj.mjOBJ_GEOM and g.objid == self.floor_geom:
                g.matid = -1
                g.rgba[:] = self.FLOOR_RGBA
        if self.floor_geom < 0:
            return
        centre = self.w.model.geom_pos[self.floor_geom][:2]
        half = self.w.model.geom_size[self.floor_geom][:2]
        lo = np.maximum(centre - half, here - self.NEAR)
        hi = np.minimum(centre + half, here + self.NEAR)
        line = mj.mjtGeom.mjGEOM_LINE
        for x in range(math.ceil(lo[0]), math.floor(hi[0]) + 1):
            self._connect(scn, 1.0, [x, lo[1], 0.003], [x, hi[1], 0.003], self.GRID_RGBA, line)
        for y in range(math.ceil(lo[1]), math.floor(hi[1]) + 1):
            self._connect(scn, 1.0, [lo[0], y, 0.003], [hi[0], y, 0.003], self.GRID_RGBA, line)

    def _place(self, stamp: float) -> None:
        q = self.data.qpos
        yaw = _yaw(q)
        if self.heading is None:
            self.heading = yaw
        else:
            gain = min(1.0, (stamp - self.last) / self.FOLLOW)
            self.heading += gain * ((yaw - self.heading + math.pi) % (2 * math.pi) - math.pi)
        self.last = stamp
        h = self.heading
        ahead = np.array([math.cos(h), math.sin(h)])
        right = np.array([ahead[1], -ahead[0]])
        base = np.asarray(q[:2], float)
        eye = base - self.BEHIND * ahead + self.SIDE * right
        target = base + self.AHEAD * ahead
        self.w.place_observer(self.data, [*eye, self.HEIGHT], [*target, 0.6])

    def draw(self, stamp: float, k: int) -> np.ndarray:
        import cv2

        mj = self.mj
        self._place(stamp)
        width, height = self.size
        ctx = self.renderer._context(width, height)
        ctx.scene.flags[mj.mjtRndFlag.mjRND_REFLECTION] = False
        ctx.scene.flags[mj.mjtRndFlag.mjRND_SKYBOX] = False
        ctx.update_scene(self.data, self.cam, self.renderer.option)
        scn = ctx.scene
        here = np.asarray(self.data.qpos[:2], float)
        self._plain_floor(scn, here)
        for g in self.floor:
            # only what the camera can make out: each decoration costs the renderer
            reach = self.DRAWN if g[0] == "line" else self.NEAR
            if np.hypot(g[2][0] - here[0], g[2][1] - here[1]) > reach:
                continue
            if g[0] == "line":
                self._connect(scn, *g[1:], kind=mj.mjtGeom.mjGEOM_LINE)
            else:
                self._add(scn, *g)
        for i, p in enumerate(self.landmarks):
            guiding = i == k
            rgba = self.GUIDING_RGBA if guiding else self.OTHER_RGBA
            r = 0.16 if guiding else 0.11
            top = [p[0], p[1], p[2] + 0.75]
            self._add(scn, mj.mjtGeom.mjGEOM_SPHERE, [r, 0, 0], top, np.eye(3).ravel(), rgba)
            self._connect(scn, 4.0 if guiding else 2.0, p, top, rgba, kind=mj.mjtGeom.mjGEOM_LINE)
        self._connect(
            scn, 0.012, self.data.cam_xpos[self.head].copy(), self.landmarks[k], self.GAZE_RGBA
        )
        pushed = self._push(scn, stamp)
        image = np.ascontiguousarray(ctx.render())
        text = f"t {stamp:5.1f} s   guiding: {self.setup.names[k]}" + pushed
        cv2.putText(image, text, (8, 20), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 3)
        cv2.putText(image, text, (8, 20), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1)
        return image

    def _push(self, scn, stamp: float) -> str:
        """The pushes acting at ``stamp`` as an arrow ending at the pelvis (its length ∝ the
        force); their label for the corner text."""
        force = np.zeros(3)
        for t, fx, fy, fz, duration in self.setup.pushes:
            if t <= stamp < t + max(duration, self.PUSH_SHOWN):
                force += (fx, fy, fz)
        size = float(np.linalg.norm(force))
        if size == 0.0:
            return ""
        tip = self.data.xpos[self.pelvis].copy()
        tail = tip - force * self.PUSH_SCALE
        self._connect(scn, 0.05, tail, tip, self.PUSH_RGBA, kind=self.mj.mjtGeom.mjGEOM_ARROW)
        return f"   push {size:.0f} N"

    def close(self) -> None:
        self.renderer.close()


def _has_geom(model, name: str) -> bool:
    import mujoco

    return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name) >= 0


def _observer() -> str:
    from vigil import world

    return world.OBSERVER


class Rerun:
    """The Rerun recording of a run (robot base path, camera frustum and image, plan,
    footprints, errors over time), written to a temporary name and renamed to ``path`` on
    :meth:`close`."""

    def __init__(self, path: Path, scene: dict[str, Any], plan: dict[str, Any]):
        import rerun as rr

        self.rr = rr
        self.path = Path(path)
        self.tmp = self.path.with_name(f".{self.path.stem}.partial{self.path.suffix}")
        self.rec = rr.RecordingStream("vigil-simulate")
        rec = self.rec
        # a memory sink drained into the file from here: a failed write raises (a file sink
        # would only log it from Rerun's own thread)
        self.memory = rec.memory_recording()
        try:
            self.file = open(self.tmp, "wb")  # noqa: SIM115 - closed by close() or abort()
        except OSError as err:  # named as the user will look for it
            raise OSError(err.errno, err.strerror, str(self.path)) from err
        xy = np.array([[s["x"], s["y"], 0.01] for s in plan["samples"]])
        rec.log("world/plan", rr.LineStrips3D([xy], colors=[[255, 140, 0]]), static=True)
        feet = np.array([[f["x"], f["y"], 0.0] for f in plan["footprints"]])
        rec.log("world/footprints", rr.Points3D(feet, radii=0.03), static=True)
        for ob in scene["obstacles"]:
            p = np.array(ob["polygon"])
            ring = np.c_[np.vstack([p, p[:1]]), np.zeros(len(p) + 1)]
            rec.log(
                f"world/obstacles/{len(ring)}_{p[0][0]:.2f}", rr.LineStrips3D([ring]), static=True
            )
        pos = np.array([lm["position"] for lm in scene["landmarks"]])
        rec.log(
            "world/landmarks",
            rr.Points3D(pos, labels=[lm["name"] for lm in scene["landmarks"]], radii=0.08),
            static=True,
        )
        self._base: list[list[float]] = []
        self._t: list[float] = []
        self._scalars: list[tuple[float, float, float, float]] = []
        self._pinhole = None
        self._pending: list[tuple[float, np.ndarray, np.ndarray, np.ndarray]] = []

    TRAIL_EVERY = 30
    """Every this many frames (and at the end) the camera poses and images are sent as
    columns and the walked path as a line; the pelvis's positions, the errors and the in-view
    flags are sent as columns at the end."""
    JPEG_QUALITY = 90

    def frame(self, t, q, frame, image, record) -> None:
        import cv2

        rr, rec = self.rr, self.rec
        rec.set_time("sim_time", duration=t)
        self._base.append([float(q[0]), float(q[1]), float(q[2])])
        truth = record["truth"]
        self._t.append(t)
        self._scalars.append(
            (
                np.nan if record["error_norm"] is None else record["error_norm"],
                float(truth["any_visible"]),
                float(truth["visible"]),
                float(truth["visible"] and record["detected"]),
            )
        )
        if self._pinhole is None:
            cam = frame.intrinsics().to_dict()
            self._pinhole = rr.Pinhole(
                resolution=[frame.width, frame.height],
                focal_length=[cam["px"], cam["py"]],
                # Rerun counts pixels from the top-left pixel's corner, vigil from its centre
                principal_point=[cam["u0"] + 0.5, cam["v0"] + 0.5],
            )
            rec.log("world/head_camera/image", self._pinhole, static=True)
        # the grey image as JPEG: a fraction of the raw image's bytes to log and store
        ok, jpeg = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, self.JPEG_QUALITY])
        if not ok:
            raise OSError(f"{self.tmp}: cannot encode frame {len(self._base) - 1} as JPEG")
        self._pending.append((t, np.array(frame.position), np.array(frame.rotation), jpeg))
        if len(self._pending) >= self.TRAIL_EVERY:
            self._send_pending()
            rec.log("world/robot_path", rr.LineStrips3D([np.array(self._base)]))
            self._drain()

    def _send_pending(self) -> None:
        """The camera poses and images of the frames since the last call, as columns (one
        message each instead of one per frame)."""
        if not self._pending:
            return
        rr, rec = self.rr, self.rec
        t, pos, rot, jpeg = zip(*self._pending, strict=True)
        index = [rr.TimeColumn("sim_time", duration=np.array(t))]
        rec.send_columns(
            "world/head_camera",
            indexes=index,
            columns=rr.Transform3D.columns(translation=np.array(pos), mat3x3=np.array(rot)),
        )
        rec.send_columns(
            "world/head_camera/image",
            indexes=index,
            columns=rr.EncodedImage.columns(
                blob=[j.tobytes() for j in jpeg], media_type=["image/jpeg"] * len(jpeg)
            ),
        )
        self._pending = []

    def _columns(self) -> None:
        """The per-frame series, as columns: the pelvis, the visual error (frames with one)
        and the in-view flags."""
        rr, rec = self.rr, self.rec
        t = np.array(self._t)
        rows = np.array(self._scalars, float)
        time_of = lambda mask: [rr.TimeColumn("sim_time", duration=t[mask])]
        every = np.ones(len(t), bool)
        rec.send_columns(
            "world/robot_base",
            indexes=time_of(every),
            columns=rr.Points3D.columns(positions=np.array(self._base), radii=[0.05] * len(t)),
        )
        has = ~np.isnan(rows[:, 0])
        rec.send_columns(
            "errors/visual", indexes=time_of(has), columns=rr.Scalars.columns(scalars=rows[has, 0])
        )
        for j, name in enumerate(("any", "guiding", "guiding_detected"), start=1):
            rec.send_columns(
                f"in_view/{name}",
                indexes=time_of(every),
                columns=rr.Scalars.columns(scalars=rows[:, j]),
            )

    def _drain(self) -> None:
        """Appends what was logged since the last drain to the file (Rerun reads the
        concatenated streams as one recording)."""
        self.file.write(self.memory.drain_as_bytes())
        self.file.flush()

    def close(self) -> None:
        if self._base:
            self._send_pending()
            self.rec.log("world/robot_path", self.rr.LineStrips3D([np.array(self._base)]))
            self._columns()
        self.rec.flush()
        self._drain()
        self.file.close()
        self.rec.disconnect()
        os.replace(self.tmp, self.path)

    def abort(self) -> None:
        try:
            with contextlib.suppress(OSError):
                self.file.close()
            self.memory.drain_as_bytes()  # dropped here, not with a warning by Rerun
            self.rec.disconnect()
        finally:
            self.tmp.unlink(missing_ok=True)


# --- running it ------------------------------------------------------------------------------


def _is_av_error(err: BaseException) -> bool:
    return type(err).__module__.startswith("av")


def _describe(err: BaseException) -> tuple[str | None, str, str]:
    """(path, reason, kind) of an exception, the OS's reason for an OSError."""
    if isinstance(err, OSError):
        reason = err.strerror or str(err)
        return (None if err.filename is None else str(err.filename)), reason, "OSError"
    return None, f"{type(err).__name__}: {err}", type(err).__name__


def _serve(setup: Setup, inbox, slots, free, outbox) -> None:
    """The worker process: builds the recorder, handles messages until ``finish`` (sends the
    records back) or ``abort``; any error is sent back at once and ends the worker. ``inbox``
    is the receiving end of the loop's pipe, ``slots`` the shared image buffer and ``free``
    the semaphore released once per message handled (:class:`Worker`)."""
    os.environ.setdefault("LP_NUM_THREADS", "1")  # llvmpipe: this process has one core
    rec = None
    try:
        images = None if slots is None else _slot_images(slots, setup.size)
        rec = Recorder(setup)
        while True:
            msg = inbox.recv()
            if msg == "finish":
                outbox.send(("done", rec.finish()))
                return
            if msg == "abort":
                rec.abort()
                return
            frame = msg.get("frame")
            if frame is not None and isinstance(frame["image"], int):
                frame["image"] = images[frame["image"]].copy()
            free.release()  # the slot is copied out: the loop may reuse it
            rec.handle(msg)
    except BaseException as err:  # noqa: BLE001 - every failure goes back to the loop
        if rec is not None:
            with contextlib.suppress(BaseException):
                rec.abort()
        with contextlib.suppress(BaseException):  # else the loop sees the worker gone
            outbox.send(("error", _describe(err)))


def _slot_images(slots, size: tuple[int, int]) -> np.ndarray:
    width, height = size
    return np.frombuffer(slots, dtype=np.uint8).reshape(-1, height, width)


class Worker:
    """The recorder in a process of its own. Messages go through a pipe, at most ``depth``
    of them not yet taken by the worker (a semaphore: :meth:`put` blocks while they are,
    the time spent is :attr:`waited`); the head camera's images go through shared memory, one
    slot per message in flight, so that only small messages are pickled. :meth:`put` raises
    :class:`RecordingError` as soon as the worker has failed."""

    POLL = 0.2

    def __init__(self, setup: Setup, depth: int = QUEUE_FRAMES):
        ctx = multiprocessing.get_context("spawn")
        width, height = setup.size
        self.free = ctx.Semaphore(depth)
        # a slot is rewritten only once its message was taken: depth + 1 slots are enough
        try:
            self.slots = ctx.RawArray("B", (depth + 1) * width * height)
            self.images = _slot_images(self.slots, setup.size)
        except OSError:  # no room for the shared buffer (a file-size limit): images pickled
            self.slots, self.images = None, None
        self._next = 0
        inbox, self.inbox = ctx.Pipe(duplex=False)
        self.results, outbox = ctx.Pipe(duplex=False)
        self.proc = ctx.Process(
            target=_serve,
            args=(setup, inbox, self.slots, self.free, outbox),
            name="vigil-recording",
            daemon=True,
        )
        self.proc.start()
        inbox.close()
        outbox.close()
        self.waited = 0.0
        self._done: dict[str, Any] | None = None

    def _check(self) -> None:
        if self.results.poll():
            try:
                kind, payload = self.results.recv()
            except EOFError:
                kind, payload = "gone", None
            if kind == "error":
                path, reason, what = payload
                raise RecordingError(path, reason, what)
            if kind == "done":
                self._done = payload
                return
            raise RecordingError(None, "the recording worker stopped without a word")
        if not self.proc.is_alive():
            raise RecordingError(
                None, f"the recording worker ended (exit code {self.proc.exitcode})"
            )

    def _send(self, msg: dict[str, Any] | str) -> None:
        try:
            self.inbox.send(msg)
        except OSError:  # the worker is gone: say why
            self._check()
            raise

    def put(self, msg: dict[str, Any] | str) -> None:
        self._check()
        t0 = time.perf_counter()
        while not self.free.acquire(timeout=self.POLL):
            self._check()
        self.waited += time.perf_counter() - t0
        frame = msg.get("frame") if isinstance(msg, dict) else None
        if (
            frame is not None
            and self.images is not None
            and frame["image"].shape == self.images.shape[1:]
        ):
            slot = self._next
            self._next = (slot + 1) % len(self.images)
            self.images[slot] = frame["image"]
            msg = {**msg, "frame": {**frame, "image": slot}}
        self._send(msg)

    def finish(self) -> dict[str, Any]:
        self._check()
        self._send("finish")
        t0 = time.perf_counter()
        while self._done is None:
            if not self.results.poll(self.POLL):
                if not self.proc.is_alive():
                    self._check()
                    raise RecordingError(None, "the recording worker ended without its records")
                continue
            self._check()
        self.waited += time.perf_counter() - t0
        self.proc.join(timeout=30)
        return self._done

    def abort(self) -> None:
        """Stops the worker (its outputs not complete are removed)."""
        if self.proc.is_alive():
            with contextlib.suppress(OSError):
                self.inbox.send("abort")
            self.proc.join(timeout=10)
        if self.proc.is_alive():
            self.proc.terminate()
            self.proc.join(timeout=5)
        self.inbox.close()


class Inline:
    """The recorder in the loop's process (same interface as :class:`Worker`)."""

    def __init__(self, setup: Setup):
        self.rec = Recorder(setup)
        self.waited = 0.0

    def put(self, msg: dict[str, Any] | str) -> None:
        try:
            self.rec.handle(msg)
        except OSError as err:
            path, reason, what = _describe(err)
            raise RecordingError(path, reason, what) from err

    def finish(self) -> dict[str, Any]:
        try:
            return self.rec.finish()
        except OSError as err:
            path, reason, what = _describe(err)
            raise RecordingError(path, reason, what) from err

    def abort(self) -> None:
        self.rec.abort()


def start(setup: Setup, in_process: bool = False) -> Worker | Inline:
    return Inline(setup) if in_process else Worker(setup)
