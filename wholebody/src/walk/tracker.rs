//! [`track`]: the whole-body motion that follows a walking pattern, with its tracking errors
//! and joint-limit clearance.

use super::WalkError;
use super::stepper::{Stepper, clearance, walking_keyframe};
use crate::kinematics::{com, forward_kinematics};
use crate::model::{Data, Model};
use crate::pattern::{Pattern, PatternParams, SoleRectangle, wrap_angle};
use nalgebra::Isometry3;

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
    pub(super) fn validate(&self) -> Result<(), WalkError> {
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
/// the walking keyframe ([`walking_keyframe`]: `walk`, else the `home` half-sitting one) and
/// the sole is the model's, the rest the defaults.
pub fn pattern_params_for(model: &Model) -> Result<PatternParams, WalkError> {
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, walking_keyframe(model)?.as_slice())?;
    let mut params = PatternParams::default();
    params.preview.com_height = com(model, &data).z;
    if let Some([length, width]) = model.sole {
        params.sole = SoleRectangle { length, width };
    }
    Ok(params)
}

fn pose7(pose: &Isometry3<f64>) -> [f64; 7] {
    let p = pose.translation.vector;
    let r = pose.rotation;
    [p.x, p.y, p.z, r.w, r.i, r.j, r.k]
}

/// Tracks `pattern` with `model` (which needs `left_foot`/`right_foot` sites, a `chest` body and a `home`
/// keyframe): settles onto the first sample, then takes one stack-of-tasks step per sample
/// period towards each next sample — a loop over [`Stepper`] without a gaze slot. Every level-1 miss beyond the tolerances of `params` is
/// listed in the result; it is not an error.
pub fn track(
    model: &Model,
    pattern: &Pattern,
    params: &TrackingParams,
) -> Result<WholeBodyMotion, WalkError> {
    let mut stepper = Stepper::new(model.clone(), pattern.clone(), *params, None)?;
    let (left, right) = stepper.feet_sites();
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
        settle_iterations: stepper.settle_iterations(),
    };
    for k in 0..n {
        let tick = if k > 0 {
            let tick = stepper.step()?.clone();
            motion.max_joint_speed = motion.max_joint_speed.max(tick.speed);
            if tick.speed_limited {
                motion.speed_limited_samples += 1;
            }
            if tick.clamp_excess > 0.0 {
                motion.joint_limits.clamped_samples += 1;
                motion.joint_limits.max_excess =
                    motion.joint_limits.max_excess.max(tick.clamp_excess);
            }
            tick
        } else {
            stepper.tick().clone()
        };
        let errors = tick.errors;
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
        let q = stepper.q();
        if let Some((c, joint)) = clearance(model, q.as_slice())
            && c < motion.joint_limits.min_clearance
        {
            motion.joint_limits.min_clearance = c;
            motion.joint_limits.joint = model.joints[joint].name.clone();
            motion.joint_limits.sample = k;
        }
        motion.q.extend_from_slice(q.as_slice());
        let data = stepper.data();
        motion.left_foot.push(pose7(data.site_pose(left)));
        motion.right_foot.push(pose7(data.site_pose(right)));
        motion.com.push(stepper.com().into());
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
