"""The body against the planner's disc (``vigil.clearance``) and the in-view measures
(``vigil.in_view``): MuJoCo's distance query on hand-built geoms of known distance, the extent
of a known box, the longest gap of a synthetic frame list, the refusal of a scene whose radius
is below the robot's walking extent, and a short run's metrics."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import mujoco
import numpy as np
import pytest

from vigil import clearance, data, in_view
from vigil.errors import UserError

ROBOT_AND_OBSTACLES = """
<mujoco>
  <worldbody>
    <geom name="near" type="box" size="0.2 0.2 0.5" pos="{near_x} 0 0.5" contype="0"
          conaffinity="0"/>
    <geom name="far" type="box" size="0.2 0.2 0.5" pos="3 3 0.5" contype="0" conaffinity="0"/>
    <body name="robot" pos="0 0 0.5">
      <freejoint/>
      <geom name="trunk" type="box" size="0.1 0.1 0.1" contype="0" conaffinity="0"/>
      <geom name="ball" type="sphere" size="0.05" pos="-0.3 0 0" contype="0" conaffinity="0"/>
    </body>
  </worldbody>
</mujoco>
"""


def _world(near_x: float):
    model = mujoco.MjModel.from_xml_string(ROBOT_AND_OBSTACLES.format(near_x=near_x))
    d = mujoco.MjData(model)
    mujoco.mj_kinematics(model, d)
    robot = clearance.robot_geoms(model, model.body("robot").id)
    obstacles = [model.geom("near").id, model.geom("far").id]
    return model, d, robot, obstacles


@pytest.mark.parametrize("gap", [0.05, -0.02])
def test_closest_approach_is_mujocos_signed_distance(gap):
    # trunk's face at x = 0.1, the near box's at near_x − 0.2
    model, d, robot, obstacles = _world(0.1 + gap + 0.2)
    dist, g_robot, g_obstacle = clearance.closest_approach(model, d, robot, obstacles)
    assert dist == pytest.approx(gap, abs=1e-6)
    assert (g_robot, g_obstacle) == (model.geom("trunk").id, model.geom("near").id)


def test_closest_approach_follows_the_robot():
    model, d, robot, obstacles = _world(0.35)
    d.qpos[0] = -0.5  # the robot steps back 0.5 m
    mujoco.mj_kinematics(model, d)
    assert clearance.closest_approach(model, d, robot, obstacles)[0] == pytest.approx(0.55, 1e-6)


def test_extent_of_a_turned_box():
    model, d, robot, _ = _world(2.0)
    turn = math.radians(30.0)
    d.qpos[3:7] = [math.cos(turn / 2), 0, 0, math.sin(turn / 2)]
    mujoco.mj_kinematics(model, d)
    # the ball's centre at 0.3 m, its surface 0.35 m from the robot's axis
    [(reach, geom)] = clearance.Extent(model, robot).at(d, np.zeros(2))
    assert reach == pytest.approx(0.35, abs=1e-9) and geom == model.geom("ball").id
    trunk = clearance.Extent(model, [model.geom("trunk").id])
    assert trunk.at(d, np.zeros(2))[0][0] == pytest.approx(0.1 * math.sqrt(2), abs=1e-9)
    assert trunk.at(d, np.array([1.0, 0.0]))[0][0] == pytest.approx(
        max(
            math.hypot(
                1 - 0.1 * math.sqrt(2) * math.cos(turn + a), 0.1 * math.sqrt(2) * math.sin(turn + a)
            )
            for a in np.radians([45, 135, 225, 315])
        ),
        abs=1e-9,
    )


def test_path_point_is_the_nearest_point_of_the_polyline():
    xy = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    assert clearance.path_point(xy, np.array([0.4, 0.2])) == pytest.approx([0.4, 0.0])
    assert clearance.path_point(xy, np.array([1.3, 0.6])) == pytest.approx([1.0, 0.6])
    assert clearance.path_point(xy, np.array([-1.0, 0.5])) == pytest.approx([0.0, 0.0])
    assert clearance.path_point(xy, np.array([0.3, 0.7])) == pytest.approx([0.3, 1.0])
    # restricted to the kept samples' segments (the part one landmark guides)
    keep = np.array([True, True, False, False, False])
    assert clearance.path_point(xy, np.array([0.3, 0.7]), keep) == pytest.approx([0.3, 0.0])
    lone = np.array([False, False, False, True, False])
    assert clearance.path_point(xy, np.array([0.3, 0.7]), lone) == pytest.approx([1.0, 1.0])


def test_longest_gap():
    t = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6]
    assert in_view.longest_gap(t, [True] * 7, 0.1) is None
    # a 1-frame gap at 0.1 and a 3-frame one at 0.3–0.5, ended by the frame at 0.6
    assert in_view.longest_gap(t, [True, False, True, False, False, False, True], 0.1) == (
        pytest.approx(0.3),
        3,
        5,
    )
    # a gap reaching the end lasts one period past its last frame
    assert in_view.longest_gap(t, [True, True, True, True, True, False, False], 0.1) == (
        pytest.approx(0.2),
        5,
        6,
    )
    assert in_view.longest_gap(t[:1], [False], 0.1) == (pytest.approx(0.1), 0, 0)


def test_in_view_summary_of_synthetic_frames():
    def frame(i, a, b, guiding, detected):
        return {
            "t": i / 10,
            "base_xy": [float(i), 0.0],
            "guiding": guiding,
            "detected": detected,
            "truth": {
                "any_visible": a or b,
                "landmarks_visible": [a, b],
                "visible": [a, b][guiding],
            },
        }

    frames = [
        frame(0, True, False, 0, True),
        frame(1, True, False, 0, False),
        frame(2, False, False, 0, False),
        frame(3, False, False, 1, False),
        frame(4, False, True, 1, True),
    ]
    s = in_view.summary(frames, ["A", "B"], 0.1)
    assert s["any_share"] == pytest.approx(0.6) and s["guiding_share"] == pytest.approx(0.6)
    assert s["guiding_detected_share"] == pytest.approx(2 / 3)
    assert s["per_landmark_share"] == {"A": pytest.approx(0.4), "B": pytest.approx(0.2)}
    gap = s["longest_gap"]
    assert gap["seconds"] == pytest.approx(0.2) and gap["frames"] == 2
    assert (gap["t_start"], gap["t_end"]) == (pytest.approx(0.2), pytest.approx(0.4))
    assert gap["xy_start"] == [2.0, 0.0] and gap["xy_end"] == [3.0, 0.0]
    assert gap["guiding"] == ["A", "B"]


def _scene_with(repo, tmp_path, old: str, new: str) -> Path:
    text = (repo / "datasets/scenes/two_landmarks.toml").read_text()
    assert old in text
    scene = tmp_path / "thin.toml"
    scene.write_text(text.replace(old, new))
    return scene


def test_a_radius_below_the_walking_extent_is_refused(vigil, repo, tmp_path):
    body = clearance.read_body(data.robot_mjcf())
    assert body is not None, "the shipped robot has its body properties"
    scene = _scene_with(repo, tmp_path, "radius = 0.42", "radius = 0.4")
    out = tmp_path / "run"
    res = vigil("simulate", str(scene), "-o", str(out), "--quiet", "--no-video", "--no-rerun")
    assert res.returncode == 2, res.stderr
    assert "robot.radius = 0.4 m" in res.stderr and str(scene) in res.stderr, res.stderr
    assert f"walking extent {body['walking_extent_m']:.3f} m" in res.stderr, res.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["thin.toml"], "nothing written"


def test_a_camera_offset_below_the_head_cameras_is_refused(vigil, repo, tmp_path):
    body = clearance.read_body(data.robot_mjcf())
    scene = _scene_with(repo, tmp_path, "camera_offset = 0.24", "camera_offset = 0.1")
    out = tmp_path / "run"
    res = vigil("simulate", str(scene), "-o", str(out), "--quiet", "--no-video", "--no-rerun")
    assert res.returncode == 2, res.stderr
    assert "robot.camera_offset = 0.1 m" in res.stderr, res.stderr
    assert f"{body['head_camera_offset_m']:.3f} m" in res.stderr, res.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["thin.toml"], "nothing written"


def test_a_free_standing_board_without_a_facing_is_refused(vigil, repo, tmp_path):
    # the planner sees a point from every side; a printed board is not seen edge-on
    text = (repo / "datasets/scenes/free_space.toml").read_text()
    old = "ids = [0, 1, 2, 3]"
    assert old in text
    scene = tmp_path / "board.toml"
    scene.write_text(text.replace(old, "id = 0"))
    out = tmp_path / "run"
    res = vigil("simulate", str(scene), "-o", str(out), "--quiet", "--no-video", "--no-rerun")
    assert res.returncode == 2, res.stderr
    assert "landmark[0] 'tag0'" in res.stderr and "facing_deg" in res.stderr, res.stderr
    assert "ids = [east, north, west, south]" in res.stderr, res.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["board.toml"], "nothing written"


def test_a_screen_texture_that_cannot_be_read_is_refused(vigil, repo, tmp_path):
    scenes = repo / "datasets/scenes"
    for name in ("paper_fig12_closet_screen.toml", "closet.cao", "screen.cao"):
        (tmp_path / name).write_bytes((scenes / name).read_bytes())
    png = (scenes / "screen.png").read_bytes()
    (tmp_path / "screen.png").write_bytes(png[: len(png) // 3])  # cut short: corrupt
    out = tmp_path / "run"
    scene = tmp_path / "paper_fig12_closet_screen.toml"
    res = vigil("simulate", str(scene), "-o", str(out), "--quiet", "--no-video", "--no-rerun")
    assert res.returncode == 2, res.stderr
    assert re.search(
        r"landmark\[1\] 'screen': texture '.*screen\.png' cannot be read", res.stderr
    ), res.stderr
    assert not out.exists() and not any(p.name.startswith(".") for p in tmp_path.iterdir())


def test_a_short_run_measures_view_and_body(simulate, tmp_path):
    out = tmp_path / "run"
    m, frames = simulate("datasets/scenes/two_landmarks.toml", out, "--seconds", "3")
    v = m["in_view"]
    assert v["frames"] == len(frames) == m["frames"]
    for key in ("any_share", "guiding_share", "guiding_detected_share"):
        assert 0.0 <= v[key] <= 1.0, (key, v)
    assert v["any_share"] >= v["guiding_share"]
    for f in frames:
        truth = f["truth"]
        assert truth["any_visible"] == any(truth["landmarks_visible"])
        assert len(truth["landmarks_visible"]) == 2 and len(f["base_xy"]) == 2
        assert truth["visible"] <= truth["any_visible"]
    gap = v["longest_gap"]
    if gap is not None:
        assert gap["t_end"] - gap["t_start"] == pytest.approx(gap["seconds"])
    c = m["body_clearance"]
    assert c["min_m"] > 0.0 and re.match(r"obstacle\d", c["obstacle"]), c
    # the recorded body properties bound this walk: standing ≤ its extent ≤ the walking extent
    body = clearance.read_body(data.robot_mjcf())
    extent = m["walking_extent"]["max_m"]
    assert body["standing_extent_m"] - 1e-3 <= extent <= body["walking_extent_m"], (extent, body)
    assert m["walking_extent"]["radius_m"] == 0.42
    cam = m["head_camera"]
    assert 0.0 < cam["offset_max_m"] < m["walking_extent"]["max_m"]
    assert cam["offset_max_m"] <= body["head_camera_offset_m"] <= 0.24
    assert 1.0 < cam["height_m"][0] <= cam["height_m"][1] < 1.6
    assert json.loads((out / "metrics.json").read_text())["in_view"] == v


NECK = """
<mujoco>
  <worldbody>
    <body name="pelvis" pos="0 0 1">
      <freejoint/>
      <geom type="box" size="0.1 0.1 0.1"/>
      <body name="chest">
        <joint name="chest_yaw" axis="0 0 1" range="-20 20"/>
        <joint name="chest_pitch" axis="0 1 0" range="-5 40"/>
        <geom type="sphere" size="0.05"/>
        <body name="head" pos="0 0 0.4">
          <joint name="neck_yaw" axis="0 0 -1" range="-5 15"/>
          <geom type="sphere" size="0.05"/>
          <camera name="head_camera" xyaxes="0 -1 0 0 0 1" fovy="60"/>
        </body>
      </body>
    </body>
    <body name="arm" pos="0 0.3 1">
      <joint name="elsewhere_yaw" axis="0 0 1" range="-90 90"/>
      <geom type="sphere" size="0.05"/>
    </body>
  </worldbody>
