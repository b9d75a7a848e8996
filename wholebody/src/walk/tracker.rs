//! [`track`]: the whole-body motion that follows a walking pattern, with its tracking errors
//! and joint-limit clearance.

use super::WalkError;
use crate::kinematics::{com, forward_kinematics, integrate};
use crate::model::{Data, Frame, JointKind, Model};
use crate::pattern::{FootState, Pattern, PatternParams, SoleRectangle, wrap_angle};
use crate::sot::{
    ComTask, FramePoseTask, JointLimitTask, Level, PoseComponents, PostureTask, Stack, Task,
};
use nalgebra::{DVector, Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};

/// Tolerances and gains of the whole-body tracking (see the module documentation for the
/// stack's layout).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingParams {
    /// Largest acceptable foot (sole-centre site) position error, metres.
    pub position_tolerance: f64,
    /// Largest acceptable foot rotation error (angle of `R·R*ᵀ`), radians.
    pub rotation_tolerance: f64,
    /// Largest acceptable CoM error, metres (over the tracked 3 or 2 coordinates).
    pub com_tolerance: f64,
    /// Track only the CoM's ground projection (2-D) instead of the 3-D CoM.
    pub planar_com: bool,
    /// Damping k of the feet + CoM level's inverse (m): bounds the step near the legs'
    /// singularities (stretched knees) at the price of a slower approach there.
    pub damping: f64,
    /// Largest distance (m) a foot or CoM target may lie from where the foot or CoM is: farther
    /// pattern targets are approached along the straight line, this far per sample. Normal
    /// walking moves them ≤ 3 mm per 5 ms; an unreachable target then costs a bounded step
    /// instead of a diverging one.
    pub max_target_step: f64,
    /// Largest rotation (rad) between a foot's target and its pose, as for `max_target_step`.
    pub max_target_turn: f64,
    /// Buffer inside each joint limit where the joint-limit level acts, radians.
    pub joint_limit_margin: f64,
    /// Rate of the joint-limit level, 1/s.
    pub joint_limit_gain: f64,
    /// Rate of the pelvis- and chest-attitude level (upright, turned with the feet), 1/s.
    pub attitude_gain: f64,
    /// Rate of the posture level (half-sitting), 1/s.
    pub posture_gain: f64,
    /// Largest joint speed, rad/s (m/s for the pelvis): a faster q̇ is scaled down as a whole
    /// (its direction, hence the priorities, kept), which bounds the step near singularities.
    pub max_joint_speed: f64,
    /// Largest number of Newton steps spent bringing the robot onto the initial stance.
    pub settle_iterations: usize,
}

impl Default for TrackingParams {
    /// 1 mm, 0.01 rad, 1 mm; 3-D CoM; damping 1e-2; targets at most 10 mm / 0.05 rad ahead;
    /// limits with a 0.03 rad buffer at 20 /s; pelvis and chest attitudes at 20 /s; posture at 1 /s; joint
    /// speeds up to 10 rad/s; up to 200 settling steps.
    fn default() -> Self {
        TrackingParams {
            position_tolerance: 1e-3,
            rotation_tolerance: 0.01,
            com_tolerance: 1e-3,
            planar_com: false,
            damping: 1e-2,
            max_target_step: 0.01,
            max_target_turn: 0.05,
            joint_limit_margin: 0.03,
            joint_limit_gain: 20.0,
            attitude_gain: 20.0,
            posture_gain: 1.0,
            max_joint_speed: 10.0,
            settle_iterations: 200,
        }
    }
}

impl TrackingParams {
    fn validate(&self) -> Result<(), WalkError> {
        for (name, value) in [
            ("position_tolerance", self.position_tolerance),
            ("rotation_tolerance", self.rotation_tolerance),
            ("com_tolerance", self.com_tolerance),
            ("damping", self.damping),
            ("max_target_step", self.max_target_step),
            ("max_target_turn", self.max_target_turn),
            ("joint_limit_margin", self.joint_limit_margin),
            ("joint_limit_gain", self.joint_limit_gain),
            ("attitude_gain", self.attitude_gain),
            ("posture_gain", self.posture_gain),
            ("max_joint_speed", self.max_joint_speed),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(WalkError::Parameter {
                    name,
                    value,
                    reason: "must be finite and positive",
                });
            }
        }
        Ok(())
    }
}

/// A sample where a level-1 task missed its tolerance after the step.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackingViolation {
    /// Sample index k.
    pub sample: usize,
    /// Its time, seconds.
    pub time: f64,
    /// `left foot`, `right foot` or `com`.
    pub task: &'static str,
    /// Position error, metres.
    pub position: f64,
    /// Rotation error, radians (0 for the CoM).
    pub rotation: f64,
}

