"""``vigil simulate``: the closed loop in MuJoCo (kinematic mode). The planner's plan is walked by
the whole body while the head camera is rendered, the guiding landmark detected in the rendered
images and the gaze servoed on what was detected.

Per control tick (``control_hz``, 200 Hz by default) the controller advances the whole body one
step; per camera frame (``camera_hz``, 30 Hz, on the camera's own clock: :class:`_Clock`) the
head camera is rendered at the current configuration, degraded (``vigil.degrade``: motion
blur, exposure, noise), the guiding landmark is detected (a tag) or tracked (a model, with
ViSP's model-based tracker; ``vigil.sight``), and the servo's features are handed to the
controller. The image is the only way the servo learns where the landmark is; the ground truth
(camera pose, projected corners, visibility) is computed from the simulated world and only
recorded, beside the loop: the recording (ground truth, body monitor, videos, Rerun, sequence)
runs in a worker process (``vigil.recording``).

Everything is written into a folder beside ``DIR`` and moved in when complete; a write that
fails stops the run and keeps the outputs already complete (:func:`_stopped`).
"""

from __future__ import annotations

import errno
import itertools
import math
import os
import shutil
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vigil.errors import UserError

HEAD_CAMERA = "head_camera"


@dataclass
class Options:
    """What ``vigil simulate`` runs and writes."""

    control_hz: float = 200.0
    camera_hz: float = 30.0
    size: tuple[int, int] = (320, 240)
    seconds: float | None = None
    """Stop after this much simulated time (default: the whole walk)."""
    frames: bool = False
    """Also write the rendered frames as a recorded sequence (``sequence/``)."""
    noise: float = 0.0
    """Gaussian pixel noise (grey levels, standard deviation) added to the rendered frames."""
    blur: float = 0.0
    """Motion blur of this many pixels along the image motion of each frame (``vigil.degrade``)."""
    exposure: float = 1.0
    """Exposure gain applied to each frame, clipped to 0…255 (1: none)."""
    seed: int = 0
    occluder: tuple[float, float] | None = None
    """From T0 to T1 (seconds) a panel crosses the line of sight to the guiding landmark."""
    servo: bool = True
    """Servo the gaze on the detections (False: walk with the posture's gaze, for comparison)."""
    gain: float = 2.0
    """Rate of the visual task, 1/s."""
    videos: bool = True
    rerun: bool = True
    outside_size: tuple[int, int] = (480, 360)
    outside_hz: float = 10.0
    """Frame rate of ``outside.mp4`` (the outside view is rendered at this rate only)."""
    quiet: bool = False
    record_inline: bool = False
    """Record in the loop's process instead of the recording worker (``vigil.recording``;
    the same outputs, for tests that patch the ground truth)."""
    dynamics: bool = False
    """Dynamic mode: MuJoCo's forward dynamics move the robot (``vigil.plant``), the controller
    reads its sensors; False: kinematic mode, the configuration is set from the controller."""
    pushes: tuple = ()
    """Forces on the pelvis in dynamic mode (``vigil.plant.Push``)."""
    patches: tuple = ()
    correction: str = "landmark"
    """Dynamic mode's drift correction: ``landmark``, ``odometry`` or ``off``
    (``GazeWalk.set_drift_correction``)."""
    correction_params: tuple = ()
    """(name, value) pairs for ``GazeWalk.set_drift_correction`` (the harness's scans)."""
    """Slippery floor patches in dynamic mode (``vigil.world.FloorPatch``)."""
    check_extent: bool = True
    """Refuse a scene whose ``robot.radius`` is below the robot's recorded walking extent
    (``vigil.clearance``; off only to measure that extent)."""


@dataclass
class StageTimes:
    """Wall-clock seconds per stage."""

    plan: float = 0.0
    world: float = 0.0
    pattern: float = 0.0
    sot: float = 0.0
    physics: float = 0.0
    """Dynamic mode's physics steps (``vigil.plant``)."""
    estimator: float = 0.0
    """Dynamic mode's state estimator (out of ``sot``, measured in Rust)."""
    stabilizer: float = 0.0
    """Dynamic mode's stabiliser and deflection compensation (out of ``sot``)."""
    localizer: float = 0.0
    """Dynamic mode's re-anchoring of the footprints (out of ``sot``)."""
    render: float = 0.0
    detect: float = 0.0
    servo: float = 0.0
    record_wait: float = 0.0
    """The loop waiting on the recorder (its queue full, and its end)."""
    loop_cpu: float = 0.0
    """CPU seconds of the loop's process (every thread) during the loop."""
    recording: dict[str, float] = field(default_factory=dict)
    """The recorder's seconds per piece (``vigil.recording.PIECES``), beside the loop."""

    def as_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for k, v in self.__dict__.items():
            out[k] = {p: float(s) for p, s in v.items()} if isinstance(v, dict) else float(v)
        return out


def _tag_of(scene: dict[str, Any], k: int) -> tuple[str, tuple[int, ...], float, float] | None:
    """(family, ids, size, depth) of an AprilTag landmark: one id, or a column's four, and
    how far the landmark's centre lies behind a printed face (a column's half side and the
    tag panel; 0 for a board); None for a model landmark (tracked by
    :class:`vigil.sight.ModelEye`)."""
    from vigil import world

    lm = scene["landmarks"][k]
    kind = lm["kind"]
    if "family" not in kind:
        return None
    depth = 0.0 if lm.get("column") is None else float(lm["column"]) + world.TAG_THICKNESS
    return kind["family"], tuple(int(i) for i in kind["ids"]), float(kind["size"]), depth


def _staging(out_dir: Path) -> Path:
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    if out_dir.exists() and any(out_dir.iterdir()):
        raise UserError(f"{out_dir}: exists and is not empty (nothing was written)")
    return Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.partial-", dir=out_dir.parent))


def _commit(staging: Path, out_dir: Path) -> None:
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(staging, 0o777 & ~umask)
    if out_dir.exists():
        out_dir.rmdir()  # empty, checked when staging
    os.rename(staging, out_dir)


