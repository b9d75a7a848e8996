"""``vigil walk``: a footprint list becomes a whole-body walk with its files, and every kind of bad
input is refused with the footprint index (or file line) and the reason, leaving no output."""

from __future__ import annotations

import json
import math
from pathlib import Path

import mujoco
import numpy as np
import pytest

from vigil.video import probe

REPO = Path(__file__).resolve().parent.parent
MJCF = REPO / "datasets/robots/hrp2c/hrp2c.xml"


def straight_walk(steps: int, length: float = 0.2, turn: float = 0.0) -> list[dict]:
    """The initial stance at the origin (feet 0.19 m apart) and ``steps`` alternating steps."""
    prints = [
        {"foot": "left", "x": 0.0, "y": 0.095, "theta": 0.0},
        {"foot": "right", "x": 0.0, "y": -0.095, "theta": 0.0},
    ]
    x = y = heading = 0.0
    for i in range(steps):
        heading += turn
        x += length * math.cos(heading)
        y += length * math.sin(heading)
        side = 0.095 if i % 2 == 0 else -0.095
        prints.append(
            {
                "foot": "left" if i % 2 == 0 else "right",
                "x": x - side * math.sin(heading),
                "y": y + side * math.cos(heading),
                "theta": heading,
            }
        )
    return prints


def write(tmp_path: Path, prints, name: str = "walk.json") -> Path:
    path = tmp_path / name
    path.write_text(json.dumps({"footprints": prints}))
    return path


@pytest.fixture(scope="module")
def ten_steps(tmp_path_factory):
    import subprocess
    import sys

    tmp = tmp_path_factory.mktemp("walk")
    path = write(tmp, straight_walk(10, turn=0.05))
    out = tmp / "out"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "vigil",
            "walk",
            str(path),
            "-o",
            str(out),
            "--every",
            "40",
            "--quiet",
        ],
        cwd=REPO,
        capture_output=True,
        text=True,
        check=False,
        timeout=300,
    )
    return proc, out


def test_a_ten_step_walk_writes_every_file_with_the_documented_shapes(ten_steps):
    proc, out = ten_steps
    assert proc.returncode == 0, proc.stderr
    for name in ("trajectory.npz", "summary.json", "zmp.png", "replay.mp4", "replay.png"):
        assert (out / name).stat().st_size > 0, name
    assert not list(out.parent.glob(".out.partial-*"))
    video = probe(out / "replay.mp4")
    replay = json.loads((out / "summary.json").read_text())["replay"]
    assert video["codec"] == "h264" and video["pix_fmt"] == "yuv420p"
    assert (video["width"], video["height"]) == (320, 240)
    assert video["frames"] == replay["frames"] > 0
    d = np.load(out / "trajectory.npz")
    n = len(d["t"])
    model = mujoco.MjModel.from_xml_path(str(MJCF))
    shapes = {
        "com": (n, 3),
        "zmp_ref": (n, 2),
        "zmp": (n, 2),
        "zmp_multibody": (n, 2),
        "left_foot": (n, 7),
        "right_foot": (n, 7),
        "support": (n,),
        "q": (n, model.nq),
    }
    for key, shape in shapes.items():
        assert d[key].shape == shape, key
    assert n * 0.005 > 10.0
    assert set(np.unique(d["support"])) == {0, 1, 2}
    np.testing.assert_allclose(np.diff(d["t"]), 0.005, atol=1e-12)


def test_the_recorded_feet_are_where_mujoco_puts_the_sites_of_q(ten_steps):
    _, out = ten_steps
    d = np.load(out / "trajectory.npz")
    model = mujoco.MjModel.from_xml_path(str(MJCF))
    data = mujoco.MjData(model)
    worst = 0.0
    for k in range(0, len(d["t"]), 97):
        data.qpos[:] = d["q"][k]
        mujoco.mj_kinematics(model, data)
        for site, key in (("left_foot", "left_foot"), ("right_foot", "right_foot")):
            pos = data.site(site).xpos
            quat = np.zeros(4)
            mujoco.mju_mat2Quat(quat, data.site(site).xmat)
            got = d[key][k]
            worst = max(worst, np.abs(got[:3] - pos).max(), 1 - abs(float(np.dot(got[3:], quat))))
        # and the pattern's feet are followed to the documented tolerance
        assert np.linalg.norm(d["left_foot"][k, :3] - d["left_foot_ref"][k, :3]) < 1e-3
    assert worst < 1e-9