/// The smallest distance of any joint to its limits over the motion (negative: beyond).
#[derive(Debug, Clone, PartialEq)]
pub struct JointLimitReport {
    /// min over samples and limited joints of min(q − lo, hi − q), radians or metres.
    pub min_clearance: f64,
    /// The joint where it occurs.
    pub joint: String,
    /// The sample where it occurs.
    pub sample: usize,
    /// Samples where the integrated configuration went beyond a limit and was clamped back
    /// onto it (0 when the stack of tasks kept every joint inside by itself).
    pub clamped_samples: usize,
    /// Largest distance beyond a limit before clamping, radians or metres (0 if never).
    pub max_excess: f64,
}

impl JointLimitReport {
    /// Whether the stack of tasks kept every joint within its limits at every sample, without
    /// clamping.
    pub fn respected(&self) -> bool {
        self.min_clearance >= 0.0 && self.clamped_samples == 0
    }
}

/// The whole-body motion, one entry per pattern sample (world frame, SI units).
#[derive(Debug, Clone)]
pub struct WholeBodyMotion {
    /// Configuration size of the model.
    pub nq: usize,
    /// Sample times, seconds.
    pub t: Vec<f64>,
    /// Configurations, row-major N×nq (MuJoCo qpos order).
    pub q: Vec<f64>,
    /// Achieved `left_foot` site pose: position (m) + quaternion (w, x, y, z).
    pub left_foot: Vec<[f64; 7]>,
    /// Achieved `right_foot` site pose: position (m) + quaternion (w, x, y, z).
    pub right_foot: Vec<[f64; 7]>,
    /// Achieved CoM (root-body subtree), metres.
    pub com: Vec<[f64; 3]>,
    /// Larger of the two feet's position errors per sample, metres.
    pub foot_position_error: Vec<f64>,
    /// Larger of the two feet's rotation errors per sample, radians.
    pub foot_rotation_error: Vec<f64>,
    /// CoM error per sample (tracked coordinates), metres.
    pub com_error: Vec<f64>,
    /// Every sample and task where a level-1 error exceeded its tolerance.
    pub violations: Vec<TrackingViolation>,
    /// Joint-limit clearance over the motion.
    pub joint_limits: JointLimitReport,
    /// Largest joint speed the stack asked for (before the speed limit), rad/s.
    pub max_joint_speed: f64,
    /// Samples where q̇ was scaled down to `max_joint_speed`.
    pub speed_limited_samples: usize,
    /// Newton steps spent reaching the initial stance.
    pub settle_iterations: usize,
}

impl WholeBodyMotion {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The configuration at sample `k` (length nq).
    pub fn configuration(&self, k: usize) -> &[f64] {
        &self.q[k * self.nq..(k + 1) * self.nq]
    }

    /// Largest foot position error over the motion, metres.
    pub fn max_foot_position_error(&self) -> f64 {
        self.foot_position_error.iter().fold(0.0, |m, &e| m.max(e))
    }

    /// Largest foot rotation error over the motion, radians.
    pub fn max_foot_rotation_error(&self) -> f64 {
        self.foot_rotation_error.iter().fold(0.0, |m, &e| m.max(e))
    }

    /// Largest CoM error over the motion, metres.
    pub fn max_com_error(&self) -> f64 {
        self.com_error.iter().fold(0.0, |m, &e| m.max(e))
    }
}

/// The yaw halfway between `a` and `b` along the shorter arc, radians.
pub fn mean_yaw(a: f64, b: f64) -> f64 {
    wrap_angle(a + 0.5 * wrap_angle(b - a))
}

/// Pattern-generator parameters matched to `model`: the cart-table height is the CoM height of
/// the `home` (half-sitting) keyframe and the sole is the model's, the rest the defaults.
pub fn pattern_params_for(model: &Model) -> Result<PatternParams, WalkError> {
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, model.keyframe("home")?.as_slice())?;
    let mut params = PatternParams::default();
    params.preview.com_height = com(model, &data).z;
    if let Some([length, width]) = model.sole {
        params.sole = SoleRectangle { length, width };
    }
    Ok(params)
}

fn foot_target(state: &FootState) -> Isometry3<f64> {
    let [w, x, y, z] = state.quaternion;
    Isometry3::from_parts(
        Translation3::from(Vector3::from(state.position)),
        UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)),
    )
}