def run(scene_path: str | Path, out_dir: str | Path, options: Options | None = None) -> dict:
    """Runs the loop on ``scene_path`` and writes ``out_dir``; returns the metrics.

    Raises :class:`UserError`: exit 1 when the plan fails (nothing simulated or written),
    exit 2 for a bad scene or a landmark the renderer cannot draw."""
    from vigil import degrade, render

    opt = options or Options()
    if opt.pushes and not opt.dynamics:
        raise UserError("--push needs --dynamics (a kinematic robot cannot be pushed)")
    if opt.patches and not opt.dynamics:
        raise UserError("--slippery needs --dynamics (a kinematic robot cannot slip)")
    if not (opt.control_hz > 0 and opt.camera_hz > 0 and opt.camera_hz <= opt.control_hz):
        raise UserError("the camera rate must be positive and at most the control rate")
    try:
        degrade.check(opt.blur, opt.exposure)
    except ValueError as e:
        raise UserError(str(e)) from None
    # Two processes render (the loop's head camera, the recorder's outside view), one per core:
    # Mesa's llvmpipe then does best with one rasteriser thread each (measured in
    # bench/README.md, "Closed loop"); a value the user set is kept. Set before any GL context.
    os.environ.setdefault("LP_NUM_THREADS", "1")
    try:
        render.select_backend()
    except render.RenderError as e:
        raise UserError(f"rendering: {e}") from e
    from vigil.planner import Planner

    times = StageTimes()
    scene_path, out_dir = Path(scene_path), Path(out_dir)
    t0 = time.perf_counter()
    try:
        planner = Planner(scene_path)
    except ValueError as e:
        raise UserError(str(e)) from None
    query = planner.query()
    if query is None:
        raise UserError(f"{scene_path}: the scene has no [query] to simulate")
    if opt.check_extent:
        _check_radius(planner.scene, scene_path)
    _check_sides(planner.scene, scene_path)
    _check_gaze_reach(planner.scene, scene_path, opt.size)
    plan = planner.plan()
    times.plan = time.perf_counter() - t0
    if not plan.ok:
        raise UserError(f"{scene_path}: no path: {plan.reason} (nothing simulated)", exit_code=1)
    scene = planner.scene
    names = [lm["name"] for lm in scene["landmarks"]]
    tags = [_tag_of(scene, k) for k in range(len(names))]
    from vigil.recording import RecordingError

    staging = _staging(out_dir)
    try:
        metrics = _simulate(planner, plan, scene_path, staging, opt, times, tags)
        _commit(staging, out_dir)
    except (OSError, RecordingError) as err:
        raise _stopped(err, staging, out_dir) from None
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return metrics


def _stopped(err: OSError | Any, staging: Path, out_dir: Path) -> Exception:
    """The error to show when writing an output failed (the folder filled up, or disappeared):
    the file named as the user will look for it and the OS's reason, and what was kept: the
    staging folder, rid of every output not complete (partial files, the one that failed),
    becomes ``out_dir``. A failure of the recorder that is not the OS's is a bug: it is
    raised as it is, and nothing is kept."""
    if isinstance(err, OSError):
        path, reason = err.filename, err.strerror or str(err)
    elif err.kind == "OSError":
        path, reason = err.path, err.reason
    else:
        shutil.rmtree(staging, ignore_errors=True)
        return RuntimeError(f"vigil simulate: the recording failed: {err}")
    shown = Path(path) if path else out_dir
    if shown.is_relative_to(staging):
        shown = out_dir / shown.relative_to(staging)
    stop = f"{shown}: {reason}: the run stopped"
    if not staging.is_dir():
        if path is None or Path(path) == staging:
            return UserError(
                f"{staging}: the folder being written for {out_dir} disappeared: the run "
                "stopped, nothing was kept"
            )
        return UserError(
            f"{stop}; the folder being written ({staging}) disappeared: nothing was kept"
        )
    failed = Path(path) if path else None
    for p in list(staging.iterdir()):
        if p.name.startswith(".") or (failed is not None and p == failed):
            if p.is_dir():
                shutil.rmtree(p, ignore_errors=True)
            else:
                p.unlink(missing_ok=True)
    kept = sorted(p.name for p in staging.iterdir())
    if not kept:
        shutil.rmtree(staging, ignore_errors=True)
        return UserError(f"{stop}; nothing was complete, nothing was kept")
    try:
        _commit(staging, out_dir)
    except OSError as e:
        return UserError(
            f"{stop}; the outputs complete are in {staging} (not moved to {out_dir}: "
            f"{e.strerror or e}): {', '.join(kept)}"
        )
    return UserError(f"{stop}; kept in {out_dir} (complete): {', '.join(kept)}")


def _check_radius(scene: dict[str, Any], scene_path: Path) -> None:
    """The scene's reduced model against the robot's recorded body (``vigil.clearance``,
    ``datasets/robots/hrp2c/hrp2c.body.json``): exit 2 when ``robot.radius`` is below the
    robot's walking extent (the body's reach from the path over a walk, arms, stepping feet and
    the pelvis's sway included) or ``robot.camera_offset`` below the head camera's largest
    distance from the path: the planner's promise — the body inside its disc, a landmark in
    the camera's view — would not hold for this robot."""
    from vigil import clearance, data

    mjcf = data.robot_mjcf()
    try:
        body = clearance.read_body(mjcf)
    except ValueError as e:
        raise UserError(str(e)) from None
    if body is None:
        return
    name = clearance.body_file(mjcf).name
    radius = float(scene["robot"]["radius"])
    walking = body["walking_extent_m"]
    if radius < walking:
        raise UserError(
            f"{scene_path}: robot.radius = {radius:g} m is smaller than the robot's walking "
            f"extent {walking:.3f} m ({name}): the body would leave the disc the planner keeps "
            f"clear of obstacles; use robot.radius >= {math.ceil(walking * 100) / 100:g} "
            "(nothing written)"
        )
    offset = float(scene["robot"].get("camera", {}).get("offset", 0.0))
    camera = body["head_camera_offset_m"]
    if offset < camera:
        raise UserError(
            f"{scene_path}: robot.camera_offset = {offset:g} m is smaller than the head "
            f"camera's largest distance from the path, {camera:.3f} m ({name}): the planner "
            "would count a landmark seen where the camera cannot see it; use "
            f"robot.camera_offset >= {math.ceil(camera * 100) / 100:g} (nothing written)"
        )


def _check_gaze_reach(scene: dict[str, Any], scene_path: Path, size: tuple[int, int]) -> None:
    """Exit 2 when the planner's field of view asks more of the head than it has: a landmark at
    bearing φ from the heading is brought into the image if the yaw joints between the root and
    the head camera (their limits) plus the image's half-width, less the camera's bearing error
    asin(e / (r_min + e)) (it rides e off the disc's centre), reach |φ| (``docs/planner.md``,
    "Where the camera is")."""
    import mujoco

    from vigil import clearance, data

    model = mujoco.MjModel.from_xml_path(str(data.robot_mjcf()))
    lo, hi, joints = clearance.gaze_yaw_reach(model, HEAD_CAMERA)
    fovy = math.radians(float(model.cam_fovy[model.camera(HEAD_CAMERA).id]))
    width, height = size
    half = math.atan(math.tan(fovy / 2) * width / height)
    robot = scene["robot"]
    e = float(robot.get("camera", {}).get("offset", 0.0))
    r_min = float(robot["range"][0])
    slack = math.asin(min(1.0, e / (r_min + e))) if e > 0 else 0.0
    phi_lo, phi_hi = (float(v) for v in robot["fov"])
    short = [
        (phi, reach)
        for phi, reach in ((-phi_lo, -lo + half - slack), (phi_hi, hi + half - slack))
        if phi > reach
    ]
    if short:
        phi, reach = short[0]
        raise UserError(
            f"{scene_path}: robot.fov_deg: a landmark {math.degrees(phi):.1f}° off the heading "
            f"is out of the head camera's reach: its yaw joints ({', '.join(joints) or 'none'}) "
            f"turn it {math.degrees(lo):.0f}° to {math.degrees(hi):.0f}° and its image spans "
            f"±{math.degrees(half):.1f}°, less {math.degrees(slack):.1f}° for its offset: "
            f"{math.degrees(reach):.1f}° (nothing written)"
        )


