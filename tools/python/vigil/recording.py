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
import multiprocessing
import os
import queue
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

HEAD_CAMERA = "head_camera"
QUEUE_FRAMES = 16
"""Messages (head-camera frames) the queue to the worker holds before the loop waits."""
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


class Clock:
    """Frames at t_k = k / hz on a loop of ``dt`` ticks: :meth:`due` at tick time ``t`` returns
    the t_k in [t, t + dt) (the frame is drawn from the state of tick t and stamped t_k), or
    None; at most one per tick since hz <= 1 / dt. Call it on every tick, in order."""

    def __init__(self, hz: float, dt: float):
        if not (hz > 0 and dt > 0 and hz * dt <= 1.0 + 1e-12):
            raise ValueError(f"clock: need 0 < hz <= 1/dt, got hz={hz}, dt={dt}")
        self.hz, self.dt = float(hz), float(dt)
        self.k = 0

    def due(self, t: float) -> float | None:
        t_k = self.k / self.hz
        if t_k < t + self.dt - 1e-9 * self.dt:
            self.k += 1
            return t_k
        return None


@dataclass(frozen=True)
class Setup:
    """Everything the recorder needs to rebuild the world and open its outputs (picklable)."""

    scene_path: str
    start: tuple[float, float, float]
    occluder: tuple[float, float] | None
    staging: str
    names: list[str]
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
            "unoccluded": bool(face["unoccluded"]) if face else False,
            "size_px": face["size_px"] if face else None,
            "incidence_deg": face["incidence_deg"] if face else None,
        },
        "camera_pose": truth["camera_pose"],
    }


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

        from vigil import clearance, render, world

        self.setup = setup
        self.mj = mujoco
        self.times = dict.fromkeys(PIECES, 0.0)
        self.w = world.build(
            Path(setup.scene_path), start=setup.start, occluder=setup.occluder is not None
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

            # ultrafast: x264 at a third of veryfast's time per frame, the files a little larger
            self.cam_video = VideoWriter(
                self.staging / "camera.mp4", fps=setup.camera_hz, preset="ultrafast"
            )
            self.out_video = VideoWriter(
                self.staging / "outside.mp4", fps=setup.outside_hz, preset="ultrafast"
            )
            self.outside = _OutsideView(self.w, setup)
        self.outside_clock: Clock | None = None
        if setup.rerun:
            self.rr = Rerun(self.staging / "run.rrd", self.w.scene, setup.plan)
        self._render = render

    # --- per message -------------------------------------------------------------------

    def handle(self, msg: dict[str, Any]) -> None:
        if self.outside_clock is None and "dt" in msg:
            self.outside_clock = Clock(self.setup.outside_hz, msg["dt"])
        ticks = msg.get("ticks")
        if ticks is not None:
            self.ticks(*ticks)
        if msg.get("frame") is not None:
            self.frame(msg["frame"])

    def ticks(self, t: np.ndarray, q: np.ndarray, k: np.ndarray) -> None:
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

            if self.seq is None:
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
            self.cam_video.write(img)
            t2 = time.perf_counter()
            times["camera_encode"] += t2 - t3
        if self.rr is not None:
            self.rr.frame(record["t"], f["q"], frame, image, record)
            times["rerun"] += time.perf_counter() - t2

    def _outside_frame(self, t: float, stamp: float, q: np.ndarray, k: int) -> None:
        t1 = time.perf_counter()
        data = self.outside.data
        self._state(t, q, k, data)
        image = self.outside.draw(stamp, k)
        t2 = time.perf_counter()
        self.times["outside_render"] += t2 - t1
        self.out_video.write(image)
        self.times["outside_encode"] += time.perf_counter() - t2

    # --- the end -------------------------------------------------------------------------

    def finish(self) -> dict[str, Any]:
        """Closes every output (renamed to its final name) and returns the records."""
        t1 = time.perf_counter()
        for v in (self.cam_video, self.out_video):
            if v is not None:
                v.close()
        t2 = time.perf_counter()
        self.times["camera_encode"] += t2 - t1
        if self.seq is not None:
            self.seq.close()
            t3 = time.perf_counter()
            self.times["sequence"] += t3 - t2
            t2 = t3
        if self.rr is not None:
            self.rr.close()
            self.times["rerun"] += time.perf_counter() - t2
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
            "times": dict(self.times),
        }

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
    """The outside view: the old fixed-offset observer (replaced below)."""

    def __init__(self, w, setup: Setup):
        import mujoco

        from vigil import render

        self.w = w
        self.size = setup.outside_size
        self.renderer = render.Renderer(w.model, mujoco.MjData(w.model), offsamples=0)
        self.data = self.renderer.data

    def draw(self, stamp: float, k: int) -> np.ndarray:
        from vigil import world

        base = self.data.qpos[:3]
        eye = [base[0] - 2.8, base[1] - 2.8, 2.4]
        self.w.place_observer(self.data, eye, [base[0], base[1], 0.8])
        return self.renderer.camera(world.OBSERVER, size=self.size).image

    def close(self) -> None:
        self.renderer.close()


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
        rec.save(str(self.tmp))  # the file sink first: everything logged below streams into it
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
        self._pinhole = None

    def frame(self, t, q, frame, image, record) -> None:
        rr, rec = self.rr, self.rec
        rec.set_time("sim_time", duration=t)
        self._base.append([float(q[0]), float(q[1]), float(q[2])])
        rec.log("world/robot_base", rr.LineStrips3D([np.array(self._base)]))
        cam = frame.intrinsics().to_dict()
        rec.log(
            "world/head_camera",
            rr.Transform3D(translation=frame.position, mat3x3=frame.rotation),
        )
        rec.log(
            "world/head_camera/image",
            rr.Pinhole(
                resolution=[frame.width, frame.height],
                focal_length=[cam["px"], cam["py"]],
                # Rerun counts pixels from the top-left pixel's corner, vigil from its centre
                principal_point=[cam["u0"] + 0.5, cam["v0"] + 0.5],
            ),
        )
        rec.log("world/head_camera/image", rr.Image(image))
        if record["error_norm"] is not None:
            rec.log("errors/visual", rr.Scalars(record["error_norm"]))
        truth = record["truth"]
        rec.log("in_view/any", rr.Scalars(float(truth["any_visible"])))
        rec.log("in_view/guiding", rr.Scalars(float(truth["visible"])))
        rec.log(
            "in_view/guiding_detected", rr.Scalars(float(truth["visible"] and record["detected"]))
        )

    def close(self) -> None:
        self.rec.flush()
        self.rec.disconnect()
        os.replace(self.tmp, self.path)

    def abort(self) -> None:
        try:
            self.rec.disconnect()
        finally:
            self.tmp.unlink(missing_ok=True)


