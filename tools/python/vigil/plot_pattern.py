"""Figure of a ZMP preview-control walking pattern: reference ZMP, cart-table ZMP and CoM against
time (x and y) and in the ground plane with the footprints.

Input: the JSON written by ``cargo run --release -p vigil-wholebody --example pattern_demo --
OUT.json`` (``{"params": …, "pattern": …}``, world frame, metres, seconds).

    python -m vigil.plot_pattern OUT.json docs/img/zmp-com.png
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Polygon

from vigil.footprints import sole_corners

COLOURS = {
    "ref": "0.55",
    "zmp": "tab:red",
    "com": "tab:blue",
    "left": "tab:green",
    "right": "tab:orange",
}


def plot(document: dict, out: Path) -> Path:
    """Draws the three panels of ``document`` into ``out`` (PNG); returns ``out``."""
    pattern, params = document["pattern"], document["params"]
    t = np.asarray(pattern["t"])
    zmp_ref = np.asarray(pattern["zmp_reference"])
    zmp = np.asarray(pattern["zmp"])
    com = np.asarray(pattern["com"])
    support = np.asarray(pattern["support"])
    sole = params["sole"]

    fig = plt.figure(figsize=(12, 8), layout="constrained")
    grid = fig.add_gridspec(2, 2, width_ratios=[1.25, 1])
    for row, (axis, name) in enumerate([(0, "x"), (1, "y")]):
        ax = fig.add_subplot(grid[row, 0])
        single = support != 0
        ax.fill_between(
            t,
            0,
            1,
            where=single,
            transform=ax.get_xaxis_transform(),
            color="0.93",
            step="mid",
            label="single support" if row == 0 else None,
        )
        ax.plot(t, zmp_ref[:, axis], color=COLOURS["ref"], lw=3, alpha=0.6, label="reference ZMP")
        ax.plot(t, zmp[:, axis], color=COLOURS["zmp"], lw=1, label="cart-table ZMP")
        ax.plot(t, com[:, axis], color=COLOURS["com"], lw=1.5, label="CoM")
        ax.set_xlabel("t [s]")
        ax.set_ylabel(f"{name} [m]")
        ax.grid(alpha=0.3)
        if row == 0:
            ax.legend(loc="upper left", fontsize=8)

    ax = fig.add_subplot(grid[:, 1])
    for step in pattern["footsteps"]:
        corners = sole_corners(step["x"], step["y"], step["theta"], (sole["length"], sole["width"]))
        ax.add_patch(
            Polygon(corners, closed=True, fill=False, lw=0.8, edgecolor=COLOURS[step["foot"]])
        )
    ax.plot(
        zmp_ref[:, 0], zmp_ref[:, 1], color=COLOURS["ref"], lw=3, alpha=0.6, label="reference ZMP"
    )
    ax.plot(zmp[:, 0], zmp[:, 1], color=COLOURS["zmp"], lw=1, label="cart-table ZMP")
    ax.plot(com[:, 0], com[:, 1], color=COLOURS["com"], lw=1.5, label="CoM")
    ax.plot([], [], color=COLOURS["left"], lw=0.8, label="left footprints")
    ax.plot([], [], color=COLOURS["right"], lw=0.8, label="right footprints")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    error = np.max(np.hypot(*(zmp - zmp_ref).T))
    preview = params["preview"]
    fig.suptitle(
        f"ZMP preview control (cart-table, z_c = {preview['com_height']} m, "
        f"T = {preview['sample_period'] * 1e3:g} ms, preview {preview['preview_time']} s): "
        f"{len(pattern['footsteps'])} footprints, max |ZMP − ref| = {error * 1e3:.1f} mm"
    )
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=130)
    plt.close(fig)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("pattern_json", type=Path, help="JSON written by the pattern_demo example")
    parser.add_argument("out", type=Path, help="PNG to write")
    args = parser.parse_args(argv)
    document = json.loads(args.pattern_json.read_text())
    print(f"wrote {plot(document, args.out)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