def _check_sides(scene: dict[str, Any], scene_path: Path) -> None:
    """Exit 2 for a free-standing landmark without a facing unless it is a tag column: the
    planner sees such a point from every side, but a board or a model box drawn in the world is
    not seen edge-on, so the promise could not hold (``docs/scene-format.md``)."""
    for k, lm in enumerate(scene["landmarks"]):
        if lm.get("facing") is None and lm.get("column") is None:
            raise UserError(
                f"{scene_path}: landmark[{k}] {lm['name']!r}: a free-standing landmark without "
                "facing_deg is a point seen from every side to the planner, but a board or a "
                "model is not seen edge-on: give facing_deg, or make it a tag column seen from "
                "every side with ids = [east, north, west, south] (nothing written)"
            )


def _simulate(planner, plan, scene_path: Path, staging: Path, opt: Options, times, tags) -> dict:
    from vigil import recording, render, world
    from vigil.output import write_json
    from vigil.plotting.plan import plan_figure
    from vigil.plotting.synthesis import save

    scene = planner.scene
    names = [lm["name"] for lm in scene["landmarks"]]
    start, goal = planner.query()
    doc = plan.to_json()
    write_json(staging / "plan.json", doc)
    title = (
        f"{scene_path.name}: cost {doc['cost']:.2f} m, "
        f"{doc['backward_fraction'] * 100:.0f} % backward, {doc['stats']['switches']} switch(es)"
    )
    save(plan_figure(scene, planner.geometry(), doc, start, goal, title), staging / "plan.png")

    t0 = time.perf_counter()
    try:
        w = world.build(
            scene_path,
            start=start,
            occluder=opt.occluder is not None,
            dynamics=opt.dynamics,
            patches=opt.patches,
        )
    except ValueError as e:
        raise UserError(str(e)) from None
    w.save(staging)
    times.world = time.perf_counter() - t0
    model_json = staging / "robot.model.json"
    index = {n: i for i, n in enumerate(names)}
    setup = recording.Setup(
        scene_path=str(scene_path),
        start=tuple(float(v) for v in start),
        occluder=None if opt.occluder is None else tuple(opt.occluder),
        staging=str(staging),
        names=names,
        size=tuple(opt.size),
        plan={"samples": doc["samples"], "footprints": doc["footprints"]},
        radius=float(scene["robot"]["radius"]),
        camera_hz=opt.camera_hz,
        outside_hz=opt.outside_hz,
        outside_size=tuple(opt.outside_size),
        videos=opt.videos,
        rerun=opt.rerun,
        frames=opt.frames,
        path_landmark=[index[s["landmark"]] for s in doc["samples"]],
        pushes=[(p.t, *p.force, p.duration) for p in opt.pushes],
        dynamics=opt.dynamics,
        patches=[(p.x0, p.y0, p.x1, p.y1, p.friction) for p in opt.patches],
    )
    # started before the controller is built: the worker's start-up overlaps the pattern's
    recorder = recording.start(setup, in_process=opt.record_inline)
    try:
        footprints = plan.footprints
        width, height = opt.size
        head_fovy = math.radians(float(w.model.cam_fovy[w.model.camera(HEAD_CAMERA).id]))
        camera = render.camera_intrinsics(width, height, head_fovy)
        controller = _Controller(footprints, model_json, opt, times, w, doc, camera)
        n_ticks = controller.ticks
        if opt.seconds is not None:
            n_ticks = min(n_ticks, round(opt.seconds / controller.dt) + 1)
        end = (n_ticks - 1) * controller.dt
        for p in opt.pushes:
            if p.t >= end:
                raise UserError(
                    f"--push {p.t:g},{','.join(f'{f:g}' for f in p.force)},{p.duration:g}: "
                    f"starts at {p.t:g} s, after the run's end at {end:.2f} s (nothing was written)"
                )
        return _loop(controller, recorder, w, scene, doc, goal, staging, opt, times, tags, n_ticks)
    except BaseException:
        recorder.abort()
        raise