# --- running it ------------------------------------------------------------------------------


def _describe(err: BaseException) -> tuple[str | None, str, str]:
    """(path, reason, kind) of an exception, the OS's reason for an OSError."""
    if isinstance(err, OSError):
        reason = err.strerror or str(err)
        return (None if err.filename is None else str(err.filename)), reason, "OSError"
    return None, f"{type(err).__name__}: {err}", type(err).__name__


def _serve(setup: Setup, inbox, outbox) -> None:
    """The worker process: builds the recorder, handles messages until ``finish`` (sends the
    records back) or ``abort``; any error is sent back at once and ends the worker."""
    os.environ.setdefault("LP_NUM_THREADS", "1")  # llvmpipe: this process has one core
    rec = None
    try:
        rec = Recorder(setup)
        while True:
            msg = inbox.get()
            if msg == "finish":
                outbox.send(("done", rec.finish()))
                return
            if msg == "abort":
                rec.abort()
                return
            rec.handle(msg)
    except BaseException as err:  # noqa: BLE001 - every failure goes back to the loop
        if rec is not None:
            with contextlib.suppress(BaseException):
                rec.abort()
        with contextlib.suppress(BaseException):  # else the loop sees the worker gone
            outbox.send(("error", _describe(err)))


class Worker:
    """The recorder in a process of its own. :meth:`put` blocks while the queue is full (the
    time spent is :attr:`waited`) and raises :class:`RecordingError` as soon as the worker
    has failed."""

    POLL = 0.2

    def __init__(self, setup: Setup, depth: int = QUEUE_FRAMES):
        ctx = multiprocessing.get_context("spawn")
        self.inbox = ctx.Queue(maxsize=depth)
        self.results, outbox = ctx.Pipe(duplex=False)
        self.proc = ctx.Process(
            target=_serve, args=(setup, self.inbox, outbox), name="vigil-recording", daemon=True
        )
        self.proc.start()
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

    def put(self, msg: dict[str, Any] | str) -> None:
        self._check()
        t0 = time.perf_counter()
        while True:
            try:
                self.inbox.put(msg, timeout=self.POLL)
                break
            except queue.Full:
                self._check()
        self.waited += time.perf_counter() - t0

    def finish(self) -> dict[str, Any]:
        self.put("finish")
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
            try:
                self.inbox.put("abort", timeout=1.0)
            except (queue.Full, ValueError, OSError):
                pass
            self.proc.join(timeout=10)
        if self.proc.is_alive():
            self.proc.terminate()
            self.proc.join(timeout=5)
        self.inbox.cancel_join_thread()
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
