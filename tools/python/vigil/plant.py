"""The plant of dynamic mode (``vigil simulate --dynamics``): MuJoCo's forward dynamics move the
humanoid, its joint servos track the controller's references, pushes are applied to the
pelvis, and falls and divergence are detected (``docs/dynamics.md``).

The controller never reads this module's state: it gets what the robot senses
(:meth:`Plant.sensors`: encoders, the waist IMU, the ankle force/torque sensors); the true
state (``qpos``, ``qvel``) is for rendering, recording and the metrics only.

Per control tick (200 Hz) :meth:`Plant.advance` runs ``substeps`` physics steps (1 kHz): the
joint references are interpolated linearly from the previous tick's to this tick's, and each
position actuator gets ``ctrl = q_ref + (kv / kp) q̇_ref``, which makes MuJoCo's
``kp (ctrl − q) − kv q̇`` the servo ``kp (q_ref − q) + kv (q̇_ref − q̇)`` with the damping
integrated implicitly (``implicitfast``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vigil.errors import finite_fields

FALL_HEIGHT = 0.45
"""A fall: the pelvis below this height above the floor, metres (0.65 m walking; the pelvis
of a robot kneeling or sitting is lower)."""
MAX_OMEGA_DT = 1.0
"""The largest ω·Δt of a joint servo (explicit position term: 2 is the stability bound of the
undamped oscillator; 1 keeps a margin for the coupling between joints)."""
CONTACT_FORCE = 20.0
"""A sole carrying at least this normal force (N) is part of the support polygon."""
FALL_TILT_DEG = 45.0
"""A fall: the pelvis's z axis more than this far from the vertical, degrees."""


@dataclass(frozen=True)
class Push:
    """A force on the pelvis, world frame: from ``t`` for ``duration`` seconds."""

    t: float
    force: tuple[float, float, float]
    duration: float

    @property
    def impulse(self) -> float:
        """‖F‖·duration, N·s."""
        return math.hypot(*self.force) * self.duration

    @staticmethod
    def parse(text: str) -> Push:
        """``T,FX,FY,FZ,DURATION`` (s, N, N, N, s). Raises ValueError naming the field."""
        values = finite_fields("--push", text, ("T", "FX", "FY", "FZ", "DURATION"))
        t, fx, fy, fz, duration = values
        if t < 0:
            raise ValueError(f"--push {text}: T must be ≥ 0 s, got {t}")
        if not 0 < duration <= 10:
            raise ValueError(f"--push {text}: DURATION must lie in (0, 10] s, got {duration}")
        if max(abs(fx), abs(fy), abs(fz)) > 10_000:
            raise ValueError(f"--push {text}: each force component must lie in [-10000, 10000] N")
        return Push(t, (fx, fy, fz), duration)


class Diverged(RuntimeError):
    """The physics state became non-finite."""


