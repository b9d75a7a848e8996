"""``vigil.world``: every tag of every shipped scene's world is found again by vigil's AprilTag
detector where the geometry says it is; the obstacle prisms occupy their polygons up to their
heights (MuJoCo's ray casts against an independent point-in-polygon test); ``world.xml``
reloads on its own; the robot in the world is the robot alone moved by the start pose (site
poses, and the kinematic export fed to the Rust stack); landmarks that cannot be drawn are
refused by name and nothing is written."""

from __future__ import annotations

import copy
import json
import math
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest
from matplotlib.path import Path as PolygonPath

from vigil import render, robot, world  # vigil.render before mujoco: it picks the backend
from vigil import scene as scene_mod
from vigil._core import vision, visp

REPO = Path(__file__).resolve().parent.parent
SCENES = sorted((REPO / "datasets/scenes").glob("*.toml"))
MODEL_SCENE = REPO / "tests/data/world/model_landmark.toml"
ROBOT = REPO / "datasets/robots/hrp2c/hrp2c.xml"
SIZE = (320, 240)


@pytest.fixture(scope="module")
def worlds():
    built = {p.stem: world.build(p) for p in [*SCENES, MODEL_SCENE]}
    yield built
    for w in built.values():
        w.close()


def views(pose: np.ndarray, size: float):
    """Eye positions 1.5–3 m in front of a tag face (farther for bigger tags), from 25° off
    its normal on either side and square on, a little above it."""
    centre, normal = pose[:3, 3], pose[:3, 2]
    distance = float(np.clip(1.5 + 5.0 * (size - 0.2), 1.5, 3.0))
    for turn in (25.0, -25.0, 0.0, 45.0, -45.0):
        a = math.radians(turn)
        c, s = math.cos(a), math.sin(a)
        direction = np.array([c * normal[0] - s * normal[1], s * normal[0] + c * normal[1], 0.0])
        yield centre + distance * direction + np.array([0.0, 0.0, 0.25]), centre


def test_every_tag_of_every_shipped_scene_is_detected_where_the_geometry_puts_it(worlds):
    worst, checked = 0.0, []
    for name, w in worlds.items():
        with render.Renderer(w.model, offsamples=0) as r:
            r.set_configuration(w.home_qpos())
            for lm in w.landmarks:
                for face in lm.faces:
                    for eye, target in views(w.face_pose(face, r.data), face.size):
                        w.place_observer(r.data, eye, target)
                        frame = r.camera(world.OBSERVER, size=SIZE, gray=True)
                        truth = w.truth(frame, r.data, w.model.body(world.OBSERVER).id)
                        faces = {f["geom"]: f for t in truth["landmarks"] for f in t["faces"]}
                        if faces[face.geom]["visible"]:
                            break
                    else:
                        pytest.fail(f"{name}: no view of {face.geom} is visible in the truth")
                    found = [
                        d
                        for d in vision.detect_apriltags(frame.image, family=face.family)
                        if d["id"] == face.tag_id
                    ]
                    assert len(found) == 1, (name, face.geom, found)
                    detected = np.asarray(found[0]["corners"], float)
                    expected = np.asarray(faces[face.geom]["corners"], float)
                    np.testing.assert_allclose(
                        expected, frame.project(w.face_corners(face, r.data)), atol=1e-9
                    )
                    # same order (libapriltag's) and within a pixel: the texture is upright,
                    # not mirrored, and the panel faces the way the landmark does
                    error = float(np.max(np.linalg.norm(detected - expected, axis=1)))
                    worst = max(worst, error)
                    checked.append(f"{name}/{face.geom} {error:.3f}")
                    assert error <= 1.0, (name, face.geom, detected, expected)
    print(f"\n{len(checked)} tag faces, worst corner error {worst:.3f} px: " + ", ".join(checked))
    # one face per landmark with a facing, four for a tag column, two for a free-standing board
    expected = sum(
        1 if raw["facing"] is not None else 4 if raw["column"] is not None else 2
        for w in worlds.values()
        for raw, lm in zip(w.scene["landmarks"], w.landmarks, strict=True)
        if lm.kind == "apriltag"
    )
    assert len(checked) == expected


