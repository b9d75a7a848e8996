"""Figures like the paper's from a ``vigil simulate`` run folder (``world.xml``,
``trajectory.npz``, ``frames.json``, ``plan.json``): ``vigil figure paper RUN -o OUT``.

- ``snapshots.png`` (the paper's Fig. 7, right column): the humanoid at evenly spaced times of
  the walk, seen from a free camera behind and above it, the time and the guiding landmark on
  each;
- ``topview.png`` (Fig. 10): the obstacles, landmarks, the plan's path and footprints from
  above, with the head camera's position at every second of the walk and its gaze ray to the
  landmark guiding it then, coloured by landmark;
- ``switches.png`` (Fig. 9 last row, Fig. 12 l–n): the head camera's frame 0.5 s before, at
  and 0.5 s after each change of guiding landmark, re-rendered from the recorded
  configurations, with the ground truth's visible landmarks named.

Rendering and plotting only: every number comes from the run's files. Each image is written to
a temporary file beside its target and renamed."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import numpy as np

from vigil import footprints
from vigil.errors import UserError
from vigil.scene import Scene

SNAPSHOTS = 6
SNAPSHOT_SIZE = (400, 300)
COLOURS = [(31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189)]


def _write_png(path: Path, rgb: np.ndarray) -> None:
    import cv2

    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=".png", dir=path.parent)
    os.close(fd)
    try:
        if not cv2.imwrite(tmp, np.ascontiguousarray(rgb[..., ::-1])):
            raise OSError(f"{path}: cannot write the image")
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _label(img: np.ndarray, lines: list[str]) -> np.ndarray:
    import cv2

    out = np.ascontiguousarray(img.copy())
    for i, text in enumerate(lines):
        y = 18 + 18 * i
        cv2.putText(out, text, (7, y), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 3, cv2.LINE_AA)
        cv2.putText(out, text, (7, y), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1)
    return out


def _grid(images: list[np.ndarray], columns: int) -> np.ndarray:
    h, w = images[0].shape[:2]
    rows = -(-len(images) // columns)
    canvas = np.full((rows * h, columns * w, 3), 255, np.uint8)
    for k, img in enumerate(images):
        r, c = divmod(k, columns)
        canvas[r * h : (r + 1) * h, c * w : (c + 1) * w] = img
    return canvas


class Run:
    """A ``vigil simulate`` output folder, read."""

    def __init__(self, folder: Path):
        self.folder = Path(folder)
        needed = ["world.xml", "trajectory.npz", "frames.json", "plan.json"]
        missing = [n for n in needed if not (self.folder / n).is_file()]
        if missing:
            raise UserError(
                f"{self.folder}: not a `vigil simulate` output folder (missing "
                f"{', '.join(missing)})"
            )
        import mujoco

        try:
            self.model = mujoco.MjModel.from_xml_path(str(self.folder / "world.xml"))
            tr = np.load(self.folder / "trajectory.npz")
            self.t, self.q, self.guiding = tr["t"], tr["q"], tr["guiding"]
            self.frames = json.loads((self.folder / "frames.json").read_text())["frames"]
            self.plan = json.loads((self.folder / "plan.json").read_text())
        except (ValueError, KeyError, OSError) as e:
            raise UserError(f"{self.folder}: cannot read the run: {e}") from e
        if self.q.ndim != 2 or self.q.shape[1] != self.model.nq or len(self.t) != len(self.q):
            raise UserError(
                f"{self.folder}: trajectory.npz's q is {self.q.shape}, the world has nq = "
                f"{self.model.nq}"
            )
        if len(self.t) < 2:
            raise UserError(f"{self.folder}: the run has fewer than two ticks")
        self.names = list(dict.fromkeys(s["landmark"] for s in self.plan["samples"]))
        self.name_of = {f["guiding"]: f["guiding_name"] for f in self.frames}

    def tick(self, t: float) -> int:
        return int(np.clip(np.searchsorted(self.t, t), 0, len(self.t) - 1))

    def switches(self) -> list[int]:
        """The ticks where the guiding landmark changes."""
        return [int(i) for i in np.flatnonzero(np.diff(self.guiding)) + 1]


def snapshots(run: Run, out: Path, renderer) -> Path:
    times = np.linspace(run.t[0], run.t[-1], SNAPSHOTS)
    images = []
    for t in times:
        k = run.tick(t)
        q = run.q[k]
        renderer.set_configuration(q)
        heading = 2.0 * np.arctan2(q[6], q[3])  # yaw of the base quaternion (w, x, y, z)
        img = renderer.view(
            lookat=np.array([q[0], q[1], 0.8]),
            distance=4.5,
            azimuth=float(np.degrees(heading)) + 50.0,
            elevation=-40.0,
            size=SNAPSHOT_SIZE,
        )
        name = run.name_of.get(int(run.guiding[k]), str(run.guiding[k]))
        images.append(_label(img, [f"t = {t:.1f} s", f"guided by {name}"]))
    path = out / "snapshots.png"
    _write_png(path, _grid(images, 3))
    return path


def topview(run: Run, out: Path, scene: Scene) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from vigil.plotting.synthesis import save

    fig, ax = plt.subplots(figsize=(9, 6))
    for ob in scene.obstacles:
        p = np.array(ob.polygon)
        ax.fill(p[:, 0], p[:, 1], color="0.6", zorder=1)
    xy = np.array([[s["x"], s["y"]] for s in run.plan["samples"]])
    ax.plot(xy[:, 0], xy[:, 1], "-", color="0.3", linewidth=0.8, zorder=2, label="plan")
    prints = footprints.of_document(run.plan, str(run.folder / "plan.json"))
    feet = np.array([[f.x, f.y] for f in prints])
    ax.plot(feet[:, 0], feet[:, 1], ".", color="0.5", markersize=2, zorder=2)
    landmarks = {lm.name: np.array(lm.position[:2]) for lm in scene.landmarks}
    colour = {n: np.array(COLOURS[i % len(COLOURS)]) / 255 for i, n in enumerate(landmarks)}
    for f in run.frames[:: max(1, round(1.0 / max(1e-9, _frame_period(run))))]:
        cam = np.array(f["camera_pose"])[:2, 3]
        target = landmarks[f["guiding_name"]]
        c = colour[f["guiding_name"]]
        ax.plot([cam[0], target[0]], [cam[1], target[1]], "-", color=c, alpha=0.35, lw=0.7)
        ax.plot(cam[0], cam[1], "o", color=c, markersize=3, zorder=3)
    for n, p in landmarks.items():
        ax.plot(p[0], p[1], "s", color=colour[n], markersize=9, zorder=4)
        ax.annotate(n, p, textcoords="offset points", xytext=(6, 6), fontsize=9)
    (x0, y0), (x1, y1) = scene.bounds
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("head camera every second and its gaze ray to the guiding landmark")
    path = out / "topview.png"
    save(fig, path)
    plt.close(fig)
    return path


def _frame_period(run: Run) -> float:
    if len(run.frames) < 2:
        return 1.0
    return float(run.frames[1]["t"] - run.frames[0]["t"])


def switches(run: Run, out: Path, renderer, size: tuple[int, int]) -> Path | None:
    ticks = run.switches()
    if not ticks:
        return None
    from vigil.simulate import HEAD_CAMERA

    rows = []
    for k in ticks:
        for dt in (-0.5, 0.0, 0.5):
            j = run.tick(run.t[k] + dt)
            renderer.set_configuration(run.q[j])
            img = renderer.camera(HEAD_CAMERA, size=size).image
            frame = min(run.frames, key=lambda f: abs(f["t"] - run.t[j]))
            seen = [
                n
                for n, v in zip(
                    run.names_in_scene, frame["truth"]["landmarks_visible"], strict=True
                )
                if v
            ]
            name = run.name_of.get(int(run.guiding[j]), str(run.guiding[j]))
            rows.append(
                _label(
                    img,
                    [
                        f"t = {run.t[j]:.1f} s ({dt:+.1f})",
                        f"guided by {name}",
                        f"in view: {', '.join(seen) or 'none'}",
                    ],
                )
            )
    path = out / "switches.png"
    _write_png(path, _grid(rows, 3))
    return path


def make(run_folder: Path, out: Path, scene: Scene, camera_size=(320, 240)) -> list[Path]:
    """Writes the three figures of ``run_folder`` (a run on ``scene``) into ``out``; returns
    the files written."""
    from vigil import render

    run = Run(run_folder)
    run.names_in_scene = scene.landmark_names
    out.mkdir(parents=True, exist_ok=True)
    written = []
    with render.Renderer(run.model, offsamples=0) as renderer:
        written.append(snapshots(run, out, renderer))
        written.append(topview(run, out, scene))
        s = switches(run, out, renderer, camera_size)
        if s is not None:
            written.append(s)
    return written
