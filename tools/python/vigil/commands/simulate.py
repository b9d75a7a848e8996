"""``vigil simulate SCENE.toml -o DIR``: the closed loop in MuJoCo (plan, walk, render, detect,
servo)."""

from __future__ import annotations

import argparse
import math

HELP = """\
Writes into DIR: world.xml (+ textures), plan.json, plan.png, trajectory.npz, frames.json,
metrics.json, camera.mp4, outside.mp4, plots.png, run.rrd (and sequence/ with --frames).
Exit status: 0 when the run completed, 1 when the scene has no plan (nothing is written) or
the robot fell or the physics diverged in dynamic mode (the outputs are written, metrics.json
says status "fell" or "diverged" and when), 2 on bad input (nothing is written).
Examples:
  vigil simulate datasets/scenes/two_landmarks.toml -o out/sim
  vigil simulate datasets/scenes/obstacles.toml -o out/sim1 --seconds 5 --frames --noise 2
  vigil simulate datasets/scenes/obstacles.toml -o out/sim2 --seconds 5 --blur 3 --exposure 0.7
  vigil simulate datasets/scenes/model_landmark.toml -o out/closet   (a ViSP-tracked closet)
  vigil simulate datasets/scenes/two_landmarks.toml -o out/dyn --dynamics --push 4,100,0,0,0.1
  vigil simulate datasets/scenes/two_landmarks.toml -o out/slip --dynamics --slippery 1,0,4,3,0.2
"""