fn pose7(pose: &Isometry3<f64>) -> [f64; 7] {
    let p = pose.translation.vector;
    let r = pose.rotation;
    [p.x, p.y, p.z, r.w, r.i, r.j, r.k]
}

/// The level-1 targets of one sample.
struct Targets {
    left: Isometry3<f64>,
    right: Isometry3<f64>,
    com: Vector3<f64>,
    attitude: UnitQuaternion<f64>,
}

impl Targets {
    fn at(pattern: &Pattern, k: usize) -> Targets {
        let (l, r) = (&pattern.left_foot[k], &pattern.right_foot[k]);
        Targets {
            left: foot_target(l),
            right: foot_target(r),
            com: Vector3::from(pattern.com[k]),
            attitude: UnitQuaternion::from_axis_angle(&Vector3::z_axis(), mean_yaw(l.yaw, r.yaw)),
        }
    }
}

/// The achieved level-1 errors at the kinematics in `data`.
struct Errors {
    /// (position, rotation) of the left and right foot.
    feet: [(f64, f64); 2],
    com: f64,
}

struct Tracker {
    left: usize,
    right: usize,
    planar: bool,
    stack: Stack,
}

/// `target` moved towards `from` so that it is at most `step` away.
fn towards(from: &Vector3<f64>, target: &Vector3<f64>, step: f64) -> Vector3<f64> {
    let d = target - from;
    let n = d.norm();
    if n > step {
        from + d * (step / n)
    } else {
        *target
    }
}

impl Tracker {
    /// Sets the stack's targets from `targets`, each at most `max_target_step` /
    /// `max_target_turn` from the current kinematics in `data`.
    fn set_targets(
        &mut self,
        model: &Model,
        data: &Data,
        targets: &Targets,
        params: &TrackingParams,
    ) {
        for (index, site, target) in [(0, self.left, targets.left), (1, self.right, targets.right)]
        {
            let pose = data.site_pose(site);
            let turn = target.rotation * pose.rotation.inverse();
            let angle = turn.angle();
            let turn = if angle > params.max_target_turn {
                UnitQuaternion::from_scaled_axis(
                    turn.scaled_axis() * (params.max_target_turn / angle),
                )
            } else {
                turn
            };
            let bounded = Isometry3::from_parts(
                Translation3::from(towards(
                    &pose.translation.vector,
                    &target.translation.vector,
                    params.max_target_step,
                )),
                turn * pose.rotation,
            );
            if let Some(task) = self.stack.task_mut::<FramePoseTask>(0, index) {
                task.target = bounded;
            }
        }
        let c = com(model, data);
        let mut wanted = targets.com;
        if self.planar {
            wanted.z = c.z;
        }
        if let Some(task) = self.stack.task_mut::<ComTask>(0, 2) {
            task.target = towards(&c, &wanted, params.max_target_step);
        }
        for index in 0..2 {
            if let Some(task) = self.stack.task_mut::<FramePoseTask>(2, index) {
                task.target.rotation = targets.attitude;
            }
        }
    }

    fn errors(&self, model: &Model, data: &Data, targets: &Targets) -> Errors {
        let foot = |site: usize, target: &Isometry3<f64>| {
            let pose = data.site_pose(site);
            let dp = (pose.translation.vector - target.translation.vector).norm();
            let dr = (pose.rotation * target.rotation.inverse()).angle();
            (dp, dr)
        };
        let dc = com(model, data) - targets.com;
        Errors {
            feet: [
                foot(self.left, &targets.left),
                foot(self.right, &targets.right),
            ],
            com: if self.planar {
                dc.xy().norm()
            } else {
                dc.norm()
            },
        }
    }
}

/// The home pose moved rigidly (translation + turn about z) so that the midpoint and mean yaw
/// of its feet match the pattern's first sample.
fn placed_home(
    model: &Model,
    data: &mut Data,
    pattern: &Pattern,
    left: usize,
    right: usize,
) -> Result<DVector<f64>, WalkError> {
    let mut q = model.keyframe("home")?.clone();
    forward_kinematics(model, data, q.as_slice())?;
    let (hl, hr) = (data.site_pose(left), data.site_pose(right));
    let yaw_of = |pose: &Isometry3<f64>| {
        let x = pose.rotation * Vector3::x();
        x.y.atan2(x.x)
    };
    let home_mid = 0.5 * (hl.translation.vector + hr.translation.vector);
    let home_yaw = mean_yaw(yaw_of(hl), yaw_of(hr));
    let (l, r) = (&pattern.left_foot[0], &pattern.right_foot[0]);
    let mid = 0.5 * (Vector3::from(l.position) + Vector3::from(r.position));
    let turn = UnitQuaternion::from_axis_angle(
        &Vector3::z_axis(),
        wrap_angle(mean_yaw(l.yaw, r.yaw) - home_yaw),
    );
    let root = model
        .joints
        .iter()
        .find(|j| j.kind == JointKind::Free)
        .map(|j| j.qpos_adr);
    if let Some(a) = root {
        let position = Vector3::new(q[a], q[a + 1], q[a + 2]);
        let moved = mid + turn * (position - home_mid);
        let attitude = turn
            * UnitQuaternion::from_quaternion(Quaternion::new(
                q[a + 3],
                q[a + 4],
                q[a + 5],
                q[a + 6],
            ));
        q.rows_mut(a, 7).copy_from_slice(&[
            moved.x, moved.y, moved.z, attitude.w, attitude.i, attitude.j, attitude.k,
        ]);
    }
    Ok(q)
}

