//! [`Estimator`]: the floating base, the CoM and the measured ZMP from what a robot senses —
//! joint encoders, a pelvis IMU (gyro, accelerometer) and the two ankle force/torque sensors.
//! Never from the simulator's state (docs/dynamics.md, "Estimator").
//!
//! - **Tilt**: the gyro integrated, `R ← R·exp(ω dt)`, corrected towards the accelerometer's
//!   gravity direction (a complementary filter of time constant `tilt_time_constant`):
//!   with `g = R·a/‖a‖`, `R ← exp((g × ẑ)·dt/τ)·R`, only while `‖a‖` is within
//!   `gravity_band` of g.
//! - **Yaw**: the gyro, corrected towards the stance feet's yaw (their yaw when they landed)
//!   with time constant `yaw_time_constant`.
//! - **Position**: leg odometry. A contact foot's pivot — the point of its sole under its
//!   centre of pressure — stays where it was on the floor (z = 0) from one tick to the next;
//!   the base is placed so that the contact feet, weighted by their normal forces, keep their
//!   pivots (`pivot_odometry`; otherwise each sole centre stays where the foot landed, its
//!   anchor). Airborne, the base moves at its last velocity.
//! - **Contact**: a foot's normal force (through its sensor) above `contact_on` makes it a
//!   contact, below `contact_off` releases it (hysteresis).
//! - **Twist**: the gyro's angular velocity; the base's linear velocity from the contact
//!   feet's sole centres at rest (`J_lin·v = 0`).
//! - **CoM** and its velocity through the kinematics ([`com`], [`com_jacobian`]) at the
//!   estimated configuration; the **measured ZMP** from the two wrenches: each foot's centre
//!   of pressure on the sole's bottom (`sensor_height` below the sensor), combined weighted by
//!   the normal forces; none when no foot carries `zmp_min_force`.

use super::WalkError;
use crate::kinematics::{com, com_jacobian, forward_kinematics, point_jacobian};
use crate::model::{Data, JointKind, Model};
use nalgebra::{DVector, Isometry3, Matrix3xX, Matrix6xX, UnitQuaternion, Vector3};

/// Standard gravity, m/s².
pub const GRAVITY: f64 = 9.81;

/// One tick of sensor readings, as MuJoCo's sensors give them (sensor-site frames).
#[derive(Debug, Clone, PartialEq)]
pub struct Sensed {
    /// Joint encoders, the hinges in qpos order (nq − 7).
    pub joint_pos: Vec<f64>,
    /// Joint velocities, in dof order (nv − 6).
    pub joint_vel: Vec<f64>,
    /// Gyro at site `imu`: angular velocity, rad/s, site frame.
    pub gyro: [f64; 3],
    /// Accelerometer at site `imu`: specific force (gravity included, +g up at rest), m/s².
    pub accel: [f64; 3],
    /// Left ankle force/torque sensor at site `left_ft`: force (N) then torque (N·m), site
    /// frame — the wrench the foot exerts on the sole plate below it.
    pub ft_left: [f64; 6],
    /// The same at site `right_ft`.
    pub ft_right: [f64; 6],
}

impl Sensed {
    /// Checks lengths against `model` and that every reading is finite.
    pub fn validate(&self, model: &Model) -> Result<(), WalkError> {
        let (nj, nd) = (model.nq - 7, model.nv - 6);
        if self.joint_pos.len() != nj {
            return Err(WalkError::Sensed(format!(
                "joint_pos: expected {nj} values, got {}",
                self.joint_pos.len()
            )));
        }
        if self.joint_vel.len() != nd {
            return Err(WalkError::Sensed(format!(
                "joint_vel: expected {nd} values, got {}",
                self.joint_vel.len()
            )));
        }
        for (name, values) in [
            ("joint_pos", &self.joint_pos[..]),
            ("joint_vel", &self.joint_vel[..]),
            ("gyro", &self.gyro[..]),
            ("accel", &self.accel[..]),
            ("ft_left", &self.ft_left[..]),
            ("ft_right", &self.ft_right[..]),
        ] {
            if let Some(i) = values.iter().position(|x| !x.is_finite()) {
                return Err(WalkError::Sensed(format!(
                    "{name}[{i}] is not finite ({})",
                    values[i]
                )));
            }
        }
        Ok(())
    }
}