def _loop(controller, recorder, w, scene, doc, goal, staging, opt, times, tags, n_ticks):
    import mujoco

    from vigil import degrade, in_view, progress, render
    from vigil.output import write_json

    names = [lm["name"] for lm in scene["landmarks"]]
    dt = controller.dt
    clock = _Clock(opt.camera_hz, dt)
    width, height = opt.size
    cam_model = None
    model_eyes: dict[int, Any] = {}
    guiding_before = None
    degrader = degrade.Degrader(opt.blur, opt.exposure)

    rng = np.random.default_rng(opt.seed)
    data = mujoco.MjData(w.model)
    renderer = render.Renderer(w.model, data, offsamples=0)
    frames: list[dict[str, Any]] = []
    q_log, guiding_log, t_log = [], [], []
    plant = None
    if opt.dynamics:
        from vigil import plant as plants

        try:
            plant = plants.Plant(w.model, controller.q, dt, opt.pushes, w.root_body())
        except ValueError as e:
            raise UserError(f"{w.robot_mjcf}: {e} (nothing was written)") from None
        controller.servo_stiffness(plant)
        controller.walk.set_drift_correction(opt.correction, **dict(opt.correction_params))
    physics = _PhysicsLog()
    stopping = False
    sent = 0  # ticks handed to the recorder so far
    bar = progress.bar(n_ticks, "simulate", quiet=opt.quiet, unit="tick")
    wall0, cpu0 = time.perf_counter(), time.process_time()
    try:
        for tick in range(n_ticks):
            t = tick * dt
            q_ref = controller.q
            q = q_ref if plant is None else plant.data.qpos.copy()
            base = q[:3]
            k = controller.guiding
            q_log.append(q.copy())
            guiding_log.append(k)
            t_log.append(t)
            if plant is not None:
                physics.state(plant, q_ref)
            if stopping:
                break
            stamp = clock.due(t)
            if stamp is not None:
                if len(frames) % 15 == 0:  # twice a second at 30 Hz
                    _check_staging(staging)
                # drawn from the state of this tick, stamped with the camera's own clock
                t1 = time.perf_counter()
                renderer.set_configuration(q)
                if opt.occluder is not None:
                    _move_occluder(w, renderer.data, opt.occluder, t, scene["landmarks"][k])
                frame = renderer.camera(HEAD_CAMERA, size=(width, height), gray=True)
                image = frame.image
                if cam_model is None:
                    cam_model = frame.intrinsics()
                blur_angle = None
                if degrader.active:
                    # the sensor's side: the rendered camera's motion sets the blur direction
                    depth = float(np.linalg.norm(w.landmarks[k].position - frame.position))
                    image, blur_angle = degrader.apply(image, frame.pose(), cam_model, depth)
                if opt.noise > 0:
                    noisy = image.astype(float) + rng.normal(0.0, opt.noise, image.shape)
                    image = np.clip(np.round(noisy), 0, 255).astype(np.uint8)
                times.render += time.perf_counter() - t1
                t1 = time.perf_counter()
                if guiding_before != k and guiding_before in model_eyes:
                    model_eyes[guiding_before].release()
                if tags[k] is not None:
                    # detection and controller in one call (the controller's share is
                    # counted by the controller and moved to `servo` at the end)
                    seen_k, error = controller.see_tags(image, *tags[k])
                    times.detect += time.perf_counter() - t1
                else:
                    if k not in model_eyes:
                        model_eyes[k] = _model_eye(w, k, staging, cam_model)
                    seen_k = model_eyes[k].see(image, controller, tick == 0)
                    times.detect += time.perf_counter() - t1
                    error = controller.servo(seen_k.detection())
                guiding_before = k
                record = {
                    "index": len(frames),
                    "t": stamp,
                    "base_xy": [float(base[0]), float(base[1])],
                    "guiding": k,
                    "guiding_name": names[k],
                    "detected": bool(seen_k.seen),
                    "detections": seen_k.detections,
                    "tracker_state": seen_k.state,
                    "model": seen_k.model,
                    "blur_angle": blur_angle,
                    "predicted": bool(controller.predicted),
                    "error_norm": error,
                }
                frames.append(record)
                recorder.put(
                    {
                        "dt": dt,
                        "ticks": _ticks(t_log, q_log, guiding_log, sent),
                        "frame": {
                            "tick_t": t,
                            "q": q.copy(),
                            "k": k,
                            "image": image,
                            "rotation": frame.rotation,
                            "position": frame.position,
                            "fovy": frame.fovy,
                            "record": record,
                        },
                    }
                )
                sent = len(t_log)
            t1 = time.perf_counter()
            qdot_ref = None
            if tick + 1 < n_ticks:
                if plant is None:
                    controller.step()
                else:
                    qdot_ref = controller.step_sensed(plant.sensors())
                    physics.estimate(controller.walk.estimate(), controller.walk.drift())
            times.sot += time.perf_counter() - t1
            if plant is not None and tick + 1 < n_ticks:
                t1 = time.perf_counter()
                try:
                    plant.advance(controller.q, qdot_ref)
                except plants.Diverged as e:
                    physics.stop("diverged", plant.time, str(e))
                    break
                physics.step(plant)
                times.physics += time.perf_counter() - t1
                why = plant.fallen()
                if why is not None:
                    physics.stop("fell", plant.time, why)
                    stopping = True  # the fallen state is logged, then the loop ends
            bar.update(1)
        if sent < len(t_log):
            recorder.put({"ticks": _ticks(t_log, q_log, guiding_log, sent)})
        wall = time.perf_counter() - wall0
        times.loop_cpu = time.process_time() - cpu0
        # the controller's own time, measured in Rust, out of the detection stage's
        times.servo = float(controller.walk.seconds)
        times.detect -= times.servo
        if plant is not None:
            for stage, seconds in controller.walk.stage_seconds().items():
                setattr(times, stage, float(seconds))
                times.sot -= float(seconds)
    finally:
        bar.close()
        renderer.close()
    _check_staging(staging)
    q_arr = np.array(q_log)
    t_arr = np.array(t_log)
    arrays = controller.arrays(len(t_arr))
    zmp_mb = _multibody_zmp(staging / "world.xml", q_arr, dt)
    np.savez(
        staging / "trajectory.npz",
        t=t_arr,
        q=q_arr,
        guiding=np.array(guiding_log),
        com=arrays["com"],
        zmp=arrays["zmp"],
        zmp_multibody=zmp_mb,
        **(physics.arrays(q_arr) if plant is not None else {}),
    )
    t1 = time.perf_counter()
    done = recorder.finish()
    wall += time.perf_counter() - t1
    for record, truth in zip(frames, done["truths"], strict=True):
        record.update(truth)
    times.record_wait = recorder.waited
    times.recording = {k: float(v) for k, v in done["times"].items()}
    body = _BodySeries(**{k: v for k, v in done["body"].items() if k != "summary"})
    write_json(staging / "frames.json", {"camera": cam_model.to_dict(), "frames": frames})
    metrics = _metrics(w, scene, doc, goal, q_arr, t_arr, frames, controller, zmp_mb, wall, times)
    metrics["in_view"] = in_view.summary(frames, names, 1.0 / opt.camera_hz)
    metrics.update(done["body"]["summary"])
    metrics["head_camera"]["frame_rate_hz"] = opt.camera_hz
    metrics["head_camera"]["frames"] = len(frames)
    metrics["options"] = _options_record(opt)
    zmp_c = None
    if plant is not None:
        metrics["status"] = physics.status
        metrics["dynamics"] = physics.summary(plant, opt.pushes, q_arr)
        measured = physics.margins(opt.pushes, dt)
        zmp_c = measured.pop("series")
        metrics["zmp_margin"].update(measured)
    else:
        metrics["status"] = "completed"
    if model_eyes:
        metrics["model_tracking"] = _model_summary(frames, model_eyes, names)
    write_json(staging / "metrics.json", metrics)
    _plots(staging, t_arr, frames, controller, zmp_mb, names, np.array(guiding_log), body, zmp_c)
    w.close()
    return metrics


