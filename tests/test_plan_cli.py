"""``vigil plan`` and ``vigil.planner``: plans on the shipped scenes, checked here by an
independent sample checker written in NumPy (disc clear of the obstacles and inside the bounds,
the guiding landmark in the field of view, in range, unoccluded and within its incidence limit);
exit 1 with a reason when there is no path; exit 2 and nothing written on bad input."""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest

from vigil.planner import Planner

REPO = Path(__file__).resolve().parent.parent
SCENES = REPO / "datasets/scenes"
MULTI = ["obstacles.toml", "two_landmarks.toml", "four_landmarks.toml"]


def wrap(a):
    return (np.asarray(a) + math.pi) % (2 * math.pi) - math.pi


def _cross(ax, ay, bx, by):
    return ax * by - ay * bx


def segment_distance(p, a, b):
    """Distance from points p (N, 2) to segment a–b."""
    ab = b - a
    t = np.clip(((p - a) @ ab) / (ab @ ab), 0.0, 1.0)
    return np.linalg.norm(p - (a + t[:, None] * ab), axis=1)


def inside(p, poly):
    """Even-odd point-in-polygon for points p (N, 2)."""
    x, y = p[:, 0], p[:, 1]
    res = np.zeros(len(p), dtype=bool)
    n = len(poly)
    for i in range(n):
        (x1, y1), (x2, y2) = poly[i], poly[(i + 1) % n]
        crosses = (y1 > y) != (y2 > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xs = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
        res ^= crosses & (x < xs)
    return res


def sight_blocked(p, lm, poly, margin=1e-3):
    """Whether the sightline p → lm properly crosses an edge of poly, ignoring its last mm."""
    d = lm - p
    length = np.linalg.norm(d, axis=1)
    end = lm - d / length[:, None] * margin
    blocked = np.zeros(len(p), dtype=bool)
    n = len(poly)
    for i in range(n):
        a, b = np.asarray(poly[i]), np.asarray(poly[(i + 1) % n])
        d1 = _cross(*(b - a), *(p - a).T)
        d2 = _cross(*(b - a), *(end - a).T)
        d3 = _cross(*(end - p).T, *(a - p).T)
        d4 = _cross(*(end - p).T, *(b - p).T)
        blocked |= (d1 * d2 < 0) & (d3 * d4 < 0)
    return blocked


def check_samples(scene, doc: dict) -> None:
    """The plan document ``doc``'s samples against the rules of ``scene`` (a typed
    ``vigil.scene.Scene``)."""
    rob = scene.robot
    (x0, y0), (x1, y1) = scene.bounds
    s = doc["samples"]
    p = np.array([[q["x"], q["y"]] for q in s])
    th = np.array([q["theta"] for q in s])
    r = rob.radius
    tol = 1e-6
    assert np.all(p[:, 0] >= x0 + r - tol) and np.all(p[:, 0] <= x1 - r + tol)
    assert np.all(p[:, 1] >= y0 + r - tol) and np.all(p[:, 1] <= y1 - r + tol)
    for ob in scene.obstacles:
        poly = ob.polygon
        assert not inside(p, poly).any()
        dmin = np.min(
            [
                segment_distance(p, np.array(poly[i]), np.array(poly[(i + 1) % len(poly)]))
                for i in range(len(poly))
            ],
            axis=0,
        )
        assert dmin.min() >= r - tol, f"clearance {dmin.min():.6f} < radius {r}"
    lms = {lm.name: lm for lm in scene.landmarks}
    lo, hi = rob.fov
    rmin, rmax = rob.range
    for name in {q["landmark"] for q in s}:
        mask = np.array([q["landmark"] == name for q in s])
        lm = lms[name]
        lxy = np.array(lm.position[:2])
        d = lxy - p[mask]
        phi = wrap(np.arctan2(d[:, 1], d[:, 0]) - th[mask])
        assert np.allclose(phi, [q["phi"] for q, m in zip(s, mask, strict=True) if m], atol=1e-9)
        assert phi.min() >= lo - tol and phi.max() <= hi + tol, name
        dist = np.linalg.norm(d, axis=1)
        assert dist.min() >= rmin - tol and dist.max() <= rmax + tol
        for ob in scene.obstacles:
            assert not sight_blocked(p[mask], lxy, ob.polygon).any(), f"{name} occluded"
        if lm.facing is not None:
            n = np.array([math.cos(lm.facing), math.sin(lm.facing)])
            inc = np.arccos(np.clip((-d / dist[:, None]) @ n, -1, 1))
            assert inc.max() <= lm.max_incidence + tol


@pytest.mark.parametrize("name", MULTI)
def test_vigil_plan_on_the_shipped_scenes(vigil, tmp_path, name):
    out = tmp_path / "plan.json"
    png = tmp_path / "plan.png"
    res = vigil("plan", f"datasets/scenes/{name}", "-o", str(out), "--png", str(png))
    assert res.returncode == 0, res.stderr
    assert png.stat().st_size > 10_000
    doc = json.loads(out.read_text())
    assert doc["status"] == "ok" and "reason" not in doc
    for seg in doc["segments"]:
        assert seg["primitive"] in ("spiral+", "spiral-", "line", "rotation")
        assert seg["direction"] in (-1, 0, 1)
        assert (seg["direction"] == 0) == (seg["primitive"] == "rotation")
    planner = Planner(SCENES / name)
    q = planner.scene.planner.q_backward
    segs = doc["segments"]
    assert doc["length"] == pytest.approx(sum(g["length"] for g in segs), rel=1e-9)
    recount = sum(g["length"] * (q if g["direction"] < 0 else 1.0) for g in segs)
    assert doc["cost"] == pytest.approx(recount, rel=1e-9)
    backward = sum(g["length"] for g in segs if g["direction"] < 0)
    assert doc["backward_fraction"] == pytest.approx(backward / doc["length"], rel=1e-9)
    # samples every ≤ 1 cm and ≤ 1°, continuous from start to goal
    s = doc["samples"]
    xy = np.array([[q["x"], q["y"]] for q in s])
    steps = np.linalg.norm(np.diff(xy, axis=0), axis=1)
    turns = np.abs(wrap(np.diff([q["theta"] for q in s])))
    assert steps.max() <= 0.01 + 1e-9 and turns.max() <= math.radians(1) + 1e-9
    (sx, sy, _), (gx, gy, _) = planner.query()
    assert xy[0] == pytest.approx([sx, sy]) and xy[-1] == pytest.approx([gx, gy])
    check_samples(planner.scene, doc)
    # gaze schedule: consecutive intervals covering the path, landmarks as in the segments
    gaze = doc["gaze"]
    assert gaze[0]["s_from"] == 0 and gaze[-1]["s_to"] == pytest.approx(doc["length"])
    for a, b in itertools.pairwise(gaze):
        assert a["s_to"] == pytest.approx(b["s_from"]) and a["landmark"] != b["landmark"]
    assert len(gaze) - 1 == doc["stats"]["switches"]
    feet = doc["footprints"]
    assert len(feet) >= 10 and {f["foot"] for f in feet} == {"left", "right"}


def test_the_python_planner_answers_several_queries_deterministically():
    planner = Planner(SCENES / "two_landmarks.toml")
    a = planner.plan()
    b = planner.plan()
    da, db = a.to_json(), b.to_json()
    da["stats"].pop("time_ms"), db["stats"].pop("time_ms")
    assert a.ok and da == db, "same scene, same seed: the same plan"
    assert a.stats["switches"] >= 1 and len(a.switches()) == a.stats["switches"]
    other = planner.plan((2.0, 1.0, math.radians(100)), (8.0, 1.0, math.radians(90)), seed=5)
    assert other.ok
    check_samples(planner.scene, other.to_json())
    geo = planner.geometry()
    assert [lm["name"] for lm in geo["landmarks"]] == ["closet", "screen"]
    assert all(len(lm["roadmap"]["edges"]) > 10 for lm in geo["landmarks"])
    with pytest.raises(ValueError, match="start"):
        planner.plan((5.0, 4.0, 0.0), (8.5, 1.5, 1.5))  # inside the central obstacle
    with pytest.raises(ValueError, match="start"):
        planner.plan((float("nan"), 1.0, 0.0), (8.5, 1.5, 1.5))


def test_no_path_exits_1_and_writes_the_reason(vigil, tmp_path):
    out = tmp_path / "plan.json"
    # just south of the partition wall, facing the closet it hides
    heading = math.degrees(math.atan2(5.8 - 2.1, 4.0 - 3.5))
    res = vigil(
        "plan", "datasets/scenes/obstacles.toml", "-o", str(out), "--start", f"3.5,2.1,{heading}"
    )
    assert res.returncode == 1, res.stderr
    doc = json.loads(out.read_text())
    assert doc["status"] == "no_path" and "occluded by obstacle[0]" in doc["reason"]
    assert "no path" in res.stderr


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--start", "5,4,0"], "start: (5, 4) lies inside obstacle[0]"),
        (["--goal", "-1,2,-60"], "goal"),
        (["--start", "1,2"], "--start: expected 3 comma-separated numbers"),
        (["--png", "plan.jpg"], "--png: the file name must end in .png"),
        (["--seed", "-3"], "--seed: must be a non-negative integer"),
    ],
)
def test_bad_input_exits_2_and_writes_nothing(vigil, tmp_path, args, message):
    out = tmp_path / "plan.json"
    res = vigil("plan", "datasets/scenes/two_landmarks.toml", "-o", str(out), *args)
    assert res.returncode == 2, res.stderr
    assert message in res.stderr
    assert list(tmp_path.iterdir()) == []


def test_a_malformed_scene_exits_2_naming_the_file(vigil, tmp_path):
    out = tmp_path / "plan.json"
    res = vigil("plan", "tests/data/bad_scenes/range_inverted.toml", "-o", str(out))
    assert res.returncode == 2
    assert "range_inverted.toml:9:1: robot.range" in res.stderr
    assert not out.exists()