</mujoco>
"""


def test_the_gaze_reach_sums_the_yaw_joints_between_root_and_camera():
    model = mujoco.MjModel.from_xml_string(NECK)
    lo, hi, names = clearance.gaze_yaw_reach(model, "head_camera")
    # chest ±20°, neck [−5°, 15°] about −z: [−15°, 5°] about +z; pitch and the arm left out
    assert names == ["chest_yaw", "neck_yaw"]
    assert (math.degrees(lo), math.degrees(hi)) == pytest.approx((-35.0, 25.0))


def test_a_field_of_view_beyond_the_heads_reach_is_refused(monkeypatch, tmp_path):
    from vigil import simulate

    robot = tmp_path / "neck.xml"
    robot.write_text(NECK)
    monkeypatch.setattr(data, "robot_mjcf", lambda: robot)
    # 320×240 at 60° vertical: ±37.6° of image; offset 0.24 m at r_min 1 m: 11.2° less
    scene = {"robot": {"fov": [-math.radians(65), math.radians(30)], "range": [1.0, 8.0]}}
    scene["robot"]["camera"] = {"offset": 0.24}
    with pytest.raises(UserError, match=r"robot\.fov_deg: a landmark 65\.0° off"):
        simulate._check_gaze_reach(scene, Path("s.toml"), (320, 240))  # 35 + 37.6 − 11.2 = 61.4
    scene["robot"]["fov"] = [-math.radians(40), math.radians(55)]
    with pytest.raises(UserError, match=r"55\.0° off .*chest_yaw, neck_yaw"):
        simulate._check_gaze_reach(scene, Path("s.toml"), (320, 240))  # 25 + 37.6 − 11.2 = 51.4
    scene["robot"]["fov"] = [-math.radians(60), math.radians(50)]
    simulate._check_gaze_reach(scene, Path("s.toml"), (320, 240))  # both within reach
    # the shipped robot turns its head camera ±90°: any field of view a scene may have
    monkeypatch.undo()
    scene["robot"]["fov"] = [-math.radians(89.9), math.radians(89.9)]
    simulate._check_gaze_reach(scene, Path("s.toml"), (320, 240))