def test_joint_limits_are_respected_at_every_sample(ten_steps):
    _, out = ten_steps
    q = np.load(out / "trajectory.npz")["q"]
    model = mujoco.MjModel.from_xml_path(str(MJCF))
    for j in range(model.njnt):
        if model.jnt_limited[j]:
            lo, hi = model.jnt_range[j]
            values = q[:, model.jnt_qposadr[j]]
            assert values.min() >= lo and values.max() <= hi, model.joint(j).name
    summary = json.loads((out / "summary.json").read_text())
    assert summary["joint_limits"]["respected"] is True
    assert summary["joint_limits"]["clamped_samples"] == 0


def test_the_summary_reports_model_sole_timestep_margins_and_errors(ten_steps):
    _, out = ten_steps
    s = json.loads((out / "summary.json").read_text())
    assert Path(s["mjcf"]).resolve() == MJCF.resolve()
    assert s["root_body"] == "pelvis"
    assert s["sole"] == [0.24, 0.14]
    assert s["timestep"] == 0.005
    assert s["tracking_ok"] is True and s["misses"] == 0
    assert s["max_tracking_error"]["foot_position"] < 1e-3
    assert s["max_tracking_error"]["com"] < 1e-3
    d = np.load(out / "trajectory.npz")
    # the margins are those of the arrays (recomputed here only as a consistency check)
    assert s["margins"]["cart_table"]["worst"] == pytest.approx(d["zmp_margin"].min())
    assert s["margins"]["multibody"]["worst"] == pytest.approx(d["zmp_multibody_margin"].min())
    assert s["margins"]["cart_table"]["worst"] > 0.05
    assert s["margins"]["multibody"]["worst"] > 0.0


@pytest.mark.parametrize(
    ("edit", "words"),
    [
        (lambda p: p[3].update(x=float("nan")), ["footprint 3", "x", "must be a finite number"]),
        (lambda p: p[4].update(foot=p[3]["foot"]), ["footprint 4"]),
        (lambda p: p[2].update(x=0.0, y=0.0), ["footprint 2", "overlap"]),
        (lambda p: p[3].update(x=p[3]["x"] + 0.5), ["footprint 3", "reach"]),
        (lambda p: p[5].update(foot="middle"), ["footprint 5", "foot"]),
        (lambda p: p[1].pop("theta"), ["footprint 1", "theta"]),
    ],
    ids=["nan", "not-alternating", "overlapping", "beyond-reach", "bad-foot", "missing-field"],
)
def test_bad_footprints_are_refused_with_index_and_reason(vigil, tmp_path, edit, words):
    prints = straight_walk(6)
    edit(prints)
    path = tmp_path / "walk.json"
    path.write_text(json.dumps({"footprints": prints}, allow_nan=True))
    out = tmp_path / "out"
    proc = vigil("walk", str(path), "-o", str(out), "--no-video")
    assert proc.returncode == 2, proc.stderr
    message = proc.stderr.lower()
    for w in words:
        assert w.lower() in message, proc.stderr
    assert "traceback" not in message
    assert not out.exists()
    assert list(tmp_path.iterdir()) == [path]


def test_malformed_json_is_refused_with_file_and_line(vigil, tmp_path):
    path = tmp_path / "walk.json"
    path.write_text(
        '{"footprints": [\n  {"foot": "left", "x": 0, "y": 0.095, "theta": 0},\n  {"foot": "right",, }\n]}'
    )
    proc = vigil("walk", str(path), "-o", str(tmp_path / "out"))
    assert proc.returncode == 2
    assert str(path) in proc.stderr and "line 3" in proc.stderr, proc.stderr
    assert not (tmp_path / "out").exists()


