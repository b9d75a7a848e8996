"""Dynamic mode (``vigil simulate --dynamics``, ``vigil.plant``): MuJoCo's forward dynamics move
the robot; the recorded state replays exactly through ``mj_step``; a hard push makes it fall
(status ``fell``, exit 1, outputs written); a diverging state is caught; bad ``--push`` values
exit 2 and write nothing."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parent.parent
SCENE = "datasets/scenes/two_landmarks.toml"


def _simulate(out: Path, *extra: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "vigil", "simulate", SCENE, "-o", str(out), "--dynamics"]
        + ["--no-video", "--no-rerun", "--quiet", *extra],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=900,
        check=False,
    )


@pytest.fixture(scope="module")
def pushed(tmp_path_factory):
    """2 s of dynamic walking with a gentle push (20 N × 0.2 s sideways at 0.5 s)."""
    out = tmp_path_factory.mktemp("dyn") / "run"
    res = _simulate(out, "--seconds", "2", "--push", "0.5,0,20,0,0.2")
    return out, res


def test_a_dynamic_run_records_the_physics(pushed):
    import mujoco

    out, res = pushed
    assert res.returncode == 0, res.stderr + res.stdout
    m = json.loads((out / "metrics.json").read_text())
    assert m["status"] == "completed"
    assert m["options"]["dynamics"] is True
    d = m["dynamics"]
    assert d["physics_timestep"] == 0.001 and d["substeps"] == 5
    assert d["pushes"] == [{"t": 0.5, "force": [0.0, 20.0, 0.0], "duration": 0.2, "impulse": 4.0}]
    model = mujoco.MjModel.from_xml_path(str(out / "world.xml"))
    assert model.opt.timestep == 0.001
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    tr = np.load(out / "trajectory.npz")
    n = len(tr["t"])
    assert tr["q"].shape == (n, model.nq) and tr["qvel"].shape == (n, model.nv)
    assert tr["sensordata"].shape == (n, model.nsensordata)
    assert tr["ctrl"].shape == (n - 1, 5, model.nu)
    # the robot is moved by the physics: the truth lags the reference, not equal to it
    gap = np.abs(tr["q"][:, 7:] - tr["q_ref"][:, 7:]).max()
    assert 1e-4 < gap < 0.2
    # the ZMP measured from the contacts lies in the support polygon of the soles on the floor
    # (a centre of pressure cannot leave it: this checks the measurement and the polygon)
    # (at tick 0 the soles only touch the floor: no contact force yet)
    assert tr["zmp_contacts"].shape == (n, 2) and np.all(np.isfinite(tr["zmp_contacts"][1:]))
    assert m["zmp_margin"]["contacts_min"] > -1e-6
    # standing on both feet at the start, the centre of pressure near the middle between them:
    # at most half the sole length (0.12 m) from the polygon's front and back edges
    assert 0.08 < tr["zmp_contacts_margin"][40] <= 0.12 + 1e-9
    # the controller's estimate of the base (leg odometry + IMU) follows the truth
    assert tr["base_estimate"].shape == (n - 1, 7)
    assert d["estimate_error_max_m"] < 0.05
    assert d["dcm_error_max_m"] < 0.1
    # the push acted for 0.2 s: 200 physics steps
    assert np.count_nonzero(tr["push"][:, :, 1]) == 200


def test_mj_step_from_a_recorded_tick_reproduces_the_next(pushed):
    import mujoco

    out, _ = pushed
    model = mujoco.MjModel.from_xml_path(str(out / "world.xml"))
    data = mujoco.MjData(model)
    pelvis = model.body("pelvis").id
    tr = np.load(out / "trajectory.npz")
    worst = 0.0
    for k in range(0, len(tr["ctrl"]), 7):
        data.qpos[:] = tr["q"][k]
        data.qvel[:] = tr["qvel"][k]
        data.qacc_warmstart[:] = tr["qacc_warmstart"][k]
        for s in range(tr["ctrl"].shape[1]):
            data.ctrl[:] = tr["ctrl"][k, s]
            data.xfrc_applied[pelvis, :3] = tr["push"][k, s]
            mujoco.mj_step(model, data)
        worst = max(worst, np.abs(data.qpos - tr["q"][k + 1]).max())
        worst = max(worst, np.abs(data.qvel - tr["qvel"][k + 1]).max())
        # the sensors as the last physics step computed them (its state before integration)
        np.testing.assert_allclose(data.sensordata, tr["sensordata"][k + 1], atol=1e-9)
    assert worst < 1e-9


def test_the_sensors_read_the_robots_weight(pushed):
    """Standing at the start the two ankle F/T sensors carry the robot less its sole plates."""
    import mujoco

    out, _ = pushed
    model = mujoco.MjModel.from_xml_path(str(out / "world.xml"))
    tr = np.load(out / "trajectory.npz")
    adr = {model.sensor(i).name: model.sensor_adr[i] for i in range(model.nsensor)}
    fz = tr["sensordata"][40, [adr["right_ft_force"] + 2, adr["left_ft_force"] + 2]]
    weight = (58.0 - 0.6) * 9.81
    assert -fz.sum() == pytest.approx(weight, rel=0.02)


def test_the_stabiliser_survives_the_issues_pushes_while_walking(tmp_path):
    """100 N × 0.1 s sagittal, then 60 N × 0.1 s lateral (the start faces +y)."""
    out = tmp_path / "pushes"
    res = _simulate(out, "--seconds", "6", "--push", "2.5,0,100,0,0.1", "--push", "4.0,60,0,0,0.1")
    assert res.returncode == 0, res.stderr + res.stdout
    m = json.loads((out / "metrics.json").read_text())
    assert m["status"] == "completed"
    assert m["zmp_margin"]["contacts_min"] > -1e-6


def test_a_hard_push_makes_it_fall_and_the_outputs_are_kept(tmp_path):
    out = tmp_path / "fall"
    res = _simulate(out, "--seconds", "4", "--push", "1.0,400,0,0,0.2")
    assert res.returncode == 1, res.stderr + res.stdout
    assert "fell at t =" in res.stdout
    m = json.loads((out / "metrics.json").read_text())
    assert m["status"] == "fell"
    assert 1.0 < m["dynamics"]["stopped_at"] < 4.0
    for name in ("trajectory.npz", "frames.json", "plots.png", "world.xml", "plan.json"):
        assert (out / name).stat().st_size > 0, name


def test_a_diverging_state_is_caught_not_reset(tmp_path, monkeypatch):
    from vigil import plant, world

    monkeypatch.chdir(tmp_path)  # where MuJoCo's default handler would write MUJOCO_LOG.TXT

    w = world.build(REPO / SCENE, dynamics=True)
    try:
        q0 = w.home_qpos()
        p = plant.Plant(w.model, q0, 0.005, (plant.Push(0.0, (0, 0, 1e9), 0.1),), w.root_body())
        with pytest.raises(plant.Diverged, match="diverged at t ="):
            for _ in range(20):
                p.advance(q0)
    finally:
        w.close()
    assert "QACC" in p.warnings[0]
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize(
    ("push", "message"),
    [
        ("1,2,3", "expected T,FX,FY,FZ,DURATION"),
        ("1,a,0,0,0.1", "FX is not a number"),
        ("1,0,0,0,0", "DURATION must lie in"),
        ("-1,0,0,0,0.1", "T must be ≥ 0"),
        ("1,nan,0,0,0.1", "FX must be finite"),
        ("99,10,0,0,0.1", "after the run's end"),
    ],
)
def test_bad_pushes_exit_2_and_write_nothing(tmp_path, push, message):
    out = tmp_path / "bad"
    res = _simulate(out, "--seconds", "1", f"--push={push}")
    assert res.returncode == 2, res.stderr + res.stdout
    assert message in res.stderr
    assert not out.exists()
    assert not list(tmp_path.iterdir())


def test_a_push_without_dynamics_exits_2(tmp_path):
    res = subprocess.run(
        [sys.executable, "-m", "vigil", "simulate", SCENE, "-o", str(tmp_path / "k")]
        + ["--push", "1,10,0,0,0.1", "--quiet"],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert res.returncode == 2
    assert "--push needs --dynamics" in res.stderr


def test_servos_the_physics_step_cannot_integrate_are_refused_by_joint():
    """Measured: without torque limits the knee servo diverges in the first step at
    ω·Δt ≈ 1.97 (kp 1.6e6) and holds at 0.98 (kp 4e5); the plant refuses ω·Δt ≥ 1 and a servo
    without a torque limit."""
    from vigil import plant, world

    w = world.build(REPO / SCENE, dynamics=True)
    try:
        q0 = w.home_qpos()
        knee = w.model.actuator("right_knee").id
        w.model.actuator_gainprm[knee, 0] = 1e7
        w.model.actuator_biasprm[knee, 1] = -1e7
        with pytest.raises(ValueError, match=r"servo right_knee: kp 1e\+07 .* is unstable"):
            plant.Plant(w.model, q0, 0.005, (), w.root_body())
        w.model.actuator_gainprm[knee, 0] = 1500.0
        w.model.actuator_biasprm[knee, 1] = -1500.0
        w.model.actuator_forcelimited[knee] = 0
        with pytest.raises(ValueError, match="servo right_knee: needs a torque limit"):
            plant.Plant(w.model, q0, 0.005, (), w.root_body())
        w.model.actuator_forcelimited[knee] = 1
        plant.Plant(w.model, q0, 0.005, (), w.root_body())  # the robot's own servos pass
    finally:
        w.close()


def test_a_slippery_patch_is_in_the_dynamic_world():
    from vigil import world

    patch = world.FloorPatch.parse("1,2,3,4.5,0.1")
    w = world.build(REPO / SCENE, dynamics=True, patches=[patch])
    try:
        g = w.model.geom("patch0")
        assert g.friction[0] == pytest.approx(0.1) and g.priority[0] == 1
        np.testing.assert_allclose(g.pos[:2], [2.0, 3.25])
        np.testing.assert_allclose(g.size, [1.0, 1.25, world.PATCH_THICKNESS / 2])
    finally:
        w.close()


@pytest.mark.parametrize(
    ("patch", "message"),
    [
        ("1,2,3", "expected X0,Y0,X1,Y1,MU"),
        ("3,0,1,1,0.1", "X0 < X1 and Y0 < Y1"),
        ("0,0,1,1,2", "MU must lie in [0, 1]"),
        ("0,0,1,x,0.1", "Y1 is not a number"),
    ],
)
def test_bad_patches_exit_2(tmp_path, patch, message):
    res = _simulate(tmp_path / "bad", "--seconds", "1", f"--slippery={patch}")
    assert res.returncode == 2 and message in res.stderr, res.stderr
    assert not list(tmp_path.iterdir())


def test_the_landmark_corrects_the_drift_to_the_goal(tmp_path):
    """The whole of `two_landmarks` in physics: the soles slide on its turns (the bias: a
    stance foot sliding, which leg odometry cannot see). With the landmark's correction the
    goal is reached within 5 cm and 5°; with the estimator's odometry alone
    (``--no-visual-correction``) the miss is reported, and larger."""
    corrected = tmp_path / "landmark"
    res = _simulate(corrected)
    assert res.returncode == 0, res.stderr + res.stdout
    m = json.loads((corrected / "metrics.json").read_text())
    c = m["dynamics"]["drift_correction"]
    assert m["status"] == "completed"
    assert c["mode"] == "landmark" and c["reanchors"] > 50 and c["refused"] == 0
    assert c["sightings_accepted"] > 1000
    assert m["goal"]["position_error"] < 0.05, m["goal"]
    assert m["goal"]["heading_error_deg"] < 5.0, m["goal"]
    # the localizer's drift against the truth recorded beside it
    tr = np.load(corrected / "trajectory.npz")
    assert tr["drift_estimate"].shape == tr["drift_applied"].shape == (len(tr["t"]) - 1, 3)
    assert np.hypot(*tr["drift_true"][-1, :2]) > 0.5  # the robot did drift from its reference
    err = np.hypot(*(tr["drift_estimate"][-1, :2] - tr["drift_true"][-1, :2]))
    assert err < 0.1, err

    blind = tmp_path / "odometry"
    res = _simulate(blind, "--no-visual-correction")
    m_blind = json.loads((blind / "metrics.json").read_text())
    miss = m_blind["goal"]["position_error"]
    print(
        f"goal error with the landmark {m['goal']['position_error'] * 100:.1f} cm / "
        f"{m['goal']['heading_error_deg']:.2f}°; odometry alone: status {m_blind['status']}, "
        f"{miss * 100:.1f} cm / {m_blind['goal']['heading_error_deg']:.2f}°"
    )
    assert m_blind["dynamics"]["drift_correction"]["mode"] == "odometry"
    assert m_blind["status"] != "completed" or miss > 2 * m["goal"]["position_error"]


def test_correction_options_need_dynamics_and_agree(tmp_path):
    for extra, message in [
        (["--correction", "off"], "need --dynamics"),
        (["--no-visual-correction", "--correction", "off"], "contradicts"),
    ]:
        cmd = [sys.executable, "-m", "vigil", "simulate", SCENE, "-o", str(tmp_path / "x")]
        if "contradicts" in message:
            cmd.append("--dynamics")
        res = subprocess.run(cmd + extra, cwd=REPO, capture_output=True, text=True, check=False)
        assert res.returncode == 2, res.stderr
        assert message in res.stderr, res.stderr
        assert not (tmp_path / "x").exists()


@pytest.mark.parametrize(
    "scene", ["model_landmark", "obstacles", "fig10_wide_fov", "four_landmarks", "free_space"]
)
def test_every_closed_loop_scene_walks_to_its_goal_in_physics(tmp_path, scene):
    """The closed-loop scenes in dynamic mode (the landmark's drift correction on), pushed
    while walking by 100 N × 0.1 s along ±x and 60 N × 0.1 s along ±y (world frame): no fall,
    the goal within 5 cm and 5°, a landmark in view, the contact ZMP inside the support
    polygon outside the pushes (to 1 mm: a foot rolling on its edge puts it on the
    boundary)."""
    out = tmp_path / scene
    pushes = ["10,100,0,0,0.1", "20,0,60,0,0.1", "25,-100,0,0,0.1", "30,0,-60,0,0.1"]
    res = subprocess.run(
        [sys.executable, "-m", "vigil", "simulate", f"datasets/scenes/{scene}.toml", "-o"]
        + [str(out), "--dynamics", "--no-video", "--no-rerun", "--quiet"]
        + [f"--push={p}" for p in pushes],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=900,
        check=False,
    )
    assert res.returncode == 0, res.stderr + res.stdout
    m = json.loads((out / "metrics.json").read_text())
    assert m["status"] == "completed"
    assert m["goal"]["position_error"] < 0.05, m["goal"]
    assert m["goal"]["heading_error_deg"] < 5.0, m["goal"]
    assert m["in_view"]["any_share"] >= 0.95, m["in_view"]
    assert m["zmp_margin"]["contacts_min_outside_pushes"] > -1e-3, m["zmp_margin"]
    assert m["dynamics"]["drift_correction"]["refused"] == 0
    assert len(m["dynamics"]["pushes"]) == 4