def test_facing_follows_the_scene_then_the_face_then_the_room_centre(worlds):
    model_world = worlds[MODEL_SCENE.stem]
    closet, pillar = model_world.landmarks
    assert (closet.facing_rule, pillar.facing_rule) == ("scene", "scene")
    assert closet.facing == pytest.approx(-math.pi / 2, abs=1e-12)
    assert pillar.mounted and pillar.facing == pytest.approx(0.0, abs=1e-12)  # east face
    assert [f.side for f in pillar.faces] == ["front"]
    for name in ("two_landmarks", "four_landmarks", "obstacles", "free_space"):
        w = worlds[name]
        lo, hi = (np.asarray(w.scene["bounds"][k]) for k in ("min", "max"))
        for lm, raw in zip(w.landmarks, w.scene["landmarks"], strict=True):
            if raw["facing"] is not None:  # seen from the front only: printed on one side
                assert lm.facing == pytest.approx(raw["facing"], abs=1e-12)
                assert [f.side for f in lm.faces] == ["front"]
                continue
            if raw["column"] is not None:  # a tag column: a face to each side, ids in order
                assert lm.facing_rule == "column"
                assert [f.side for f in lm.faces] == ["east", "north", "west", "south"]
                assert [f.tag_id for f in lm.faces] == raw["kind"]["ids"]
                for face, heading in zip(lm.faces, (0.0, 90.0, 180.0, -90.0), strict=True):
                    pose = w.face_pose(face)
                    normal = math.radians(heading)
                    np.testing.assert_allclose(
                        pose[:3, 2], [math.cos(normal), math.sin(normal), 0.0], atol=1e-12
                    )
                    # on the column's side: its half side (the scene's) out from the centre
                    out = (pose[:3, 3] - lm.position) @ pose[:3, 2]
                    assert out == pytest.approx(raw["column"] + world.TAG_THICKNESS, abs=1e-9)
                continue
            # free-standing: printed on both sides, the front towards the room centre (or the
            # start for a landmark at the centre)
            assert [f.side for f in lm.faces] == ["front", "back"]
            target = 0.5 * (lo + hi)
            if np.linalg.norm(target - lm.position[:2]) < 1e-6:
                target = np.asarray(w.scene["query"]["start"][:2])
            d = target - lm.position[:2]
            assert lm.facing == pytest.approx(math.atan2(d[1], d[0]), abs=1e-12)
            np.testing.assert_allclose(
                lm.rotation[:, 2], [*(d / np.linalg.norm(d)), 0.0], atol=1e-15
            )


def test_with_shadows_the_light_casts_them_and_the_tags_are_still_found(tmp_path):
    w = world.build(MODEL_SCENE, shadows=True)
    assert w.model.light("sun").castshadow and w.model.vis.quality.shadowsize == 2048
    face = w.landmarks[1].faces[0]
    with render.Renderer(w.model, shadows=True, offsamples=0) as r:
        r.set_configuration(w.home_qpos())
        eye, target = next(views(w.face_pose(face, r.data), face.size))
        w.place_observer(r.data, eye, target)
        frame = r.camera(world.OBSERVER, size=SIZE, gray=True)
    found = vision.detect_apriltags(frame.image, family=face.family)
    assert [d["id"] for d in found] == [face.tag_id]
    truth = frame.project(w.face_corners(face))
    assert np.linalg.norm(np.asarray(found[0]["corners"]) - truth, axis=1).max() <= 1.0
    w.close()
    default = world.build(MODEL_SCENE)
    assert not default.model.light("sun").castshadow and default.model.vis.quality.shadowsize == 0
    default.close()