def test_a_synth_path_is_walked_with_the_feet_stopping_beside_the_goal(vigil, tmp_path):
    proc = vigil(
        "synth", "--start", "3,0,180", "--goal", "0,2,-90", "--landmark", "0,0", "--fov", "30", "--q", "2.3", "--json"
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    path = tmp_path / "path.json"
    path.write_text(proc.stdout)
    samples = json.loads(proc.stdout)["samples"]
    out = tmp_path / "out"
    proc = vigil("walk", str(path), "-o", str(out), "--no-video", "--quiet")
    assert proc.returncode == 0, proc.stderr
    d = np.load(out / "trajectory.npz")
    gx, gy, gtheta = samples[-1][:3]
    for key in ("left_foot", "right_foot"):
        x, y = d[key][-1, :2]
        assert math.hypot(x - gx, y - gy) == pytest.approx(0.095, abs=1e-3), key
        w, qx, qy, qz = d[key][-1, 3:]
        yaw = math.atan2(2 * (w * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
        assert abs(math.remainder(yaw - gtheta, 2 * math.pi)) < 1e-3, key
    mid = 0.5 * (d["left_foot"][-1, :2] + d["right_foot"][-1, :2])
    assert np.hypot(*(mid - [gx, gy])) < 1e-3
    # the feet pass within a step of every path sample
    feet = np.vstack((d["left_foot_ref"][:, :2], d["right_foot_ref"][:, :2]))
    for x, y, *_ in samples[::25]:
        assert np.hypot(*(feet - [x, y]).T).min() < 0.2
    assert json.loads((out / "summary.json").read_text())["tracking_ok"] is True


def test_a_path_without_footprints_is_refused_with_what_is_expected(vigil, tmp_path):
    # footprints come from the planner's one generator (in `vigil synth --json`, `vigil plan`),
    # never re-placed from samples in Python
    path = tmp_path / "path.json"
    path.write_text(json.dumps({"word": "L", "samples": [[0, 0, 0, 0, 1], [0.5, 0, 0, 0, 1]]}))
    proc = vigil("walk", str(path), "-o", str(tmp_path / "out"))
    assert proc.returncode == 2
    assert "expected an object with a `footprints` array" in proc.stderr, proc.stderr
    assert not (tmp_path / "out").exists()


def test_a_step_the_whole_body_cannot_follow_is_flagged_with_its_error(vigil, tmp_path):
    # a 0.6 m swing height: the hip cannot lift the sole that high; the files are written, the
    # summary says which samples missed and by how much, and the exit status is 1
    path = write(tmp_path, straight_walk(3))
    out = tmp_path / "out"
    proc = vigil("walk", str(path), "-o", str(out), "--no-video", "--step-height", "0.6", "--quiet")
    assert proc.returncode == 1, proc.stderr
    assert "tracking misses" in proc.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["tracking_ok"] is False and s["misses"] > 0
    worst = s["worst_misses"][0]
    assert worst["position"] > 0.01 and worst["task"] in ("left foot", "right foot", "com")
    assert s["max_tracking_error"]["foot_position"] == pytest.approx(
        max(m["position"] for m in s["worst_misses"] if m["task"] != "com")
    )


def test_a_failure_while_writing_leaves_the_previous_output_untouched(tmp_path, monkeypatch):
    from vigil import walk

    path = write(tmp_path, straight_walk(3))
    out = tmp_path / "out"
    out.mkdir()
    (out / "summary.json").write_text("previous")

    def broken(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(walk, "plot", broken)
    with pytest.raises(OSError, match="disk full"):
        walk.run(path, out, video=False, quiet=True)
    assert (out / "summary.json").read_text() == "previous"
    assert sorted(p.name for p in out.iterdir()) == ["summary.json"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "walk.json"]