/// Scales `qdot` down so that no entry exceeds `limit` in magnitude; returns the largest entry
/// before scaling.
fn limit_speed(qdot: &mut DVector<f64>, limit: f64) -> f64 {
    let fastest = qdot.amax();
    if fastest > limit {
        *qdot *= limit / fastest;
    }
    fastest
}

/// Clamps every limited joint of `q` onto its range; returns the largest distance a joint was
/// beyond its range (0 when none was).
fn clamp_to_limits(model: &Model, q: &mut DVector<f64>) -> f64 {
    let mut excess = 0.0_f64;
    for j in model.joints.iter().filter(|j| j.kind != JointKind::Free) {
        if let Some([lo, hi]) = j.range {
            let x = q[j.qpos_adr];
            excess = excess.max(lo - x).max(x - hi);
            q[j.qpos_adr] = x.clamp(lo, hi);
        }
    }
    excess
}

fn clearance(model: &Model, q: &[f64]) -> Option<(f64, usize)> {
    model
        .joints
        .iter()
        .enumerate()
        .filter(|(_, j)| j.kind != JointKind::Free)
        .filter_map(|(i, j)| {
            j.range
                .map(|[lo, hi]| ((q[j.qpos_adr] - lo).min(hi - q[j.qpos_adr]), i))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
}

/// Tracks `pattern` with `model` (which needs `left_foot`/`right_foot` sites, a `chest` body and a `home`
/// keyframe): settles onto the first sample, then takes one stack-of-tasks step per sample
/// period towards each next sample. Every level-1 miss beyond the tolerances of `params` is
/// listed in the result; it is not an error.
pub fn track(
    model: &Model,
    pattern: &Pattern,
    params: &TrackingParams,
) -> Result<WholeBodyMotion, WalkError> {
    params.validate()?;
    if pattern.is_empty() {
        return Err(WalkError::EmptyPattern);
    }
    let period = pattern.sample_period;
    let left = model.site_id("left_foot")?;
    let right = model.site_id("right_foot")?;
    let home = model.keyframe("home")?.clone();
    let mut data = Data::new(model);
    let mut q = placed_home(model, &mut data, pattern, left, right)?;

    let first = Targets::at(pattern, 0);
    let feet: Vec<Box<dyn Task>> = vec![
        Box::new(FramePoseTask::new(
            model,
            "left foot",
            Frame::Site(left),
            first.left,
        )),
        Box::new(FramePoseTask::new(
            model,
            "right foot",
            Frame::Site(right),
            first.right,
        )),
        Box::new(ComTask::new(model, first.com, params.planar_com)),
    ];
    let upright = |name: &str, body: usize| -> Box<dyn Task> {
        Box::new(FramePoseTask::with_components(
            model,
            name,
            Frame::Body(body),
            Isometry3::from_parts(Translation3::identity(), first.attitude),
            PoseComponents::orientation(),
        ))
    };
    let attitude = vec![
        upright("pelvis attitude", model.root_body),
        upright("chest attitude", model.body_id("chest")?),
    ];
    let posture: Vec<Box<dyn Task>> = vec![Box::new(PostureTask::new(model, home))];
    let levels = vec![
        Level::new(feet, 1.0 / period, params.damping),
        Level::new(
            vec![Box::new(JointLimitTask::new(
                model,
                params.joint_limit_margin,
            ))],
            params.joint_limit_gain,
            1e-3,
        ),
        Level::new(attitude, params.attitude_gain, 1e-2),
        Level::new(posture, params.posture_gain, 1e-2),
    ];
    let mut tracker = Tracker {
        left,
        right,
        planar: params.planar_com,
        stack: Stack::new(model, levels)?,
    };
    let mut qdot = DVector::zeros(model.nv);
    let mut next = DVector::zeros(model.nq);

    let within = |e: &Errors, scale: f64| {
        e.feet.iter().all(|&(p, r)| {
            p <= scale * params.position_tolerance && r <= scale * params.rotation_tolerance
        }) && e.com <= scale * params.com_tolerance
    };
    let mut settle = 0;
    loop {
        forward_kinematics(model, &mut data, q.as_slice())?;
        let errors = tracker.errors(model, &data, &first);
        if within(&errors, 0.01) {
            break;
        }
        if settle == params.settle_iterations {
            return Err(WalkError::InitialStance {
                iterations: settle,
                position: errors.feet[0].0.max(errors.feet[1].0),
                rotation: errors.feet[0].1.max(errors.feet[1].1),
                com: errors.com,
            });
        }
        tracker.set_targets(model, &data, &first, params);
        tracker.stack.solve(model, &data, &mut qdot)?;
        limit_speed(&mut qdot, params.max_joint_speed);
        integrate(
            model,
            q.as_slice(),
            qdot.as_slice(),
            period,
            next.as_mut_slice(),
        )?;
        std::mem::swap(&mut q, &mut next);
        clamp_to_limits(model, &mut q);
        settle += 1;
    }

    let n = pattern.len();
    let mut motion = WholeBodyMotion {
        nq: model.nq,
        t: pattern.t.clone(),
        q: Vec::with_capacity(n * model.nq),
        left_foot: Vec::with_capacity(n),
        right_foot: Vec::with_capacity(n),
        com: Vec::with_capacity(n),
        foot_position_error: Vec::with_capacity(n),
        foot_rotation_error: Vec::with_capacity(n),
        com_error: Vec::with_capacity(n),
        violations: Vec::new(),
        joint_limits: JointLimitReport {
            min_clearance: f64::INFINITY,
            joint: String::new(),
            sample: 0,
            clamped_samples: 0,
            max_excess: 0.0,
        },
        max_joint_speed: 0.0,
        speed_limited_samples: 0,
        settle_iterations: settle,
    };
    for k in 0..n {
        let targets = Targets::at(pattern, k);
        if k > 0 {
            tracker.set_targets(model, &data, &targets, params);
            tracker.stack.solve(model, &data, &mut qdot)?;
            let speed = limit_speed(&mut qdot, params.max_joint_speed);
            motion.max_joint_speed = motion.max_joint_speed.max(speed);
            if speed > params.max_joint_speed {
                motion.speed_limited_samples += 1;
            }
            integrate(
                model,
                q.as_slice(),
                qdot.as_slice(),
                period,
                next.as_mut_slice(),
            )?;
            std::mem::swap(&mut q, &mut next);
            let excess = clamp_to_limits(model, &mut q);
            if excess > 0.0 {
                motion.joint_limits.clamped_samples += 1;
                motion.joint_limits.max_excess = motion.joint_limits.max_excess.max(excess);
            }
            if q.iter().any(|x| !x.is_finite()) {
                return Err(WalkError::NonFinite {
                    sample: k,
                    time: pattern.t[k],
                });
            }
            forward_kinematics(model, &mut data, q.as_slice())?;
        }
        let errors = tracker.errors(model, &data, &targets);
        for (task, (p, r)) in ["left foot", "right foot"].into_iter().zip(errors.feet) {
            if p > params.position_tolerance || r > params.rotation_tolerance {
                motion.violations.push(TrackingViolation {
                    sample: k,
                    time: pattern.t[k],
                    task,
                    position: p,
                    rotation: r,
                });
            }
        }
        if errors.com > params.com_tolerance {
            motion.violations.push(TrackingViolation {
                sample: k,
                time: pattern.t[k],
                task: "com",
                position: errors.com,
                rotation: 0.0,
            });
        }
        if let Some((c, joint)) = clearance(model, q.as_slice())
            && c < motion.joint_limits.min_clearance
        {
            motion.joint_limits.min_clearance = c;
            motion.joint_limits.joint = model.joints[joint].name.clone();
            motion.joint_limits.sample = k;
        }
        motion.q.extend_from_slice(q.as_slice());
        motion.left_foot.push(pose7(data.site_pose(left)));
        motion.right_foot.push(pose7(data.site_pose(right)));
        motion.com.push(com(model, &data).into());
        motion
            .foot_position_error
            .push(errors.feet[0].0.max(errors.feet[1].0));
        motion
            .foot_rotation_error
            .push(errors.feet[0].1.max(errors.feet[1].1));
        motion.com_error.push(errors.com);
    }
    Ok(motion)
}
