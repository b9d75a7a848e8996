"""``vigil.world.SequenceWriter``: rendered frames of a moving camera written as a recorded
sequence that ``vigil track`` reads unchanged (images, ``camera.xml``, ``timestamps.txt``), with
a ground truth per frame whose corners ``vigil track`` finds again within a pixel, and whose
visibility flags say when a tag is outside the image or hidden behind an obstacle."""

from __future__ import annotations

import json
import math
from pathlib import Path

import mujoco  # noqa: F401  (after vigil.render)
import numpy as np
import pytest

from vigil import cli, render, world  # vigil.render before mujoco: it picks the backend
from vigil._core import sequence, vision

REPO = Path(__file__).resolve().parent.parent
SIZE = (320, 240)


@pytest.fixture(scope="module")
def two():
    w = world.build(REPO / "datasets/scenes/two_landmarks.toml")
    yield w
    w.close()


def _moving_camera(w, lm, n):
    """Eye positions on an arc 2.6 m → 1.6 m in front of the landmark's front face, sweeping
    from 30° left of its normal to 20° right, looking at its centre, then one frame looking
    away from it."""
    face = lm.faces[0]
    pose = w.face_pose(face)
    centre, normal = pose[:3, 3], pose[:3, 2]
    for k in range(n):
        s = k / (n - 1)
        a = math.radians(30.0 - 50.0 * s)
        d = 2.6 - 1.0 * s
        c, si = math.cos(a), math.sin(a)
        direction = np.array([c * normal[0] - si * normal[1], si * normal[0] + c * normal[1], 0])
        yield centre + d * direction + [0.0, 0.0, 0.3 - 0.2 * s], centre
    eye = centre + 2.0 * normal
    yield eye, eye + 3.0 * normal  # the tag is behind the camera


def test_a_written_sequence_is_tracked_by_vigil_track_within_a_pixel_of_its_truth(two, tmp_path):
    lm = next(x for x in two.landmarks if x.name == "screen")
    face = lm.faces[0]
    out = tmp_path / "seq"
    observer = two.model.body(world.OBSERVER).id
    with render.Renderer(two.model, offsamples=0) as r:
        r.set_configuration(two.home_qpos())
        camera = render.camera_intrinsics(
            *SIZE, math.radians(two.model.cam(world.OBSERVER).fovy[0])
        )
        with world.SequenceWriter(out, camera, world=two) as writer:
            for k, (eye, target) in enumerate(_moving_camera(two, lm, 12)):
                two.place_observer(r.data, eye, target)
                frame = r.camera(world.OBSERVER, size=SIZE, gray=True)
                writer.add(frame, t=k / 30.0, data=r.data, camera_body=observer)
            assert not out.exists()  # staged until closed
    names = sorted(p.name for p in out.iterdir())
    assert names[:3] == ["camera.xml", "frame00000.png", "frame00001.png"]
    assert names[-3:] == ["ground_truth.json", "timestamps.txt", "tracker.xml"]
    truth = json.loads((out / "ground_truth.json").read_text())
    frames = truth["frames"]
    assert len(frames) == 13

    # the recorded-sequence reader sees the frames, the stamps and the camera as written
    seq = sequence.open(str(out))
    assert [f["stamp"] for f in seq["frames"]] == [k / 30.0 for k in range(13)]
    assert seq["camera"].to_dict() == camera.to_dict()

    result_path = tmp_path / "track.json"
    code = cli.main(
        [
            "track",
            str(out),
            "--camera",
            str(out / "camera.xml"),
            "--tags",
            face.family,
            "--tag-size",
            str(face.size),
            "-o",
            str(result_path),
            "--quiet",
        ]
    )
    assert code == 0
    tracked = json.loads(result_path.read_text())["frames"]
    worst = 0.0
    eyes = [eye for eye, _ in _moving_camera(two, lm, 12)]
    for gt, eye in zip(frames, eyes, strict=True):
        np.testing.assert_allclose(np.asarray(gt["camera_pose"])[:3, 3], eye, atol=1e-12)
    for rec, gt in zip(tracked, frames, strict=True):
        screen = next(x for x in gt["landmarks"] if x["name"] == "screen")
        front = screen["faces"][0]
        found = [d for d in rec["detections"] if d["id"] == face.tag_id]
        if gt["index"] == 12:  # looking away
            assert not front["in_front"] and not front["visible"] and found == []
            continue
        assert front["visible"], (gt["index"], front)
        assert front["size_px"] >= 20.0 and front["incidence_deg"] < 45.0
        assert len(found) == 1, gt["index"]
        error = np.linalg.norm(np.asarray(found[0]["corners"]) - front["corners"], axis=1).max()
        worst = max(worst, float(error))
    print(f"\nvigil track vs the written truth over 12 frames: worst corner {worst:.3f} px")
    assert worst <= 1.0


def test_the_truth_says_hidden_when_an_obstacle_stands_between(two):
    closet = next(x for x in two.landmarks if x.name == "closet")
    face = closet.faces[0]
    centre = two.face_pose(face)[:3, 3]
    obstacle = np.mean(two.scene["obstacles"][0]["polygon"], axis=0)  # the big obstacle
    # behind the obstacle as seen from the closet, looking at the closet through it
    direction = (obstacle - centre[:2]) / np.linalg.norm(obstacle - centre[:2])
    eye = np.array([*(obstacle + 1.8 * direction), 1.3])
    observer = two.model.body(world.OBSERVER).id
    with render.Renderer(two.model, offsamples=0) as r:
        r.set_configuration(two.home_qpos())
        two.place_observer(r.data, eye, centre)
        frame = r.camera(world.OBSERVER, size=SIZE, gray=True)
        truth = two.truth(frame, r.data, observer)
    rec = next(x for x in truth["landmarks"] if x["name"] == "closet")["faces"][0]
    assert rec["in_front"] and rec["inside"] and not rec["unoccluded"] and not rec["visible"]
    # and the detector, given the image, does not find it either
    found = vision.detect_apriltags(frame.image, family=face.family)
    assert face.tag_id not in [d["id"] for d in found]