def test_obstacle_prisms_occupy_their_polygons_up_to_their_heights(worlds):
    rng = np.random.default_rng(0)
    hits = misses = 0
    for name, w in worlds.items():
        data = mujoco.MjData(w.model)
        data.qpos[:] = w.home_qpos()
        mujoco.mj_kinematics(w.model, data)
        geom_ids = [{w.model.geom(g).id for g in names} for names in w.obstacles]
        assert len(geom_ids) == len(w.scene["obstacles"])
        for k, obstacle in enumerate(w.scene["obstacles"]):
            polygon = np.asarray(obstacle["polygon"], float)
            height = float(obstacle["height"])
            outline = PolygonPath(polygon)
            lo, hi = polygon.min(axis=0) - 0.3, polygon.max(axis=0) + 0.3
            for xy in rng.uniform(lo, hi, size=(400, 2)):
                inside_in = outline.contains_point(xy, radius=-0.04)
                inside_out = outline.contains_point(xy, radius=0.04)
                if inside_in != inside_out:
                    continue  # within 2 cm of the boundary: either answer is fine
                top = height + 1.0
                hit = np.array([-1], dtype=np.int32)
                d = mujoco.mj_ray(
                    w.model, data, np.array([*xy, top]), np.array([0, 0, -1.0]), None, 1, -1, hit
                )
                if inside_in:
                    hits += 1
                    assert hit[0] in geom_ids[k], (name, k, xy, hit[0])
                    # MuJoCo keeps mesh vertices in single precision
                    assert d == pytest.approx(1.0, abs=1e-6), (name, k, xy, d)
                else:
                    misses += 1
                    assert hit[0] not in geom_ids[k], (name, k, xy)
    print(f"\n{hits} rays from above met their obstacle's top, {misses} beside them did not")
    assert hits > 500 and misses > 500


def test_the_non_convex_obstacle_is_built_from_convex_pieces(worlds):
    w = worlds[MODEL_SCENE.stem]
    assert w.obstacles[0] == ["obstacle0"]  # a rectangle: one box
    assert len(w.obstacles[1]) == 4  # an L with six corners: four triangles
    assert w.model.geom("obstacle0").type == mujoco.mjtGeom.mjGEOM_BOX
    pieces = world.prism_pieces(w.scene["obstacles"][1]["polygon"], 0.9)
    area = sum(
        0.5
        * abs(np.cross(p["vertices"][1] - p["vertices"][0], p["vertices"][2] - p["vertices"][0])[2])
        for p in pieces
    )
    assert area == pytest.approx(1.5 * 0.5 + 0.5 * 1.0, abs=1e-12)


def _placed(start) -> tuple[np.ndarray, np.ndarray]:
    x, y, theta = start
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]), np.array([x, y, 0.0])


@pytest.mark.parametrize("name", [p.stem for p in SCENES])
def test_the_robot_at_home_in_the_world_is_the_robot_alone_moved_to_the_start(worlds, name):
    w = worlds[name]
    alone = mujoco.MjModel.from_xml_path(str(ROBOT))
    a = mujoco.MjData(alone)
    mujoco.mj_resetDataKeyframe(alone, a, alone.key("home").id)
    mujoco.mj_kinematics(alone, a)
    d = mujoco.MjData(w.model)
    d.qpos[:] = w.home_qpos()
    mujoco.mj_kinematics(w.model, d)
    mujoco.mj_camlight(w.model, d)
    mujoco.mj_camlight(alone, a)
    rot, shift = _placed(w.start)
    worst = 0.0
    for s in range(alone.nsite):
        site = w.model.site(alone.site(s).name).id
        worst = max(worst, np.abs(d.site_xpos[site] - (rot @ a.site_xpos[s] + shift)).max())
        worst = max(
            worst,
            np.abs(d.site_xmat[site].reshape(3, 3) - rot @ a.site_xmat[s].reshape(3, 3)).max(),
        )
    cam = w.model.cam("head_camera").id
    worst = max(worst, np.abs(d.cam_xpos[cam] - (rot @ a.cam_xpos[0] + shift)).max())
    print(f"\n{name}: {alone.nsite} sites and the head camera, worst difference {worst:.1e}")
    assert worst <= 1e-9


