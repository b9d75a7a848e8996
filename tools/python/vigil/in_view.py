"""The paper's promise, measured on a run's frames: that some landmark is always in the head
camera's view. From the per-frame ground truth (``World.truth``: every landmark's
``visible`` = inside the image, unoccluded, within its incidence limit, ≥ 20 px across) as
``vigil.simulate`` records it in ``frames.json``.
"""

from __future__ import annotations

from typing import Any


def longest_gap(t: list[float], flags: list[bool], period: float) -> tuple[float, int, int] | None:
    """The longest run of consecutive frames whose flag is False: (seconds, first index, last
    index), None when every flag is True. A run lasts from its first frame's time to the time
    of the next frame (the first one flagged again), or to the last frame's time plus
    ``period`` when the run reaches the end: one frame alone is one frame period. Ties go to
    the earliest run."""
    best = None
    start = None
    for i, ok in enumerate([*flags, True]):
        if not ok and start is None:
            start = i
        elif ok and start is not None:
            end = i - 1
            stop = t[i] if i < len(t) else t[end] + period
            seconds = stop - t[start]
            if best is None or seconds > best[0]:
                best = (seconds, start, end)
            start = None
    return best


def summary(frames: list[dict[str, Any]], names: list[str], period: float) -> dict[str, Any]:
    """``in_view`` of ``metrics.json``: the share of frames with some landmark visible, with the
    guiding one visible, the guiding one detected (or tracked) of its visible frames, and the
    longest stretch with none visible: seconds, times of its first frame and of the frame
    ending it, the robot's planar position at its first and last frame, and the landmarks that
    guided during it."""
    n = len(frames)
    t = [f["t"] for f in frames]
    anyv = [bool(f["truth"]["any_visible"]) for f in frames]
    guiding = [bool(f["truth"]["visible"]) for f in frames]
    seen = [f["detected"] for f in frames if f["truth"]["visible"]]
    gap = longest_gap(t, anyv, period)
    longest = None
    if gap is not None:
        seconds, a, b = gap
        during = [names[f["guiding"]] for f in frames[a : b + 1]]
        longest = {
            "seconds": seconds,
            "frames": b - a + 1,
            "t_start": t[a],
            "t_end": t[a] + seconds,
            "xy_start": frames[a]["base_xy"],
            "xy_end": frames[b]["base_xy"],
            "guiding": list(dict.fromkeys(during)),
        }
    return {
        "frames": n,
        "any_share": sum(anyv) / n if n else None,
        "guiding_share": sum(guiding) / n if n else None,
        "guiding_detected_share": sum(seen) / len(seen) if seen else None,
        "per_landmark_share": {
            name: sum(f["truth"]["landmarks_visible"][k] for f in frames) / n if n else None
            for k, name in enumerate(names)
        },
        "longest_gap": longest,
        "definition": "frames whose ground truth (World.truth) counts a landmark visible; "
        "guiding_detected_share: the guiding landmark detected or tracked, of the frames it is "
        "visible in; longest_gap: consecutive frames with no landmark visible, t_end the time "
        "of the next frame with one (or the run's end)",
    }