def test_a_frame_with_other_intrinsics_is_refused_and_nothing_is_left(two, tmp_path):
    camera = render.camera_intrinsics(*SIZE, math.radians(45.0))
    with render.Renderer(two.model, offsamples=0) as r:
        r.set_configuration(two.home_qpos())
        frame = r.camera(world.OBSERVER, size=SIZE, gray=True)
        with (
            pytest.raises(ValueError, match="intrinsics"),
            world.SequenceWriter(tmp_path / "seq", camera, world=two) as writer,
        ):
            writer.add(frame, t=0.0, data=r.data)
    assert list(tmp_path.iterdir()) == []


def _write_pos(path: Path, c_m_o: np.ndarray) -> None:
    import cv2

    rvec, _ = cv2.Rodrigues(np.asarray(c_m_o, float)[:3, :3])
    values = [*np.asarray(c_m_o, float)[:3, 3], *rvec.ravel()]
    path.write_text("\n".join(repr(float(v)) for v in values) + "\n")


def test_vigils_model_tracker_follows_the_rendered_box_of_its_generated_cao(tmp_path):
    """The .cao written for a model landmark is the box drawn: ViSP's tracker, started at the
    first frame's true pose, keeps the box's projected corners within a pixel of the truth while
    the camera moves (640x480, 2.2 -> 1.6 m: the resolution at which ViSP's moving edges are
    sub-pixel on these boxes; at 320x240 and 3 m it drifts by 2-6 px)."""
    w = world.build(REPO / "tests/data/world/model_landmark.toml")
    saved = w.save(tmp_path / "world").parent
    closet = w.landmarks[0]
    size = (640, 480)
    camera = render.camera_intrinsics(*size, math.radians(w.model.cam(world.OBSERVER).fovy[0]))
    centre, normal = closet.position, closet.rotation[:, 2]
    observer = w.model.body(world.OBSERVER).id
    out = tmp_path / "seq"
    with (
        render.Renderer(w.model, offsamples=0) as r,
        world.SequenceWriter(out, camera, world=w) as s,
    ):
        r.set_configuration(w.home_qpos())
        for k in range(12):
            f = k / 11
            a = math.radians(20.0 - 35.0 * f)
            c, si = math.cos(a), math.sin(a)
            d = np.array([c * normal[0] - si * normal[1], si * normal[0] + c * normal[1], 0.0])
            w.place_observer(r.data, centre + (2.2 - 0.6 * f) * d + [0.0, 0.0, 0.6], centre)
            s.add(r.camera(world.OBSERVER, size=size, gray=True), k / 30.0, r.data, observer)
    truth = json.loads((out / "ground_truth.json").read_text())["frames"]
    _write_pos(tmp_path / "init.pos", truth[0]["landmarks"][0]["cMo"])
    result = tmp_path / "track.json"
    code = cli.main(
        [
            "track",
            str(out),
            "--camera",
            str(out / "camera.xml"),
            "--model",
            str(saved / "closet.cao"),
            "--init",
            str(tmp_path / "init.pos"),
            "--tracker-settings",
            str(out / "tracker.xml"),
            "--no-reinit",
            "-o",
            str(result),
            "--quiet",
        ]
    )
    assert code == 0
    corners = closet.box.corners()
    worst = []
    for rec, gt in zip(json.loads(result.read_text())["frames"], truth, strict=True):
        assert not rec["model"]["lost"], rec["index"]
        assert gt["landmarks"][0]["visible"]
        tracked, true = np.asarray(rec["model"]["cMo"]), np.asarray(gt["landmarks"][0]["cMo"])
        uv = [camera.project(corners @ m[:3, :3].T + m[:3, 3]) for m in (tracked, true)]
        worst.append(float(np.linalg.norm(np.subtract(*uv), axis=1).max()))
    print(
        f"\nViSP on the rendered closet: box corners vs truth, worst {max(worst):.2f} px per frame"
    )
    assert max(worst) <= 1.0
    w.close()


def test_the_saved_initial_pose_is_the_head_cameras_view_of_the_box_at_the_start(tmp_path):
    w = world.build(REPO / "tests/data/world/model_landmark.toml")
    saved = w.save(tmp_path / "world").parent
    values = [float(v) for v in (saved / "closet.pos").read_text().split()]
    with render.Renderer(w.model, offsamples=0) as r:
        r.set_configuration(w.home_qpos())
        frame = r.camera("head_camera", gray=True)
        truth = w.truth(frame, r.data, w.model.body("head").id)
    c_m_o = np.asarray(truth["landmarks"][0]["cMo"])
    _write_pos(tmp_path / "expected.pos", c_m_o)
    expected = [float(v) for v in (tmp_path / "expected.pos").read_text().split()]
    np.testing.assert_allclose(values, expected, atol=1e-12)
    front = truth["landmarks"][0]["faces"][0]
    # the robot starts facing the closet, as the scene's query says; the head camera, 0.6 m
    # above the closet's centre and 3.9 m from it, looks down on it by 8.9°
    assert front["visible"] and 8.0 < front["incidence_deg"] < 10.0
    w.close()
