"""Figures of the free-space synthesis: the plane partition by optimal word (paper Fig. 2)
and the effect of the backward penalty Q on one query, with footprints (paper Fig. 3)."""

from __future__ import annotations

import math
import os
import tempfile
from collections import Counter
from pathlib import Path as FilePath

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Patch, Polygon

from vigil import footprints, synthesis

START = (1.0, 0.0, math.pi)
LANDMARK = (0.0, 0.0)


def save(fig, out: FilePath) -> list[FilePath]:
    """Writes ``out`` (.png or .svg) or, without a suffix, both; returns the files written."""
    if out.suffix in (".png", ".svg"):
        targets = [out]
    else:
        targets = [out.with_name(out.name + ".png"), out.with_name(out.name + ".svg")]
    written = []
    try:
        for target in targets:
            target.parent.mkdir(parents=True, exist_ok=True)
            # A temporary file beside the target, renamed: no half-written figure.
            fd, tmp = tempfile.mkstemp(
                prefix=f".{target.stem}.", suffix=target.suffix, dir=target.parent
            )
            os.close(fd)
            try:
                fig.savefig(
                    tmp,
                    dpi=150,
                    bbox_inches="tight",
                    metadata={"Date": None} if target.suffix == ".svg" else None,
                )
                os.chmod(tmp, 0o644)
                os.replace(tmp, target)
            finally:
                FilePath(tmp).unlink(missing_ok=True)
            written.append(target)
    finally:
        plt.close(fig)
    return written


def region_labels(fov, q: float, extent: float, n: int) -> tuple[np.ndarray, list[str]]:
    """(n, n) integer labels of the optimal word at each goal of the square [−extent, extent]²
    (start at (1, 0) facing the landmark at the origin) and the word of each label."""
    xs = np.linspace(-extent, extent, n)
    gx, gy = np.meshgrid(xs, xs[::-1])
    goals = np.column_stack([gx.ravel(), gy.ravel()])
    words = synthesis.partition(START, LANDMARK, fov, q, goals, r_min=1e-9)
    order = [w for w, _ in Counter(words).most_common()]
    index = {w: i for i, w in enumerate(order)}
    return np.array([index[w] for w in words]).reshape(n, n), order


FAMILIES = [
    "L (forward)",
    "L (backward)",
    "L S+",
    "S+ L",
    "S+ R S-",
    "L S+ R S-",
    "S+ R S- L",
    "L S+ R S- L",
    "S+ R L",
    "L S+ R L",
]


def word_colour(word: str) -> tuple[float, float, float]:
    """One hue per word family, dark for the S+-first word and light for its mirror image;
    grey for the W9 wedge, white for refused goals, black for anything unexpected."""
    if word == "W9":
        return (0.5, 0.5, 0.5)
    if word == "":
        return (1.0, 1.0, 1.0)
    mirror = word.replace("S+", "S?").replace("S-", "S+").replace("S?", "S-")
    tab20 = plt.get_cmap("tab20").colors
    # tab20's ten hue pairs without its grey pair (7), plus tab20b's first blue pair.
    pairs = [(tab20[2 * h], tab20[2 * h + 1]) for h in (0, 1, 2, 3, 4, 5, 6, 8, 9)]
    tab20b = plt.get_cmap("tab20b").colors
    pairs.append((tab20b[0], tab20b[2]))
    for (dark, light), family in zip(pairs, FAMILIES, strict=True):
        if word == family:
            return dark
        if mirror == family:
            return light
    return (0.0, 0.0, 0.0)


def regions_figure(fov, q: float, extent: float = 3.0, n: int = 700):
    """The plane partition by optimal word, with legend, landmark and start marked."""
    labels, words = region_labels(fov, q, extent, n)
    colours = [word_colour(w) for w in words]
    rgb = np.array(colours)[labels]
    edges = np.zeros(labels.shape, bool)
    edges[:-1, :] |= labels[:-1, :] != labels[1:, :]
    edges[:, :-1] |= labels[:, :-1] != labels[:, 1:]
    rgb[edges] = 0.0
    fig, ax = plt.subplots(figsize=(7.8, 6.2))
    ax.imshow(
        rgb, extent=(-extent, extent, -extent, extent), interpolation="nearest", rasterized=True
    )
    ax.plot(*LANDMARK, marker="*", color="k", markersize=14, markerfacecolor="gold", zorder=3)
    ax.annotate("landmark", LANDMARK, xytext=(6, -14), textcoords="offset points", fontsize=8)
    ax.plot(
        START[0], START[1], marker="o", color="k", markerfacecolor="white", markersize=8, zorder=3
    )
    ax.arrow(
        START[0],
        START[1],
        0.3 * math.cos(START[2]),
        0.3 * math.sin(START[2]),
        width=0.015,
        color="k",
        zorder=3,
    )
    ax.annotate("start", START[:2], xytext=(6, 8), textcoords="offset points", fontsize=8)
    lo, hi = synthesis.fov_bounds(fov)
    ax.set_title(
        f"Optimal word by goal position — FOV [{math.degrees(lo):.0f}°, {math.degrees(hi):.0f}°], Q = {q:g}",
        fontsize=10,
    )
    ax.set_xlabel("x (units of the start distance)")
    ax.set_ylabel("y")
    handles = [
        Patch(
            facecolor=c,
            edgecolor="k",
            label=("W9: no optimum (ε-optimal)" if w == "W9" else w or "refused"),
        )
        for w, c in zip(words, colours, strict=True)
    ]
    ax.legend(
        handles=handles, loc="center left", bbox_to_anchor=(1.02, 0.5), fontsize=8, title="word"
    )
    return fig