def register(sub) -> None:
    p = sub.add_parser(
        "simulate",
        help="closed loop in MuJoCo: walk the plan while servoing the gaze on rendered frames",
        description="Plans the scene's query, walks it with the whole body (kinematic mode, or MuJoCo physics with --dynamics), renders "
        "the head camera, detects (AprilTag) or tracks (model, ViSP) the guiding landmark in the "
        "images and servoes the gaze on it.",
        epilog=HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("scene", metavar="SCENE.toml", help="scene file")
    p.add_argument(
        "-o", "--output", required=True, metavar="DIR", help="output folder (new or empty)"
    )
    p.add_argument("--seconds", type=float, metavar="S", help="stop after S simulated seconds")
    p.add_argument(
        "--frames", action="store_true", help="also write the frames as a recorded sequence"
    )
    p.add_argument(
        "--noise", type=float, default=0.0, metavar="SIGMA", help="pixel noise (grey levels)"
    )
    p.add_argument(
        "--blur",
        type=float,
        default=0.0,
        metavar="PX",
        help="motion blur of PX pixels along the image motion of each frame (0: none)",
    )
    p.add_argument(
        "--exposure",
        type=float,
        default=1.0,
        metavar="F",
        help="exposure gain on each frame, clipped to 0..255 (1: none)",
    )
    p.add_argument(
        "--occluder",
        metavar="T0,T1",
        help="a panel crosses the line of sight to the guiding landmark from T0 to T1 seconds",
    )
    p.add_argument("--camera-hz", type=float, default=30.0, metavar="HZ", help="camera rate (30)")
    p.add_argument(
        "--size", default="320,240", metavar="W,H", help="head camera image size (320,240)"
    )
    p.add_argument(
        "--no-servo", action="store_true", help="walk without the gaze servo (comparison)"
    )
    p.add_argument("--no-video", action="store_true", help="skip camera.mp4 and outside.mp4")
    p.add_argument("--no-rerun", action="store_true", help="skip the Rerun recording run.rrd")
    p.add_argument(
        "--dynamics",
        action="store_true",
        help="dynamic mode: MuJoCo physics at 1 kHz moves the robot, whose joint servos track "
        "the controller's references (docs/dynamics.md)",
    )
    p.add_argument(
        "--push",
        action="append",
        default=[],
        metavar="T,FX,FY,FZ,DURATION",
        help="with --dynamics: a force on the pelvis, world frame (s, N, N, N, s); repeatable",
    )
    p.add_argument(
        "--slippery",
        action="append",
        default=[],
        metavar="X0,Y0,X1,Y1,MU",
        help="with --dynamics: a floor rectangle (world, m) with sliding friction MU; repeatable",
    )
    p.add_argument(
        "--correction",
        choices=("landmark", "odometry", "off"),
        default=None,
        help="with --dynamics: how the walk's drift from the plan is corrected: the estimator's "
        "drift corrected by the landmark (default), the estimator's alone, or not at all",
    )
    p.add_argument(
        "--no-visual-correction",
        action="store_true",
        help="with --dynamics: the same as --correction odometry (the landmark does not "
        "correct the pose estimate)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def run(args) -> int:
    from vigil import degrade
    from vigil.commands.synth import numbers
    from vigil.errors import UserError
    from vigil.simulate import Options
    from vigil.simulate import run as simulate

    w, h = numbers(args.size, "size", (2,))
    if not (w >= 16 and h >= 16 and w == int(w) and h == int(h)):
        raise UserError(f"--size: expected two integers ≥ 16, got {args.size}")
    if args.seconds is not None and not (math.isfinite(args.seconds) and args.seconds > 0):
        raise UserError(f"--seconds: must be a positive number, got {args.seconds}")
    if not (math.isfinite(args.noise) and args.noise >= 0):
        raise UserError(f"--noise: must be a non-negative number, got {args.noise}")
    try:
        degrade.check(args.blur, args.exposure)
    except ValueError as e:
        raise UserError(str(e)) from None
    if not (math.isfinite(args.camera_hz) and 0 < args.camera_hz <= 200):
        raise UserError(f"--camera-hz: must lie in (0, 200], got {args.camera_hz}")
    occluder = None
    if args.occluder is not None:
        t0, t1 = numbers(args.occluder, "occluder", (2,))
        if not (0 <= t0 < t1):
            raise UserError(f"--occluder: expected 0 ≤ T0 < T1 seconds, got {args.occluder}")
        occluder = (t0, t1)
    from vigil.plant import Push
    from vigil.world import FloorPatch

    try:
        pushes = tuple(Push.parse(text) for text in args.push)
    except ValueError as e:
        raise UserError(str(e)) from None
    if pushes and not args.dynamics:
        raise UserError("--push needs --dynamics (a kinematic robot cannot be pushed)")
    try:
        patches = tuple(FloorPatch.parse(text) for text in args.slippery)
    except ValueError as e:
        raise UserError(str(e)) from None
    if patches and not args.dynamics:
        raise UserError("--slippery needs --dynamics (a kinematic robot cannot slip)")
    correction = args.correction
    if args.no_visual_correction:
        if correction not in (None, "odometry"):
            raise UserError(f"--no-visual-correction contradicts --correction {correction}")
        correction = "odometry"
    if correction is not None and not args.dynamics:
        raise UserError(
            "--correction and --no-visual-correction need --dynamics (a kinematic robot "
            "does not drift)"
        )
    opt = Options(
        dynamics=args.dynamics,
        correction=correction or "landmark",
        pushes=pushes,
        patches=patches,
        occluder=occluder,
        camera_hz=args.camera_hz,
        size=(int(w), int(h)),
        seconds=args.seconds,
        frames=args.frames,
        noise=args.noise,
        blur=args.blur,
        exposure=args.exposure,
        servo=not args.no_servo,
        videos=not args.no_video,
        rerun=not args.no_rerun,
        quiet=args.quiet,
    )
    m = simulate(args.scene, args.output, opt)
    ratio = m["detection_ratio"]
    print(
        f"simulate: {m['simulated_seconds']:.1f} s simulated at {m['real_time_factor']:.2f}× real time; "
        f"goal error {m['goal']['position_error'] * 100:.1f} cm / {m['goal']['heading_error_deg']:.1f}°; "
        f"detected in {m['frames_detected_of_visible']}/{m['frames_visible']} visible frames"
        + (f" ({ratio * 100:.1f} %)" if ratio is not None else "")
        + f" -> {args.output}"
    )
    if not args.no_video:
        print(f"videos: {args.output}/camera.mp4, {args.output}/outside.mp4")
    if m["status"] != "completed":
        d = m["dynamics"]
        print(f"simulate: {m['status']} at t = {d['stopped_at']:.2f} s: {d['reason']}")
        return 1
    return 0