class Plant:
    """MuJoCo's ``model`` (a world built with ``dynamics=True``) started at configuration
    ``q0`` at rest; ``dt`` is the control period (a whole number of physics steps)."""

    def __init__(
        self, model, q0: np.ndarray, dt: float, pushes: tuple[Push, ...] = (), root_body: int = 1
    ):
        import mujoco

        self._mj = mujoco
        self.model = model
        self.data = mujoco.MjData(model)
        self.substeps = round(dt / model.opt.timestep)
        if self.substeps < 1 or abs(self.substeps * model.opt.timestep - dt) > 1e-9:
            raise ValueError(
                f"the control period {dt} s is not a whole number of physics steps "
                f"({model.opt.timestep} s)"
            )
        self.dt = dt
        self.root = root_body
        self.pushes = tuple(pushes)
        kinds = model.actuator_trntype
        if model.nu == 0 or np.any(kinds != mujoco.mjtTrn.mjTRN_JOINT):
            raise ValueError("the robot needs one joint actuator per joint")
        joints = model.actuator_trnid[:, 0]
        self.qadr = model.jnt_qposadr[joints].copy()
        self.dadr = model.jnt_dofadr[joints].copy()
        self.kp = model.actuator_gainprm[:, 0].copy()
        self.kv = -model.actuator_biasprm[:, 2].copy()
        self.data.qpos[:] = q0
        self.data.qvel[:] = 0.0
        self.data.ctrl[:] = q0[self.qadr]
        mujoco.mj_forward(model, self.data)
        self._check_servos(joints)
        self._q_ref = np.array(q0, float)
        self.time = 0.0
        self._sensor = {
            model.sensor(i).name: (int(model.sensor_adr[i]), int(model.sensor_dim[i]))
            for i in range(model.nsensor)
        }
        names = [model.joint(int(j)).name for j in joints]
        self._encoders = [self._sensor[f"{n}_pos"][0] for n in names]
        self._velocities = [self._sensor[f"{n}_vel"][0] for n in names]
        # the ctrl of every physics step of the last tick (what replay needs)
        self.ctrl_steps = np.zeros((self.substeps, model.nu))
        self.push_steps = np.zeros((self.substeps, 3))
        self.warnings: list[str] = []
        self.floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
        # each sole geom and the site at its centre (the support polygon's rectangles)
        self.soles = {
            model.geom(f"{side}_sole").id: model.site(f"{side}_foot").id
            for side in ("left", "right")
        }
        self._bad = [
            int(mujoco.mjtWarning.mjWARN_BADQPOS),
            int(mujoco.mjtWarning.mjWARN_BADQVEL),
            int(mujoco.mjtWarning.mjWARN_BADQACC),
        ]

    def _check_servos(self, joints: np.ndarray) -> None:
        """Refuses servos the physics step cannot integrate, naming the joint: gains that are
        not positive and finite, missing or inverted torque limits, or a stiffness whose
        natural frequency ω = √(kp / I) (I: the joint's diagonal of the mass matrix at the
        start, armature included) makes ω·Δt ≥ :data:`MAX_OMEGA_DT` — the position term is
        integrated explicitly (only the damping is implicit), and such a servo diverges."""
        mj, m = self._mj, self.model
        inertia = np.zeros((m.nv, m.nv))
        mj.mj_fullM(m, self.data, inertia)
        dt = m.opt.timestep
        for i, j in enumerate(joints):
            name = m.joint(int(j)).name
            kp, kv = float(self.kp[i]), float(self.kv[i])
            if not (math.isfinite(kp) and kp > 0 and math.isfinite(kv) and kv >= 0):
                raise ValueError(f"servo {name}: kp {kp} and kv {kv} must be positive and finite")
            lo, hi = (float(v) for v in m.actuator_forcerange[i])
            if not (m.actuator_forcelimited[i] and math.isfinite(lo) and lo < 0 < hi):
                raise ValueError(
                    f"servo {name}: needs a torque limit (forcerange lo < 0 < hi), got "
                    f"{'none' if not m.actuator_forcelimited[i] else (lo, hi)}"
                )
            omega_dt = math.sqrt(kp / inertia[self.dadr[i], self.dadr[i]]) * dt
            if omega_dt >= MAX_OMEGA_DT:
                raise ValueError(
                    f"servo {name}: kp {kp:g} N·m/rad on {inertia[self.dadr[i], self.dadr[i]]:.3g} "
                    f"kg·m² is unstable with {dt * 1e3:g} ms physics steps "
                    f"(ω·Δt = {omega_dt:.2f} ≥ {MAX_OMEGA_DT})"
                )

    def _read(self, name: str) -> np.ndarray:
        adr, dim = self._sensor[name]
        return self.data.sensordata[adr : adr + dim].copy()

    def sensors(self) -> dict[str, np.ndarray]:
        """What the robot senses now: ``joint_pos``, ``joint_vel`` (actuator order = qpos
        order), ``gyro`` and ``accel`` (site ``imu``), ``ft_right``/``ft_left`` (force then
        torque, in the sensor site's frame: the wrench the foot exerts on the sole plate),
        as the last physics step computed them: from its state before integration, one
        physics step (1 ms) old, as a sampled sensor is."""
        sd = self.data.sensordata
        return {
            "joint_pos": sd[self._encoders].copy(),
            "joint_vel": sd[self._velocities].copy(),
            "gyro": self._read("imu_gyro"),
            "accel": self._read("imu_accel"),
            "ft_right": np.concatenate(
                [self._read("right_ft_force"), self._read("right_ft_torque")]
            ),
            "ft_left": np.concatenate([self._read("left_ft_force"), self._read("left_ft_torque")]),
        }

    def push_force(self, t: float) -> np.ndarray:
        """The sum of the pushes acting at time ``t`` (world frame, N)."""
        f = np.zeros(3)
        for p in self.pushes:
            if p.t <= t < p.t + p.duration:
                f += p.force
        return f

    def advance(self, q_ref: np.ndarray, qdot_ref: np.ndarray | None = None) -> None:
        """One control tick: the servos track from the previous reference to ``q_ref`` (nq)
        with the velocity reference ``qdot_ref`` (nv; default: the references' difference
        over the tick) over ``substeps`` physics steps. Raises :class:`Diverged` when the
        state stops being finite."""
        mj, d = self._mj, self.data
        start = self._q_ref[self.qadr]
        end = np.asarray(q_ref, float)[self.qadr]
        if qdot_ref is None:
            speed = (end - start) / self.dt
        else:
            speed = np.asarray(qdot_ref, float)[self.dadr]
        lead = (self.kv / self.kp) * speed
        # MuJoCo's warnings (an unstable state) are kept for the error, not printed and
        # appended to MUJOCO_LOG.TXT in the user's folder by MuJoCo's default handler
        previous = mj.get_mju_user_warning()
        mj.set_mju_user_warning(self.warnings.append)
        try:
            self._substeps(start, end, lead)
        finally:
            mj.set_mju_user_warning(previous)
        self._q_ref = np.array(q_ref, float)
        self.time = float(d.time)

    def _substeps(self, start: np.ndarray, end: np.ndarray, lead: np.ndarray) -> None:
        mj, m, d = self._mj, self.model, self.data
        for s in range(self.substeps):
            a = (s + 1) / self.substeps
            ctrl = (1.0 - a) * start + a * end + lead
            d.ctrl[:] = ctrl
            self.ctrl_steps[s] = d.ctrl
            self.push_steps[s] = self.push_force(d.time)
            d.xfrc_applied[self.root, :3] = self.push_steps[s]
            mj.mj_step(m, d)
            # MuJoCo resets the state when it meets a non-finite or huge qpos/qvel/qacc (and
            # counts a warning): that is a divergence, not a fresh start
            bad = [w for w in self._bad if d.warning[w].number > 0]
            if bad or not (np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel))):
                what = "; ".join(self.warnings) or "non-finite state"
                raise Diverged(f"the physics state diverged at t = {d.time:.3f} s: {what}")

    def contact_zmp(self) -> tuple[np.ndarray, float]:
        """The ZMP measured from the contacts with the floor (ground truth, not a sensor):
        the centre of pressure Σ fₙ pᵢ / Σ fₙ of the normal forces, world (x, y), metres, and
        its signed distance to the support polygon of the soles that carry at least
        :data:`CONTACT_FORCE` (positive inside, metres); NaN and NaN when nothing stands on
        the floor."""
        from vigil._core import synthesis

        mj, m, d = self._mj, self.model, self.data
        total, moment = 0.0, np.zeros(2)
        wrench = np.zeros(6)
        carried = dict.fromkeys(self.soles, 0.0)
        for i in range(d.ncon):
            c = d.contact[i]
            if self.floor not in (c.geom1, c.geom2) or c.efc_address < 0:
                continue
            mj.mj_contactForce(m, d, i, wrench)
            # the contact frame's first row is the normal; on the floor it is ±z
            fz = abs(wrench[0] * c.frame[2])
            total += fz
            moment += fz * c.pos[:2]
            other = c.geom2 if c.geom1 == self.floor else c.geom1
            if other in carried:
                carried[other] += fz
        if total <= 0.0:
            return np.full(2, np.nan), math.nan
        zmp = moment / total
        soles = []
        for geom, site in self.soles.items():
            if carried[geom] >= CONTACT_FORCE:
                r = d.site_xmat[site]
                soles.append((*d.site_xpos[site][:2], math.atan2(r[3], r[0])))
        return zmp, synthesis.support_margin(soles, (float(zmp[0]), float(zmp[1])))

    def fallen(self) -> str | None:
        """Why the robot has fallen (pelvis too low, or tilted too far), None when it stands."""
        z = float(self.data.xpos[self.root][2])
        if z < FALL_HEIGHT:
            return f"pelvis at {z:.2f} m (below {FALL_HEIGHT} m)"
        tilt = math.degrees(math.acos(max(-1.0, min(1.0, float(self.data.xmat[self.root][8])))))
        if tilt > FALL_TILT_DEG:
            return f"pelvis tilted {tilt:.0f}° (more than {FALL_TILT_DEG:.0f}°)"
        return None
