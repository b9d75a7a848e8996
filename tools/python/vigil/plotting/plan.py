"""The figure of a plan among obstacles, in the manner of the paper's Fig. 6: obstacles and
their dilation by the robot radius, each landmark's free space tinted in its colour, the
roadmaps, the path coloured by its guiding landmark (forward solid, backward dashed), the
switch points and the footprints."""

from __future__ import annotations

import math
from typing import Any

import matplotlib

matplotlib.use("Agg")
import itertools

import matplotlib.pyplot as plt
from matplotlib.patches import PathPatch, Polygon
from matplotlib.path import Path as MplPath

from vigil import footprints
from vigil.scene import Scene

COLOURS = ["tab:orange", "tab:green", "tab:purple", "tab:blue", "tab:red", "tab:brown"]


def _polygon_patch(poly: dict[str, Any], **style) -> PathPatch:
    """A patch for a polygon with holes (even-odd fill)."""
    verts, codes = [], []
    for ring in [poly["exterior"], *poly["holes"]]:
        if len(ring) < 3:
            continue
        verts.extend(ring)
        codes.extend([MplPath.MOVETO] + [MplPath.LINETO] * (len(ring) - 2) + [MplPath.CLOSEPOLY])
    return PathPatch(MplPath(verts, codes), **style)


def plan_figure(
    scene: Scene,
    geometry: dict[str, Any],
    plan: dict[str, Any],
    start,
    goal,
    title: str,
):
    """The figure (matplotlib ``Figure``) of ``plan`` (its document, ``Plan.to_json()`` or a
    ``plan.json`` read back) from ``start`` to ``goal`` (x, y, θ rad) on ``scene``, with what
    the planner built (``Planner.geometry()``)."""
    (x0, y0), (x1, y1) = scene.bounds
    width = 9.0
    fig, ax = plt.subplots(figsize=(width, max(3.0, width * (y1 - y0) / (x1 - x0)) + 0.8))
    names = scene.landmark_names
    colour = {n: COLOURS[i % len(COLOURS)] for i, n in enumerate(names)}
    ax.add_patch(
        Polygon(
            [(x0, y0), (x1, y0), (x1, y1), (x0, y1)], closed=True, fill=False, edgecolor="black"
        )
    )
    # Free spaces (tinted) and roadmaps, per landmark.
    for lm in geometry["landmarks"]:
        c = colour[lm["name"]]
        for poly in lm["free_space"]:
            ax.add_patch(_polygon_patch(poly, facecolor=c, alpha=0.10, edgecolor="none"))
        nodes = lm["roadmap"]["nodes"]
        for a, b in lm["roadmap"]["edges"]:
            ax.plot(
                [nodes[a][0], nodes[b][0]],
                [nodes[a][1], nodes[b][1]],
                "-",
                color=c,
                linewidth=0.5,
                alpha=0.55,
            )
    # The collision-free set's boundary: the obstacles dilated by the radius, the shrunk bounds.
    for poly in geometry["collision_free"]:
        ax.add_patch(
            _polygon_patch(poly, fill=False, edgecolor="0.45", linestyle=":", linewidth=0.8)
        )
    for ob in scene.obstacles:
        ax.add_patch(
            Polygon(ob.polygon, closed=True, facecolor="0.35", edgecolor="black", linewidth=0.8)
        )
    for lm in scene.landmarks:
        x, y, _ = lm.position
        c = colour[lm.name]
        ax.plot(x, y, "s", color=c, markersize=9, markeredgecolor="black")
        if lm.facing is not None:
            f = lm.facing
            ax.annotate(
                "",
                xy=(x + 0.5 * math.cos(f), y + 0.5 * math.sin(f)),
                xytext=(x, y),
                arrowprops={"arrowstyle": "->", "color": c, "linewidth": 1.2},
            )
        ax.annotate(lm.name, (x, y), textcoords="offset points", xytext=(6, 6), fontsize=9)
    # The path, by guiding landmark and direction.
    samples = plan.get("samples") or []
    run: list[dict[str, Any]] = []
    for s in samples + [None]:
        if run and (
            s is None
            or (s["landmark"], s["direction"]) != (run[-1]["landmark"], run[-1]["direction"])
        ):
            if s is not None:
                run.append(s)
            style = "--" if run[0]["direction"] < 0 else "-"
            ax.plot(
                [p["x"] for p in run],
                [p["y"] for p in run],
                style,
                color=colour[run[0]["landmark"]],
                linewidth=2.2,
            )
            run = []
        if s is not None:
            run.append(s)
    prints = footprints.of_document(plan, "plan") if plan.get("footprints") else []
    for foot, x, y, theta in prints:
        ax.add_patch(
            Polygon(
                footprints.sole_corners(x, y, theta),
                closed=True,
                fill=False,
                edgecolor="navy" if foot == "left" else "royalblue",
                linewidth=0.5,
            )
        )
    segs = plan.get("segments") or []
    for a, b in itertools.pairwise(segs):
        if a["landmark"] != b["landmark"]:
            ax.plot(b["start"][0], b["start"][1], "*", color="black", markersize=13, zorder=5)
    for pose, marker in ((start, "o"), (goal, "D")):
        ax.plot(pose[0], pose[1], marker, color="black", markersize=7, zorder=5)
        ax.annotate(
            "",
            xy=(pose[0] + 0.6 * math.cos(pose[2]), pose[1] + 0.6 * math.sin(pose[2])),
            xytext=(pose[0], pose[1]),
            arrowprops={"arrowstyle": "->", "color": "black", "linewidth": 1.4},
        )
    # Legend.
    for n in names:
        ax.plot([], [], "-", color=colour[n], linewidth=2.2, label=f"guided by {n}")
    ax.plot([], [], "--", color="0.3", linewidth=2.2, label="backward")
    ax.plot([], [], "*", color="black", markersize=10, linestyle="none", label="switch")
    ax.plot([], [], ":", color="0.45", label="dilated obstacles")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=4, fontsize=8, frameon=False)
    ax.set_xlim(x0 - 0.2, x1 + 0.2)
    ax.set_ylim(y0 - 0.2, y1 + 0.2)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title, fontsize=10)
    return fig