class _PhysicsLog:
    """Dynamic mode's record: per control tick the true state (``qpos``, ``qvel``, MuJoCo's
    warm start), the sensors, the controller's reference, and the ``ctrl`` and push force of
    each physics step to the next tick — so that ``mj_step`` from a recorded tick reproduces
    the next (``tests/test_dynamics.py``); and how the run ended."""

    def __init__(self) -> None:
        self.qvel: list[np.ndarray] = []
        self.warm: list[np.ndarray] = []
        self.sensordata: list[np.ndarray] = []
        self.q_ref: list[np.ndarray] = []
        self.zmp: list[np.ndarray] = []
        self.margin: list[float] = []
        self.base_est: list[np.ndarray] = []
        self.zmp_measured: list[np.ndarray] = []
        self.dcm_error: list[np.ndarray] = []
        self.drift_est: list[np.ndarray] = []
        self.drift_applied: list[np.ndarray] = []
        self.drift_report: dict[str, Any] | None = None
        self.ctrl: list[np.ndarray] = []
        self.push: list[np.ndarray] = []
        self.status = "completed"
        self.time: float | None = None
        self.reason: str | None = None

    def state(self, plant, q_ref: np.ndarray) -> None:
        d = plant.data
        self.qvel.append(d.qvel.copy())
        self.warm.append(d.qacc_warmstart.copy())
        self.sensordata.append(d.sensordata.copy())
        self.q_ref.append(np.array(q_ref, float))
        zmp, margin = plant.contact_zmp()
        self.zmp.append(zmp)
        self.margin.append(margin)

    def estimate(self, est: dict[str, Any] | None, drift: dict[str, Any] | None = None) -> None:
        """The controller's estimate after a tick (``GazeWalk.estimate``) and its drift
        correction's state (``GazeWalk.drift``)."""
        if drift is not None:
            self.drift_est.append(np.asarray(drift["drift"], float))
            self.drift_applied.append(np.asarray(drift["applied"], float))
            self.drift_report = drift
        if est is None:
            return
        self.base_est.append(np.asarray(est["base"], float))
        z = est["zmp_measured"]
        self.zmp_measured.append(np.full(2, np.nan) if z is None else np.asarray(z, float))
        self.dcm_error.append(np.asarray(est["dcm_error"], float))

    def step(self, plant) -> None:
        self.ctrl.append(plant.ctrl_steps.copy())
        self.push.append(plant.push_steps.copy())

    def stop(self, status: str, t: float, reason: str) -> None:
        self.status, self.time, self.reason = status, t, reason

    def arrays(self, q: np.ndarray) -> dict[str, np.ndarray]:
        n = len(self.qvel)
        ctrl = np.array(self.ctrl[: max(n - 1, 0)])
        return {
            "qvel": np.array(self.qvel),
            "qacc_warmstart": np.array(self.warm),
            "sensordata": np.array(self.sensordata),
            "q_ref": np.array(self.q_ref),
            "zmp_contacts": np.array(self.zmp).reshape(-1, 2),
            "zmp_contacts_margin": np.array(self.margin, float),
            "base_estimate": np.array(self.base_est).reshape(-1, 7),
            "zmp_measured": np.array(self.zmp_measured).reshape(-1, 2),
            "dcm_error": np.array(self.dcm_error).reshape(-1, 2),
            "drift_estimate": np.array(self.drift_est).reshape(-1, 3),
            "drift_applied": np.array(self.drift_applied).reshape(-1, 3),
            "drift_true": self.true_drift(q),
            "ctrl": ctrl,
            "push": np.array(self.push[: max(n - 1, 0)]),
        }

    def true_drift(self, q: np.ndarray) -> np.ndarray:
        """Per tick, the true base's planar drift from the reference model's (x, y, θ: true =
        drift ∘ reference), from the true configurations ``q`` and the logged references."""
        n = min(len(q), len(self.q_ref))
        if n == 0:
            return np.zeros((0, 3))
        true, ref = _planar(np.asarray(q[:n])), _planar(np.array(self.q_ref[:n]))
        theta = true[:, 2] - ref[:, 2]
        c, s = np.cos(theta), np.sin(theta)
        x = true[:, 0] - (c * ref[:, 0] - s * ref[:, 1])
        y = true[:, 1] - (s * ref[:, 0] + c * ref[:, 1])
        return np.column_stack([x, y, np.angle(np.exp(1j * theta))])

    def margins(self, pushes, dt: float, settle: float = 1.0) -> dict[str, Any]:
        """The contact ZMP's margins to the support polygon of the soles standing on the floor
        (``Plant.contact_zmp``): per tick, and the minimum over all ticks and outside the
        pushes (from a push's start to ``settle`` seconds after its end)."""
        margin = np.array(self.margin, float)
        valid = np.isfinite(margin)
        t = np.arange(len(margin)) * dt
        quiet = valid.copy()
        for p in pushes:
            quiet &= ~((t >= p.t) & (t < p.t + p.duration + settle))
        return {
            "series": margin,
            "contacts_min": float(np.nanmin(margin)) if valid.any() else None,
            "contacts_min_outside_pushes": float(np.min(margin[quiet])) if quiet.any() else None,
        }

    def summary(self, plant, pushes, q: np.ndarray) -> dict[str, Any]:
        """How the run ended, the servos' largest tracking error and the drift of the true
        base from the reference model's."""
        ref = np.array(self.q_ref)
        n = min(len(ref), len(q))
        joints = np.abs(ref[:n, 7:] - q[:n, 7:])
        drift = np.hypot(*(ref[:n, :2] - q[:n, :2]).T) if n else np.zeros(0)
        # the estimate of tick k is from that tick's sensors: the state logged at tick k
        est = np.array(self.base_est).reshape(-1, 7)
        m = min(len(est), len(q))
        est_err = np.hypot(*(est[:m, :2] - q[:m, :2]).T) if m else np.zeros(0)
        dcm = np.hypot(*np.array(self.dcm_error).reshape(-1, 2).T)
        correction = None
        if self.drift_report is not None:
            r = self.drift_report
            est, truth = np.array(self.drift_est).reshape(-1, 3), self.true_drift(q)
            k = min(len(est), len(truth))
            # the drift estimated after tick k is for tick k + 1's state
            err = np.hypot(*(est[: k - 1, :2] - truth[1:k, :2]).T) if k > 1 else np.zeros(0)
            correction = {
                "mode": r["mode"],
                "reanchors": int(r["reanchors"]),
                "refused": int(r["refused"]),
                "last_refusal": r["last_refusal"],
                "sightings_accepted": int(r["accepted"]),
                "sightings_rejected": int(r["rejected"]),
                "drift_estimate_error_max_m": float(err.max()) if len(err) else None,
                "drift_estimate_error_final_m": float(err[-1]) if len(err) else None,
                "applied_final": [float(v) for v in r["applied"]],
            }
        worst = int(np.argmax(joints.max(axis=1))) if n else 0
        return {
            "tracking_error_max_rad": float(joints.max()) if n else 0.0,
            "tracking_error_max_t": worst * plant.dt,
            "base_drift_final_m": float(drift[-1]) if n else 0.0,
            "base_drift_max_m": float(drift.max()) if n else 0.0,
            "estimate_error_max_m": float(est_err.max()) if m else None,
            "estimate_error_final_m": float(est_err[-1]) if m else None,
            "dcm_error_max_m": float(dcm.max()) if len(dcm) else None,
            "drift_correction": correction,
            "status": self.status,
            "stopped_at": self.time,
            "reason": self.reason,
            "physics_timestep": float(plant.model.opt.timestep),
            "substeps": plant.substeps,
            "pushes": [
                {"t": p.t, "force": list(p.force), "duration": p.duration, "impulse": p.impulse}
                for p in pushes
            ],
        }