def draw_path(ax, path, step_length: float, step_width: float, colour: str, label: str) -> None:
    """Forward parts solid, backward parts dashed, rotations as dots, footprints as outlines."""
    samples = path.sample(0.005, math.radians(1.0))
    for seg in path.segments:
        if seg["kind"] == "rotate":
            ax.plot(seg["start"][0], seg["start"][1], "o", color=colour, markersize=4)
    dirs = samples[:, 4]
    for direction, style in ((1, "-"), (-1, "--")):
        mask = dirs == direction
        segs = np.where(mask, 0, 1).cumsum()
        for k in np.unique(segs[mask]):
            idx = np.where(mask & (segs == k))[0]
            idx = np.concatenate([[max(idx[0] - 1, 0)], idx])
            ax.plot(samples[idx, 0], samples[idx, 1], style, color=colour, linewidth=2)
    for foot, x, y, th in path.footprints(step_length, step_width):
        corners = footprints.sole_corners(x, y, th)
        ax.add_patch(
            Polygon(
                corners,
                closed=True,
                fill=False,
                edgecolor="navy" if foot == "left" else "royalblue",
                linewidth=0.6,
            )
        )
    ax.plot([], [], "-", color=colour, label=f"{label}: forward")
    ax.plot([], [], "--", color=colour, label=f"{label}: backward")


def backward_parts(path) -> tuple[float, float]:
    """Lengths (m) of the backward spirals and of the backward lines of a synthesis path."""
    spiral = sum(
        s["length"] for s in path.segments if s["direction"] == "backward" and s["kind"] == "spiral"
    )
    line = sum(
        s["length"] for s in path.segments if s["direction"] == "backward" and s["kind"] == "line"
    )
    return spiral, line


def q_sweep(fov, start, goal, landmark, qs) -> dict[str, list]:
    """The optimal path of one query for each backward penalty in ``qs``: its word, cost and
    the lengths of its backward spirals and backward lines."""
    out: dict[str, list] = {"q": [], "word": [], "cost": [], "spiral": [], "line": []}
    for q in qs:
        path = synthesis.shortest(start, goal, landmark, fov, q=float(q))
        spiral, line = backward_parts(path)
        out["q"].append(float(q))
        out["word"].append(path.word)
        out["cost"].append(path.cost)
        out["spiral"].append(spiral)
        out["line"].append(line)
    return out


def spiral_free_threshold(fov) -> float | None:
    """The Q from which the backward leg of a V has no spiral, −1/cos 2Φ (``docs/synthesis.md``
    §4, "Large Q"), for a symmetric field of view of half-angle Φ > 45°; None otherwise."""
    lo, hi = synthesis.fov_bounds(fov)
    if not math.isclose(-lo, hi) or hi <= math.pi / 4:
        return None
    return -1.0 / math.cos(2 * hi)


def q_effect_figure(
    fov,
    q: float,
    start,
    goal,
    landmark,
    step_length: float,
    step_width: float,
    sweep: tuple[float, float] = (1.0, 4.0),
):
    """The same query at Q = 1 and Q = ``q``, one panel each, with footprints, and below them
    the lengths of the backward spirals and lines of its optimal path against Q over ``sweep``."""
    fig = plt.figure(figsize=(6.5, 10.2), layout="constrained")
    grid = fig.add_gridspec(3, 1, height_ratios=(1.0, 1.0, 0.62))
    axes = [fig.add_subplot(grid[0])]
    axes.append(fig.add_subplot(grid[1], sharex=axes[0], sharey=axes[0]))
    for ax, qq, colour in zip(axes, (1.0, q), ("crimson", "darkorange"), strict=True):
        path = synthesis.shortest(start, goal, landmark, fov, q=qq)
        draw_path(ax, path, step_length, step_width, colour, f"Q = {qq:g}")
        spiral, line = backward_parts(path)
        ax.plot(*landmark, marker="*", color="k", markerfacecolor="gold", markersize=14)
        for pose, name in ((start, "start"), (goal, "goal")):
            ax.plot(pose[0], pose[1], "o", color="k", markerfacecolor="white")
            ax.annotate(name, pose[:2], xytext=(6, 6), textcoords="offset points", fontsize=8)
        ax.set_title(
            f"Q = {qq:g}: {path.word.strip('R ').strip()} — cost {path.cost:.2f} m, "
            f"backward spiral {spiral:.2f} m, backward line {line:.2f} m",
            fontsize=8.5,
        )
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="lower left")
        ax.set_ylabel("y (m)")
    axes[-1].set_xlabel("x (m)")
    qs = np.linspace(sweep[0], sweep[1], 61)
    data = q_sweep(fov, start, goal, landmark, qs)
    ax = fig.add_subplot(grid[2])
    ax.plot(data["q"], data["spiral"], "-", color="tab:purple", label="backward spiral")
    ax.plot(data["q"], data["line"], "-", color="tab:green", label="backward line")
    ax.axvline(q, color="darkorange", linewidth=1, label=f"Q = {q:g} (panel above)")
    threshold = spiral_free_threshold(fov)
    if threshold is not None and sweep[0] <= threshold <= sweep[1]:
        ax.axvline(
            threshold, color="k", linestyle=":", linewidth=1, label=f"−1/cos 2Φ = {threshold:.2f}"
        )
    ax.set_xlabel("backward penalty Q")
    ax.set_ylabel("length (m)")
    ax.set_title("Backward part of the optimal path against Q", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    lo, hi = synthesis.fov_bounds(fov)
    fig.suptitle(
        f"Effect of the backward penalty (FOV [{math.degrees(lo):.0f}°, {math.degrees(hi):.0f}°]); "
        f"footprints every {step_length:g} m, {step_width:g} m apart",
        fontsize=9,
    )
    return fig