/// The estimator's constants (docs/dynamics.md has their reasons).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimatorParams {
    /// Time constant of the accelerometer's correction of the tilt, s.
    pub tilt_time_constant: f64,
    /// Time constant of the stance feet's correction of the yaw, s.
    pub yaw_time_constant: f64,
    /// The accelerometer corrects the tilt only while ‖a‖ is within this of g, m/s².
    pub gravity_band: f64,
    /// Normal force above which a foot becomes a contact, N.
    pub contact_on: f64,
    /// Normal force below which a contact is released, N.
    pub contact_off: f64,
    /// Height of the force/torque sensor's origin above the sole's bottom, m.
    pub sensor_height: f64,
    /// Least total normal force for a measured ZMP, N.
    pub zmp_min_force: f64,
    /// Leg odometry by pivots (a contact foot's point under its centre of pressure stays
    /// where it was from one tick to the next) instead of anchors (a contact foot's sole
    /// centre stays where it landed): a foot rolling on an edge keeps its edge.
    pub pivot_odometry: bool,
}

impl Default for EstimatorParams {
    /// τ_tilt 20 s (walking's accelerations bias the accelerometer: 1 s gave 2.2° of tilt
    /// error in the harness, 20 s 0.4°; the gyro does not drift in simulation), τ_yaw 1 s, ±2 m/s² around g; contact on above 60 N (about a tenth of the
    /// weight), off below 30 N; hrp2c's sensor 0.02 m above the sole; ZMP from 30 N.
    fn default() -> Self {
        EstimatorParams {
            tilt_time_constant: 20.0,
            yaw_time_constant: 1.0,
            gravity_band: 2.0,
            contact_on: 60.0,
            contact_off: 30.0,
            sensor_height: 0.02,
            zmp_min_force: 30.0,
            pivot_odometry: true,
        }
    }
}

impl EstimatorParams {
    fn validate(&self) -> Result<(), WalkError> {
        for (name, value) in [
            ("tilt_time_constant", self.tilt_time_constant),
            ("yaw_time_constant", self.yaw_time_constant),
            ("gravity_band", self.gravity_band),
            ("contact_on", self.contact_on),
            ("contact_off", self.contact_off),
            ("zmp_min_force", self.zmp_min_force),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(WalkError::Sensed(format!(
                    "estimator parameter {name} = {value}: must be finite and positive"
                )));
            }
        }
        if !(self.sensor_height.is_finite() && self.sensor_height >= 0.0)
            || self.contact_off > self.contact_on
        {
            return Err(WalkError::Sensed(
                "estimator parameters: sensor_height must be ≥ 0 and contact_off ≤ contact_on"
                    .into(),
            ));
        }
        Ok(())
    }
}

/// What the estimator knows after a tick (world frame, SI units). Index 0 is the left foot,
/// 1 the right foot.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// The configuration (nq, MuJoCo qpos order): estimated base, encoders.
    pub q: DVector<f64>,
    /// The velocity (nv): base linear (world) and angular (base frame), joint velocities.
    pub v: DVector<f64>,
    /// Centre of mass, m.
    pub com: Vector3<f64>,
    /// Its velocity, m/s.
    pub com_velocity: Vector3<f64>,
    /// Measured ZMP on the floor, or none when no foot carries weight.
    pub zmp: Option<[f64; 2]>,
    /// Each foot's centre of pressure (world), when it carries weight.
    pub cop: [Option<Vector3<f64>>; 2],
    /// Each foot's normal force (ground on the robot, sensor frame z), N.
    pub normal_force: [f64; 2],
    /// Each foot's contact state.
    pub contacts: [bool; 2],
    /// Each foot's sole-centre pose at the estimated configuration.
    pub feet: [Isometry3<f64>; 2],
    /// The static joint torques (nv; zero on the base): those that hold the measured foot
    /// wrenches, `−Σ J_ftᵀ W` with W the ground's wrench on each foot at its sensor, plus
    /// those that hold each joint's subtree against gravity, `M g ∂c_z/∂q` (the estimated
    /// configuration; accelerations left out).
    pub joint_torque: DVector<f64>,
}

impl Estimate {
    /// The estimated base pose.
    pub fn base(&self) -> Isometry3<f64> {
        base_pose(self.q.as_slice())
    }
}