def test_the_robot_exported_from_the_world_is_the_standalone_export_placed(worlds):
    w = worlds["two_landmarks"]
    alone = robot.export(ROBOT)
    placed = w.robot_export()
    assert alone.keys() == placed.keys()
    assert placed["source"] == "world.xml" and placed["name"] == alone["name"] == "hrp2c"
    for key in ("joints", "sites", "cameras", "actuators", "nq", "nv", "root_body", "sole"):
        assert placed[key] == alone[key], key
    root = alone["root_body"]
    rot, shift = _placed(w.start)
    yaw = np.array(world._yaw_quat(w.start[2]))
    for k, (b0, b1) in enumerate(zip(alone["bodies"], placed["bodies"], strict=True)):
        if k != root:
            assert b1 == b0, b0["name"]
            continue
        assert {**b1, "pos": 0, "quat": 0} == {**b0, "pos": 0, "quat": 0}
        np.testing.assert_allclose(b1["pos"], rot @ b0["pos"] + shift, atol=1e-12)
        q = np.zeros(4)
        mujoco.mju_mulQuat(q, yaw, np.array(b0["quat"]))
        np.testing.assert_allclose(b1["quat"], q, atol=1e-12)
    for q0, q1 in [
        (alone["qpos0"], placed["qpos0"]),
        *zip(alone["keyframes"].values(), placed["keyframes"].values(), strict=True),
    ]:
        assert q1[7:] == q0[7:]
        np.testing.assert_allclose(q1[:3], rot @ q0[:3] + shift, atol=1e-12)


def test_the_rust_model_read_from_the_saved_world_moves_like_mujocos_world(worlds, tmp_path):
    """``robot.model.json`` beside ``world.xml`` feeds ``vigil-wholebody``: its forward
    kinematics at random configurations puts the robot's sites where MuJoCo puts them in the
    compiled world."""
    from vigil._core import wholebody

    w = worlds["four_landmarks"]
    saved = w.save(tmp_path / "out").parent
    ours = wholebody.Model.load(str(saved / "robot.model.json"))
    rng = np.random.default_rng(3)
    data = mujoco.MjData(w.model)
    sites = [w.model.site(s).id for s in range(w.model.nsite)]
    worst = 0.0
    for _ in range(50):
        q = w.home_qpos()
        q[:3] += rng.uniform(-0.5, 0.5, 3)
        quat = rng.normal(size=4)
        q[3:7] = quat / np.linalg.norm(quat)
        for j in range(1, w.model.njnt):
            lo, hi = w.model.jnt_range[j]
            q[w.model.jnt_qposadr[j]] = rng.uniform(lo, hi)
        data.qpos[:] = q
        mujoco.mj_kinematics(w.model, data)
        worst = max(
            worst, np.abs(np.asarray(ours.fk(q)["site_xpos"]) - data.site_xpos[sites]).max()
        )
    print(f"\nRust FK from the world's robot.model.json vs MuJoCo's world: worst {worst:.1e} m")
    assert worst <= 1e-9


def test_world_xml_reloads_from_another_folder(worlds, tmp_path, monkeypatch):
    w = worlds[MODEL_SCENE.stem]
    path = w.save(tmp_path / "out")
    files = sorted(p.name for p in path.parent.iterdir())
    assert files == [
        "closet.cao",
        "closet.pos",
        "model-closet.png",
        "robot.model.json",
        "tag-pillar_tag.png",
        "world.xml",
    ]
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    model = mujoco.MjModel.from_xml_path(str(path))
    for attr in ("nbody", "ngeom", "ntex", "nmat", "nmesh", "nq", "nu", "nkey", "ncam", "nlight"):
        assert getattr(model, attr) == getattr(w.model, attr), attr
    names = [model.geom(g).name for g in range(model.ngeom)]
    assert names == [w.model.geom(g).name for g in range(w.model.ngeom)]
    # MuJoCo's XML writer keeps 6 significant digits
    np.testing.assert_allclose(model.geom_pos, w.model.geom_pos, atol=5e-6)
    np.testing.assert_allclose(model.geom_size, w.model.geom_size, atol=5e-6)
    np.testing.assert_allclose(model.key_qpos, w.model.key_qpos, atol=5e-6)
    np.testing.assert_array_equal(model.tex_data, w.model.tex_data)
    # and it draws the same: the pillar's tag is found at the same corners in both
    corners = []
    for m in (w.model, model):
        with render.Renderer(m, offsamples=0) as r:
            r.set_configuration(w.home_qpos())
            pose = w.face_pose(w.landmarks[1].faces[0])
            eye, target = next(views(pose, 0.25))
            w.place_observer(r.data, eye, target)
            image = r.camera(world.OBSERVER, size=SIZE, gray=True).image
        found = vision.detect_apriltags(image, family="tagStandard41h12")
        assert [d["id"] for d in found] == [5]
        corners.append(np.asarray(found[0]["corners"]))
    assert np.abs(corners[0] - corners[1]).max() < 0.05
    assert json.loads((path.parent / "robot.model.json").read_text()) == w.robot_export()
    # the .cao is the box drawn: its corners are the corners of the rendered box geom
    lines = np.asarray(visp.model_lines(path.parent / "closet.cao")).reshape(-1, 3)
    closet = w.landmarks[0]
    gid = w.model.geom(closet.box.geom).id
    half = w.model.geom_size[gid]
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, w.model.geom_quat[gid])
    geom_world = (signs * half) @ rot.reshape(3, 3).T + w.model.geom_pos[gid]
    cao_world = lines @ closet.rotation.T + closet.position
    distance = np.linalg.norm(cao_world[:, None, :] - geom_world[None, :, :], axis=2)
    assert distance.min(axis=1).max() < 1e-12
    assert set(distance.argmin(axis=1)) == set(range(8))