def _planar(q: np.ndarray) -> np.ndarray:
    """Planar base poses (N × 3: x, y, yaw) of free-joint configurations (N × nq)."""
    w, x, y, z = q[:, 3], q[:, 4], q[:, 5], q[:, 6]
    yaw = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return np.column_stack([q[:, 0], q[:, 1], yaw])


@dataclass
class _BodySeries:
    """The body monitor's series for the plots (``clearance.BodyMonitor``'s, from the
    recorder)."""

    t: list[float]
    clearance: list[float]
    reach: list[float]
    radius: float


def _check_staging(staging: Path) -> None:
    """FileNotFoundError naming the staging folder if it is gone (deleted mid-run)."""
    if not staging.is_dir():
        raise FileNotFoundError(errno.ENOENT, "the folder being written disappeared", str(staging))


class _Clock:
    """A camera's frames at t_k = k / hz on the control loop's ticks of ``dt``: :meth:`due` at
    tick time t returns the t_k in [t, t + dt), or None (one frame at most per tick, since
    hz <= 1 / dt). The frame is drawn from the state of tick t and stamped t_k. Call it on
    every tick, in order."""

    def __init__(self, hz: float, dt: float):
        if not (hz > 0 and dt > 0 and hz * dt <= 1.0 + 1e-12):
            raise ValueError(f"clock: need 0 < hz <= 1/dt, got hz={hz}, dt={dt}")
        self.hz, self.dt = float(hz), float(dt)
        self.k = 0

    def due(self, t: float) -> float | None:
        t_k = self.k / self.hz
        if t_k < t + self.dt * (1.0 - 1e-9):
            self.k += 1
            return t_k
        return None


def _ticks(t_log, q_log, guiding_log, since: int):
    """The ticks logged from index ``since`` on: (t, q, guiding) arrays."""
    return (
        np.array(t_log[since:]),
        np.array(q_log[since:]),
        np.array(guiding_log[since:], dtype=np.int64),
    )


def _model_eye(w, k: int, staging: Path, camera):
    """The model tracker of landmark ``k``: ViSP's settings for these rendered boxes
    (``world.tracker_xml``, written once as ``tracker.xml``) and the ``.cao`` that
    ``World.save`` wrote; initial pose at the start from ``World.initial_poses()``."""
    from vigil import sight, world

    lm = w.landmarks[k]
    slug = world._slug(lm.name)
    settings = staging / "tracker.xml"
    if not settings.exists():
        settings.write_text(world.tracker_xml(camera))
    start = w.initial_poses().get(f"{slug}.pos")
    return sight.ModelEye(
        lm.name,
        settings,
        staging / f"{slug}.cao",
        lm.box.front(),
        None if start is None else sight.pose_from_pos(start),
        camera,
        klt=bool(w.scene["landmarks"][k]["kind"].get("klt", True)),
    )


def _options_record(opt: Options) -> dict[str, Any]:
    return {
        "control_hz": opt.control_hz,
        "camera_hz": opt.camera_hz,
        "size": list(opt.size),
        "seconds": opt.seconds,
        "noise": opt.noise,
        "blur": opt.blur,
        "exposure": opt.exposure,
        "seed": opt.seed,
        "occluder": None if opt.occluder is None else list(opt.occluder),
        "servo": opt.servo,
        "gain": opt.gain,
        "dynamics": opt.dynamics,
        "pushes": [[p.t, *p.force, p.duration] for p in opt.pushes],
        "slippery": [[p.x0, p.y0, p.x1, p.y1, p.friction] for p in opt.patches],
    }


def _model_summary(frames: list[dict[str, Any]], eyes: dict[int, Any], names) -> dict:
    """Per model landmark: frames it guided, frames tracked / lost, tracked of the visible
    ones, how often the tracker was initialised (start, map pose at a switch, predicted pose
    after a loss) and the tracked front face's corner error against the ground truth (pixels,
    recorded only)."""
    out = {}
    for k, eye in eyes.items():
        mine = [f for f in frames if f["guiding"] == k and f["model"] is not None]
        visible = [f for f in mine if f["truth"]["visible"]]
        tracked_visible = [f for f in visible if f["detected"]]
        corner_err = [
            float(
                np.max(
                    np.linalg.norm(
                        np.asarray(f["detections"][0]["corners"])
                        - np.asarray(f["truth"]["corners"]),
                        axis=1,
                    )
                )
            )
            for f in tracked_visible
        ]
        errors = [f["model"]["projection_error"] for f in mine if not f["model"]["lost"]]
        out[names[k]] = {
            "frames": len(mine),
            "tracked": sum(1 for f in mine if f["detected"]),
            "lost": sum(1 for f in mine if not f["detected"]),
            "visible": len(visible),
            "tracked_of_visible": len(tracked_visible),
            "initialisations": dict(eye.initialisations),
            "projection_error_deg_max": max(errors) if errors else None,
            "corner_error_px": {
                "max": max(corner_err) if corner_err else None,
                "median": float(np.median(corner_err)) if corner_err else None,
            },
        }
    return out


def _move_occluder(w, data, window: tuple[float, float], t: float, landmark: dict) -> None:
    """Between ``window`` = (t0, t1) the occluder panel crosses the sightline from the head
    camera to ``landmark`` a third of the way along it, sweeping 1.8 m sideways at constant
    speed; outside the window it is parked out of sight."""
    import mujoco

    t0, t1 = window
    if not (t0 <= t <= t1):
        w.place_occluder(data, None, 0.0)
    else:
        cam = data.cam_xpos[w.model.camera(HEAD_CAMERA).id][:2]
        d = np.asarray(landmark["position"][:2], float) - cam
        n = np.array([-d[1], d[0]]) / np.linalg.norm(d)
        u = (t - t0) / (t1 - t0)
        xy = cam + d / 3.0 + (-0.9 + 1.8 * u) * n
        w.place_occluder(data, xy, math.atan2(d[1], d[0]) + math.pi / 2)
    mujoco.mj_kinematics(w.model, data)
    mujoco.mj_camlight(w.model, data)


# --- outputs -------------------------------------------------------------------------------


