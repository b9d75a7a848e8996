"""Plots of the walking closed loop (``cargo run -p vigil-servo --example walking_loop -- DIR``):
``servo-standing.png`` (visual error while standing, log scale, with the fitted rate),
``servo-walking.png`` (the whole run: error, walking phase, tag switch) and
``servo-occlusion.png`` (the occlusion timeline: error, detections and predicted ticks).

    .venv/bin/python servo/examples/plot_walking_loop.py DIR OUT_DIR
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

OCCLUSION = (6.0, 7.0)


def load(path: Path) -> dict[str, np.ndarray]:
    data = np.genfromtxt(path, delimiter=",", names=True)
    return {name: data[name] for name in data.dtype.names}


def standing(d: dict[str, np.ndarray], out: Path) -> float:
    keep = d["t"] <= 2.0
    t, e = d["t"][keep], d["true_error"][keep]
    slope, intercept = np.polyfit(t, np.log(e), 1)
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.semilogy(d["t"][d["t"] <= 5.0], d["true_error"][d["t"] <= 5.0], lw=1, label="true error")
    ax.semilogy(
        d["t"][d["t"] <= 5.0], d["error"][d["t"] <= 5.0], lw=0.6, alpha=0.7, label="servo's error"
    )
    ax.semilogy(
        t,
        np.exp(intercept + slope * t),
        "k--",
        lw=0.8,
        label=f"fit over 0–2 s: rate {-slope:.3f} /s",
    )
    ax.set_xlabel("t (s)")
    ax.set_ylabel("‖s − s*‖ (normalised)")
    ax.set_title("Standing: visual error (λ = 2 /s)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "servo-standing.png", dpi=120)
    plt.close(fig)
    return -slope


def walking(d: dict[str, np.ndarray], s: dict[str, np.ndarray], out: Path) -> None:
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    ax.semilogy(d["t"], d["true_error"], lw=0.8, label="tag A guiding")
    ax.semilogy(s["t"], s["true_error"], lw=0.8, label="switch to tag B at 8.51 s (continuity)")
    walk = d["t"][d["walking"] > 0]
    for a in (ax, bx):
        a.axvspan(walk[0], walk[-1], color="0.92", zorder=0)
        a.axvspan(*OCCLUSION, color="tab:red", alpha=0.12, zorder=0)
    ax.set_ylabel("true ‖s − s*‖")
    ax.set_title("Walking: visual error (grey: CoM moving; red: 1 s occlusion)")
    ax.legend(fontsize=8)
    bx.plot(s["t"], s["gaze_qdot_change"], lw=0.6, label="chest + neck |Δq̇|∞ per tick (switch run)")
    bx.set_ylabel("rad/s")
    bx.set_xlabel("t (s)")
    bx.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "servo-walking.png", dpi=120)
    plt.close(fig)


def occlusion(d: dict[str, np.ndarray], out: Path) -> None:
    keep = (d["t"] >= OCCLUSION[0] - 1.0) & (d["t"] <= OCCLUSION[1] + 1.0)
    t = d["t"][keep]
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(7, 4.5), sharex=True, height_ratios=[3, 1])
    ax.plot(t, d["error"][keep], lw=0.9, label="servo's error (measured or predicted features)")
    ax.plot(t, d["true_error"][keep], lw=0.9, ls="--", label="true error")
    ax.axvspan(*OCCLUSION, color="tab:red", alpha=0.12)
    ax.set_ylabel("‖s − s*‖")
    ax.set_title("Occlusion of the guiding tag: prediction from the robot's own motion")
    ax.legend(fontsize=8)
    frames = d["frame"][keep] > 0
    found = frames & (d["detected"][keep] > 0)
    lost = frames & ~found
    bx.plot(t[found], np.ones(found.sum()), "|", color="tab:green", label="frame, tag found")
    bx.plot(t[lost], np.zeros(lost.sum()), "|", color="tab:red", label="frame, tag lost")
    bx.set_yticks([0, 1], ["lost", "found"])
    bx.set_ylim(-0.5, 1.5)
    bx.set_xlabel("t (s)")
    bx.legend(fontsize=7, loc="center right")
    fig.tight_layout()
    fig.savefig(out / "servo-occlusion.png", dpi=120)
    plt.close(fig)


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    src, out = Path(argv[0]), Path(argv[1])
    out.mkdir(parents=True, exist_ok=True)
    d, s = load(src / "walking.csv"), load(src / "switch.csv")
    rate = standing(d, out)
    walking(d, s, out)
    occlusion(d, out)
    print(f"fitted standing rate {rate:.3f} /s; plots in {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