def _with_landmark(kind: dict) -> dict:
    loaded = scene_mod.load(REPO / "datasets/scenes/free_space.toml")
    broken = copy.deepcopy(loaded)
    broken["landmarks"][0]["kind"] = kind
    return broken


@pytest.mark.parametrize(
    ("kind", "message"),
    [
        (
            {"kind": "apriltag", "family": "tag99h99", "ids": [0], "size": 0.2},
            r"landmark\[0\] 'tag0': cannot draw tag: .*tag99h99",
        ),
        (
            {"kind": "apriltag", "family": "tag36h11", "ids": [100000], "size": 0.2},
            r"landmark\[0\] 'tag0': cannot draw tag: .*100000",
        ),
        (
            {"kind": "model", "model": "no/such/closet.cao", "init": None},
            r"landmark\[0\] 'tag0': model file 'no/such/closet.cao' does not exist",
        ),
    ],
)
def test_a_landmark_that_cannot_be_drawn_is_refused_by_name(kind, message, tmp_path):
    with pytest.raises(ValueError, match=message):
        world.build(_with_landmark(kind))
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("scene", "message"),
    [
        ("unknown_family.toml", 'landmark[0].family: unknown AprilTag family "tag99h99"'),
        ("model_file_missing.toml", 'landmark[0].model: file "no_such_model.cao" does not exist'),
    ],
)
def test_the_cli_exits_2_naming_the_landmark_and_writes_nothing(scene, message, tmp_path):
    out = tmp_path / "out"
    run = subprocess.run(
        [
            sys.executable,
            "-m",
            "vigil",
            "world",
            str(REPO / "tests/data/bad_scenes" / scene),
            "-o",
            str(out),
        ],
        capture_output=True,
        text=True,
        check=False,
        timeout=300,
    )
    assert run.returncode == 2, run.stderr
    assert message in run.stderr
    assert list(tmp_path.iterdir()) == []


def test_the_cli_writes_a_world_for_the_viewer(tmp_path):
    out = tmp_path / "two"
    run = subprocess.run(
        [
            sys.executable,
            "-m",
            "vigil",
            "world",
            str(REPO / "datasets/scenes/two_landmarks.toml"),
            "-o",
            str(out),
            "--start",
            "2,1.5,45",
        ],
        capture_output=True,
        text=True,
        check=False,
        timeout=300,
        cwd=tmp_path,
    )
    assert run.returncode == 0, run.stderr
    assert "python -m mujoco.viewer --mjcf" in run.stderr
    model = mujoco.MjModel.from_xml_path(str(out / "world.xml"))
    home = model.key("home").qpos
    np.testing.assert_allclose(home[:2], [2.0, 1.5], atol=1e-6)
    np.testing.assert_allclose(home[3:7], world._yaw_quat(math.radians(45.0)), atol=1e-6)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["two"]  # no staging left behind


def test_saving_again_into_the_same_folder_replaces_the_files(worlds, tmp_path):
    w = worlds["free_space"]
    first = w.save(tmp_path / "out")
    (first.parent / "world.xml").write_text("stale")
    again = w.save(tmp_path / "out")
    assert again == first and mujoco.MjModel.from_xml_path(str(again)).ngeom == w.model.ngeom
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no staging folder left