def _camera_overlay(gray: np.ndarray, record: dict[str, Any], camera, name: str) -> np.ndarray:
    import cv2

    img = cv2.cvtColor(gray, cv2.COLOR_GRAY2RGB)
    h, w = gray.shape
    cx, cy = (w - 1) / 2.0, (h - 1) / 2.0
    cv2.drawMarker(img, (round(cx), round(cy)), (0, 200, 255), cv2.MARKER_CROSS, 14, 1)
    for d in record["detections"]:
        c = np.asarray(d["corners"], float)
        colour = (0, 220, 0) if d["state"] != "lost" else (255, 200, 0)
        cv2.polylines(img, [np.round(c).astype(np.int32).reshape(-1, 1, 2)], True, colour, 1)
        centroid = c.mean(axis=0)
        cv2.arrowedLine(
            img,
            (round(centroid[0]), round(centroid[1])),
            (round(cx), round(cy)),
            (255, 80, 80),
            1,
            tipLength=0.15,
        )
    model = record.get("model") is not None
    status = (
        ("tracked" if model else "detected")
        if record["detected"]
        else (
            "lost: servoing on the prediction"
            if record["predicted"]
            else ("lost" if model else "not detected")
        )
    )
    cv2.putText(img, f"{name}: {status}", (6, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (255, 255, 0), 1)
    cv2.putText(
        img, f"t {record['t']:.2f} s", (6, h - 8), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (255, 255, 255), 1
    )
    return img


def _multibody_zmp(world_xml: Path, q: np.ndarray, dt: float) -> np.ndarray:
    from vigil.walk import multibody_zmp

    return multibody_zmp(world_xml, q, dt)["zmp"]


def _metrics(w, scene, doc, goal, q, t, frames, controller, zmp_mb, wall, times) -> dict:
    end = q[-1]
    import mujoco

    data = mujoco.MjData(w.model)
    data.qpos[:] = end
    mujoco.mj_kinematics(w.model, data)
    root = w.model.body(w.root_body())
    rot = data.xmat[root.id].reshape(3, 3)
    heading = math.atan2(rot[1, 0], rot[0, 0])
    pos_err = float(math.hypot(end[0] - goal[0], end[1] - goal[1]))
    head_err = float(abs((heading - goal[2] + math.pi) % (2 * math.pi) - math.pi))
    visible = [f for f in frames if f["truth"]["visible"]]
    detected_visible = [f for f in visible if f["detected"]]
    errors = [f["error_norm"] for f in frames if f["error_norm"] is not None]
    measured = [f["error_norm"] for f in frames if f["error_norm"] is not None and f["detected"]]
    predicted = [f["error_norm"] for f in frames if f["error_norm"] is not None and f["predicted"]]
    margins_ct = controller.arrays(len(t))["zmp_margin"]
    margins_mb = controller.margins(zmp_mb)
    lo = w.model.jnt_range[1:, 0]
    hi = w.model.jnt_range[1:, 1]
    qj = q[:, 7:]
    clearance = float(np.min(np.minimum(qj - lo, hi - qj)))
    sim = float(t[-1]) if len(t) else 0.0
    return {
        "scene": scene.get("name"),
        "goal": {
            "position_error": pos_err,
            "heading_error_deg": math.degrees(head_err),
            "reached": pos_err <= 0.05 and math.degrees(head_err) <= 5.0,
        },
        "guiding_every_tick": True,
        "frames": len(frames),
        "frames_visible": len(visible),
        "frames_detected_of_visible": len(detected_visible),
        "detection_ratio": len(detected_visible) / len(visible) if visible else None,
        "visual_error": {
            "max": max(measured) if measured else None,
            "max_predicted": max(predicted) if predicted else None,
            "final": errors[-1] if errors else None,
            "unit": "normalised image coordinates (centroid from the optical axis); max over "
            "the frames where the landmark was seen, max_predicted over those servoed on its "
            "prediction (lost, or not yet in the image after a switch)",
        },
        "zmp_margin": {
            "cart_table_min": float(np.min(margins_ct)),
            "multibody_min": float(np.min(margins_mb)),
        },
        "joint_limit_clearance_min": clearance,
        "prediction": _prediction_summary(frames),
        "simulated_seconds": sim,
        "wall_seconds": wall,
        "real_time_factor": sim / wall if wall > 0 else None,
        "time_per_stage": times.as_dict(),
        "plan": {
            "cost": doc["cost"],
            "length": doc["length"],
            "switches": doc["stats"]["switches"],
        },
    }


def _prediction_summary(frames: list[dict[str, Any]]) -> dict[str, Any]:
    """Frames servoed on predicted features, and the error's change at each re-detection (the
    first detected frame after predicted ones) against the largest frame-to-frame change of
    the detected frames before it."""
    predicted = [f for f in frames if f["predicted"]]
    jumps, steady = [], []
    for a, b in itertools.pairwise(frames):
        if a["error_norm"] is None or b["error_norm"] is None or a["guiding"] != b["guiding"]:
            continue
        change = abs(b["error_norm"] - a["error_norm"])
        if a["predicted"] and b["detected"]:
            jumps.append(change)
        elif a["detected"] and b["detected"]:
            steady.append(change)
    return {
        "frames": len(predicted),
        "recoveries": len(jumps),
        "max_error_jump_at_recovery": max(jumps) if jumps else None,
        "max_error_change_detected": max(steady) if steady else None,
    }


def _plots(staging: Path, t, frames, controller, zmp_mb, names, guiding, body, zmp_c=None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from vigil.plotting.synthesis import save

    ft = np.array([f["t"] for f in frames])
    err = np.array([np.nan if f["error_norm"] is None else f["error_norm"] for f in frames])
    det = np.array([f["detected"] for f in frames])
    fig, axes = plt.subplots(6, 1, figsize=(9, 12), sharex=True, height_ratios=[2, 2, 1.2, 1, 2, 2])
    axes[0].plot(ft, err, "-", color="tab:blue", linewidth=1)
    axes[0].plot(ft[~det], np.zeros((~det).sum()), "|", color="tab:red", label="not detected")
    axes[0].set_ylabel("visual error\n(normalised)")
    axes[0].legend(fontsize=8)
    ct = controller.arrays(len(t))["zmp_margin"]
    mb = controller.margins(zmp_mb)
    axes[1].plot(t, ct * 100, label="cart-table", linewidth=1)
    axes[1].plot(t, mb * 100, label="multibody", linewidth=1)
    if zmp_c is not None:
        axes[1].plot(t[: len(zmp_c)], zmp_c * 100, label="measured (contacts)", linewidth=1)
    axes[1].axhline(0, color="black", linewidth=0.5)
    axes[1].set_ylabel("ZMP margin [cm]")
    axes[1].legend(fontsize=8)
    axes[2].step(t, guiding, where="post")
    axes[2].set_yticks(range(len(names)), names)
    axes[2].set_ylabel("guiding")
    strip = np.array(
        [
            [f["truth"]["any_visible"] for f in frames],
            [f["truth"]["visible"] for f in frames],
            [f["truth"]["visible"] and f["detected"] for f in frames],
        ],
        float,
    )
    if len(ft):
        half = 0.5 * (ft[1] - ft[0]) if len(ft) > 1 else 0.0
        axes[3].imshow(
            strip,
            aspect="auto",
            interpolation="nearest",
            cmap="RdYlGn",
            vmin=0,
            vmax=1,
            extent=(ft[0] - half, ft[-1] + half, 2.5, -0.5),
        )
    axes[3].set_yticks(
        range(3), ["some landmark\nin view", "guiding\nin view", "guiding in view\n+ detected"]
    )
    axes[3].tick_params(axis="y", labelsize=7)
    bt = np.array(body.t)
    if body.clearance:
        axes[4].plot(bt, np.array(body.clearance) * 100, linewidth=1, color="tab:brown")
        axes[4].axhline(0, color="black", linewidth=0.5)
        axes[4].set_ylim(min(-2.0, 100 * min(body.clearance) - 2), 60)
    axes[4].set_ylabel("body–obstacle\nclearance [cm]")
    axes[5].plot(bt, np.array(body.reach) * 100, linewidth=1, color="tab:purple", label="extent")
    axes[5].axhline(100 * body.radius, color="black", linewidth=0.8, label="robot.radius")
    axes[5].set_ylabel("walking extent\nfrom the path [cm]")
    axes[5].legend(fontsize=8)
    axes[5].set_xlabel("t [s]")
    save(fig, staging / "plots.png")


# --- the controller ------------------------------------------------------------------------


class _Controller:
    """The controller side of the loop, in Rust (``vigil._core.gaze.GazeWalk``): the whole
    body stepped tick by tick with its centering task below feet + CoM, the plan's landmark
    schedule, and the gaze controller — the feature of the guiding landmark from what the eye
    saw (a tag's corners or a model face's, a tag column's axis), its prediction while it is
    not seen (last estimate, or map pose after a switch), hold and release, the continuity term
    at switches (``docs/servo.md``, "The gaze controller"). Python calls :meth:`step` once per
    control tick and :meth:`servo` once per rendered frame. Without ``opt.servo`` the walk
    keeps the posture's gaze (a comparison run)."""

    def __init__(self, footprints, model_json: Path, opt: Options, times: StageTimes, w, doc, cam):
        from vigil._core import gaze

        index = {lm.name: i for i, lm in enumerate(w.landmarks)}
        schedule = [(s["x"], s["y"], s["theta"], index[s["landmark"]]) for s in doc["samples"]]
        t0 = time.perf_counter()
        try:
            self.walk = gaze.GazeWalk(
                footprints,
                str(model_json),
                schedule,
                [np.ascontiguousarray(lm.pose(), float) for lm in w.landmarks],
                cam,
                gaze_camera=HEAD_CAMERA,
                gaze_gain=opt.gain,
                servo=opt.servo,
            )
        except ValueError as e:
            raise UserError(f"walk: {e}") from None
        times.pattern += time.perf_counter() - t0
        self._arrays = self.walk.pattern_arrays()
        self.dt = float(self.walk.dt)
        self.ticks = len(self.walk)
        self.q = np.asarray(self.walk.q)
        self.guiding = int(self.walk.guiding)
        self.predicted = False

    def step(self) -> None:
        self.q, self.guiding = self.walk.step()

    def step_sensed(self, sensors: dict[str, np.ndarray]) -> np.ndarray:
        """Dynamic mode's tick from what the robot senses (``Plant.sensors``): the estimator
        and the stabiliser correct the reference model's targets, the stack steps; returns
        q̇_ref (``self.q`` is q_ref)."""
        q, qdot, self.guiding = self.walk.step_sensed(
            sensors["joint_pos"],
            sensors["joint_vel"],
            sensors["gyro"],
            sensors["accel"],
            sensors["ft_right"],
            sensors["ft_left"],
        )
        self.q = np.asarray(q)
        return np.asarray(qdot)

    def servo_stiffness(self, plant) -> None:
        """The joint servos' stiffness (``plant``'s kp per dof) for the deflection
        compensation of the references (``docs/dynamics.md``, "Stabiliser")."""
        stiffness = np.zeros(plant.model.nv)
        stiffness[plant.dadr] = plant.kp
        self.walk.set_servo_stiffness(stiffness, 0.5)

    def camera_pose(self) -> np.ndarray:
        """The head camera's optical frame in the world at the current q, from the robot's
        kinematics (not from the rendered image)."""
        return self.walk.camera_pose()

    def predicted_pose(self) -> np.ndarray | None:
        """The guiding landmark's predicted cMo now (where a lost model tracker restarts)."""
        return self.walk.predicted_pose()

    def map_view(self) -> np.ndarray | None:
        """The guiding landmark's map pose seen from the camera now (cMo)."""
        return self.walk.map_view()

    def servo(self, detection, camera=None, opt=None, landmark=None) -> float | None:
        """This frame's sighting of the guiding landmark (``Sighting.detection()``, None when
        not seen) into the controller; returns ‖feature‖ (None when there is none)."""
        if detection is None:
            out = self.walk.frame()
        else:
            c_m_o = detection.get("cMo")
            centre = detection.get("centre")
            out = self.walk.frame(
                corners=np.ascontiguousarray(detection["corners"], float),
                c_m_o=None if c_m_o is None else np.ascontiguousarray(c_m_o, float),
                centre=None if centre is None else (float(centre[0]), float(centre[1])),
                confident=bool(detection.get("confident", True)),
                heading=bool(detection.get("heading", True)),
            )
        self.predicted = bool(out["predicted"])
        return out["error"]

    def see_tags(self, image, family: str, ids, size: float, depth: float):
        """This frame of a tag landmark (``_tag_of``'s family, ids, size, depth) through the
        tag detector and the controller in one call into Rust; returns the
        :class:`vigil.sight.Sighting` and ‖feature‖ (None when there is none)."""
        from vigil import sight

        out = self.walk.see_tags(np.ascontiguousarray(image), family, list(ids), size, depth)
        self.predicted = bool(out["predicted"])
        seen = bool(out["seen"])
        listed = [
            {"id": int(d["id"]), "state": d["state"], "corners": [list(c) for c in d["corners"]]}
            for d in out["detections"]
        ]
        found = sight.Sighting(
            seen=seen,
            corners=np.asarray(out["corners"], float) if seen else None,
            c_m_o=None if out["cMo"] is None else np.asarray(out["cMo"], float),
            state=out["state"],
            detections=listed,
            centre=None if out["centre"] is None else np.asarray(out["centre"], float),
        )
        return found, out["error"]

    def arrays(self, n: int) -> dict[str, np.ndarray]:
        """The first n ticks' achieved CoM, cart-table ZMP and its support margin (of the
        pattern walked: re-anchoring regenerates it from the re-anchoring's sample on)."""
        self._arrays = self.walk.pattern_arrays()
        com = np.asarray(self.walk.com_log())[:n]
        return {
            "com": com,
            "zmp": self._arrays["zmp"][:n],
            "zmp_margin": self._arrays["zmp_margin"][:n],
        }

    def margins(self, zmp: np.ndarray) -> np.ndarray:
        """Support-polygon margins of the first len(zmp) ticks' ZMP, the pattern's cart-table
        ZMP standing in for the ticks not simulated."""
        n = len(zmp)
        full = np.array(self._arrays["zmp"], float)
        full[:n] = zmp
        return np.asarray(self.walk.margins(full))[:n]