fn base_pose(q: &[f64]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Vector3::new(q[0], q[1], q[2]).into(),
        UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[3], q[4], q[5], q[6])),
    )
}

fn yaw_of(rotation: &UnitQuaternion<f64>) -> f64 {
    let x = rotation * Vector3::x();
    x.y.atan2(x.x)
}

/// The floating-base estimator (module documentation).
pub struct Estimator {
    params: EstimatorParams,
    dt: f64,
    data: Data,
    /// Sites: left_foot, right_foot, left_ft, right_ft, imu.
    feet: [usize; 2],
    ft: [usize; 2],
    imu: usize,
    attitude: UnitQuaternion<f64>,
    position: Vector3<f64>,
    velocity: Vector3<f64>,
    anchors: [Option<(Vector3<f64>, f64)>; 2],
    /// Each contact foot's pivot: (sole-frame point, its world position on the floor).
    pivots: [Option<(Vector3<f64>, Vector3<f64>)>; 2],
    estimate: Estimate,
    jac: Matrix6xX<f64>,
    com_jac: Matrix3xX<f64>,
}

impl Estimator {
    /// An estimator ticking every `dt` seconds for `model` (a free root joint, sites
    /// `left_foot`, `right_foot`, `left_ft`, `right_ft`, `imu`), starting from the known
    /// configuration `q0` with both feet standing where `q0` puts them.
    pub fn new(
        model: &Model,
        params: EstimatorParams,
        dt: f64,
        q0: &DVector<f64>,
    ) -> Result<Estimator, WalkError> {
        params.validate()?;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(WalkError::Sensed(format!(
                "estimator period {dt}: must be positive"
            )));
        }
        let root = model.joints.first().map(|j| (j.kind, j.qpos_adr));
        if root != Some((JointKind::Free, 0)) || q0.len() != model.nq {
            return Err(WalkError::Sensed(
                "the estimator needs a model whose first joint is the free root and q0 of nq"
                    .into(),
            ));
        }
        let feet = [model.site_id("left_foot")?, model.site_id("right_foot")?];
        let ft = [model.site_id("left_ft")?, model.site_id("right_ft")?];
        let imu = model.site_id("imu")?;
        let mut data = Data::new(model);
        forward_kinematics(model, &mut data, q0.as_slice())?;
        let base = base_pose(q0.as_slice());
        let anchors = feet.map(|s| {
            let pose = data.site_pose(s);
            let mut p = pose.translation.vector;
            p.z = 0.0;
            Some((p, yaw_of(&pose.rotation)))
        });
        let feet_poses = feet.map(|s| *data.site_pose(s));
        let estimate = Estimate {
            q: q0.clone(),
            v: DVector::zeros(model.nv),
            com: com(model, &data),
            com_velocity: Vector3::zeros(),
            zmp: None,
            cop: [None, None],
            normal_force: [0.0; 2],
            contacts: [true; 2],
            feet: feet_poses,
            joint_torque: DVector::zeros(model.nv),
        };
        Ok(Estimator {
            params,
            dt,
            data,
            feet,
            ft,
            imu,
            attitude: base.rotation,
            position: base.translation.vector,
            velocity: Vector3::zeros(),
            anchors,
            pivots: [None, None],
            estimate,
            jac: Matrix6xX::zeros(model.nv),
            com_jac: Matrix3xX::zeros(model.nv),
        })
    }

    /// The last estimate.
    pub fn estimate(&self) -> &Estimate {
        &self.estimate
    }

    /// The kinematics at the estimated configuration.
    pub fn data(&self) -> &Data {
        &self.data
    }

    /// Each foot's anchor (sole centre on the floor and yaw) while it is a contact.
    pub fn anchors(&self) -> [Option<(Vector3<f64>, f64)>; 2] {
        self.anchors
    }

    fn write_base(&mut self) {
        let q = &mut self.estimate.q;
        let (p, r) = (self.position, self.attitude);
        q.rows_mut(0, 7)
            .copy_from_slice(&[p.x, p.y, p.z, r.w, r.i, r.j, r.k]);
    }

    /// One tick: reads `sensed`, updates the estimate and returns it.
    pub fn update(&mut self, model: &Model, sensed: &Sensed) -> Result<&Estimate, WalkError> {
        sensed.validate(model)?;
        let (dt, params) = (self.dt, self.params);
        self.estimate
            .q
            .rows_mut(7, model.nq - 7)
            .copy_from_slice(&sensed.joint_pos);
        self.estimate
            .v
            .rows_mut(6, model.nv - 6)
            .copy_from_slice(&sensed.joint_vel);

        // The IMU site's orientation in the base frame (from the model's kinematics).
        let imu_in_base = {
            let site = &model.sites[self.imu];
            let root = self.data.body_pose(model.root_body).rotation;
            (root.inverse() * self.data.body_pose(site.body).rotation) * site.quat
        };
        let omega = imu_in_base * Vector3::from(sensed.gyro);
        // Gyro integration, then the accelerometer's tilt correction.
        self.attitude *= UnitQuaternion::from_scaled_axis(omega * dt);
        let accel = self.attitude * (imu_in_base * Vector3::from(sensed.accel));
        let norm = accel.norm();
        if (norm - GRAVITY).abs() < params.gravity_band {
            let error = (accel / norm).cross(&Vector3::z());
            self.attitude =
                UnitQuaternion::from_scaled_axis(error * (dt / params.tilt_time_constant))
                    * self.attitude;
        }
        self.attitude.renormalize();

        // Wrenches: the ground's on the robot through each sensor is minus the reading.
        self.write_base();
        forward_kinematics(model, &mut self.data, self.estimate.q.as_slice())?;
        let mut cops = [None, None];
        let mut cops_ft = [None, None];
        let mut forces = [0.0; 2];
        let mut wrenches = [(Vector3::zeros(), Vector3::zeros()); 2];
        for (i, reading) in [sensed.ft_left, sensed.ft_right].iter().enumerate() {
            let f = -Vector3::new(reading[0], reading[1], reading[2]);
            let tau = -Vector3::new(reading[3], reading[4], reading[5]);
            let r = self.data.site_pose(self.ft[i]).rotation;
            wrenches[i] = (r * f, r * tau);
            forces[i] = f.z;
            if f.z > params.zmp_min_force.min(params.contact_off) {
                let d = params.sensor_height;
                let local = Vector3::new(-(tau.y + f.x * d) / f.z, (tau.x - f.y * d) / f.z, -d);
                cops_ft[i] = Some(nalgebra::Point3::from(local));
                cops[i] = Some(self.data.site_pose(self.ft[i]) * nalgebra::Point3::from(local));
            }
        }
        let was = self.estimate.contacts;
        let contacts: [bool; 2] = std::array::from_fn(|i| {
            if was[i] {
                forces[i] >= params.contact_off
            } else {
                forces[i] > params.contact_on
            }
        });
        let weights: [f64; 2] =
            std::array::from_fn(|i| if contacts[i] { forces[i].max(1.0) } else { 0.0 });
        let total: f64 = weights.iter().sum();

        // Yaw towards the anchored feet.
        if total > 0.0 {
            let mut dyaw = 0.0;
            for i in 0..2 {
                if let (true, Some((_, yaw))) = (was[i] && contacts[i], self.anchors[i]) {
                    let now = yaw_of(&self.data.site_pose(self.feet[i]).rotation);
                    dyaw += weights[i] * crate::pattern::wrap_angle(yaw - now);
                }
            }
            let dyaw = dyaw / total * (dt / params.yaw_time_constant);
            self.attitude =
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), dyaw) * self.attitude;
        }
        self.write_base();
        forward_kinematics(model, &mut self.data, self.estimate.q.as_slice())?;

        // Landing feet take their anchors from the estimate; lifted feet lose them.
        for i in 0..2 {
            if contacts[i] && (!was[i] || self.anchors[i].is_none()) {
                let pose = self.data.site_pose(self.feet[i]);
                let mut p = pose.translation.vector;
                p.z = 0.0;
                self.anchors[i] = Some((p, yaw_of(&pose.rotation)));
            } else if !contacts[i] {
                self.anchors[i] = None;
            }
        }
        // Position from the contact feet: each keeps its pivot (the point of the sole under
        // its centre of pressure at the last tick, on the floor) where it was, or, without
        // `pivot_odometry`, its sole centre on its anchor.
        let mut p = Vector3::zeros();
        let mut used = 0.0;
        for i in 0..2 {
            if !contacts[i] {
                continue;
            }
            let pose = self.data.site_pose(self.feet[i]);
            let held = if params.pivot_odometry {
                self.pivots[i].map(|(local, world)| (pose * nalgebra::Point3::from(local), world))
            } else {
                self.anchors[i]
                    .map(|(anchor, _)| (nalgebra::Point3::from(pose.translation.vector), anchor))
            };
            if let Some((now, world)) = held {
                p += weights[i] * (world - (now.coords - self.position));
                used += weights[i];
            }
        }
        if used > 0.0 {
            self.position = p / used;
        } else if total == 0.0 {
            self.position += self.velocity * dt;
        }
        self.write_base();
        forward_kinematics(model, &mut self.data, self.estimate.q.as_slice())?;
        // The pivots of the next tick: the sole's point under the CoP now (the sole centre
        // without one), moved onto the floor.
        for i in 0..2 {
            self.pivots[i] = contacts[i].then(|| {
                let pose = self.data.site_pose(self.feet[i]);
                let ft = self.data.site_pose(self.ft[i]);
                let world = cops_ft[i]
                    .map(|c| ft * c)
                    .unwrap_or(nalgebra::Point3::from(pose.translation.vector));
                let mut local = pose.inverse() * world;
                local.z = 0.0;
                let mut on_floor = (pose * local).coords;
                on_floor.z = 0.0;
                (local.coords, on_floor)
            });
        }
        self.write_base();
        forward_kinematics(model, &mut self.data, self.estimate.q.as_slice())?;

        // Twist: the contact feet's sole centres at rest.
        self.estimate.v.rows_mut(0, 3).fill(0.0);
        self.estimate.v.rows_mut(3, 3).copy_from(&omega);
        if total > 0.0 {
            let mut v = Vector3::zeros();
            for i in 0..2 {
                if contacts[i] {
                    let site = self.feet[i];
                    let point = self.data.site_pose(site).translation.vector;
                    point_jacobian(
                        model,
                        &self.data,
                        model.sites[site].body,
                        &point,
                        &mut self.jac,
                    )?;
                    let moving = self.jac.fixed_rows::<3>(0) * &self.estimate.v;
                    v -= weights[i] * moving;
                }
            }
            self.velocity = v / total;
        }
        self.estimate.v.rows_mut(0, 3).copy_from(&self.velocity);
        com_jacobian(model, &self.data, &mut self.com_jac)?;
        self.estimate.com = com(model, &self.data);
        self.estimate.com_velocity = &self.com_jac * &self.estimate.v;

        // The measured ZMP, from the centres of pressure at the final estimate.
        let cops: [Option<nalgebra::Point3<f64>>; 2] =
            std::array::from_fn(|i| cops_ft[i].map(|c| self.data.site_pose(self.ft[i]) * c));
        let mut sum = Vector3::zeros();
        let mut weight = 0.0;
        for i in 0..2 {
            if let Some(c) = cops[i] {
                sum += forces[i] * c.coords;
                weight += forces[i];
            }
        }
        self.estimate.zmp = (weight >= params.zmp_min_force).then(|| {
            let z = sum / weight;
            [z.x, z.y]
        });
        // The legs' static torques.
        self.estimate.joint_torque.fill(0.0);
        for (i, (f, m)) in wrenches.iter().enumerate() {
            let site = self.ft[i];
            let point = self.data.site_pose(site).translation.vector;
            point_jacobian(
                model,
                &self.data,
                model.sites[site].body,
                &point,
                &mut self.jac,
            )?;
            for d in 6..model.nv {
                let column = self.jac.column(d);
                self.estimate.joint_torque[d] -=
                    column.fixed_rows::<3>(0).dot(f) + column.fixed_rows::<3>(3).dot(m);
            }
        }
        // Gravity of each joint's subtree (the part it carries, MuJoCo's qfrc_bias at rest).
        let weight = model.mass() * GRAVITY;
        for d in 6..model.nv {
            self.estimate.joint_torque[d] += weight * self.com_jac[(2, d)];
        }
        self.estimate.cop = cops.map(|c| c.map(|p| p.coords));
        self.estimate.normal_force = forces;
        self.estimate.contacts = contacts;
        self.estimate.feet = self.feet.map(|s| *self.data.site_pose(s));
        Ok(&self.estimate)
    }
}
