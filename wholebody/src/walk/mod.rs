//! # Whole-body walking: a ZMP pattern tracked by the stack of tasks
//!
//! [`track`] drives the robot model along a [`Pattern`](crate::pattern::Pattern): every
//! sample period T (5 ms) it sets the targets of a four-level [`Stack`](crate::sot::Stack)
//! from the pattern's next sample, solves for q̇ and integrates q with
//! [`integrate`](crate::kinematics::integrate).
//!
//! | level | tasks | rate λ | damping k |
//! |---|---|---|---|
//! | 1 | `left_foot`, `right_foot` site poses (6-D each) + the 3-D CoM (2-D with `planar_com`) | 1/T | `damping` (1e-2) |
//! | 2 | joint limits (buffer zone `joint_limit_margin`) | 20 /s | 1e-3 |
//! | 3 | pelvis and chest attitudes: orientation-only body poses ([`PoseComponents::orientation`](crate::sot::PoseComponents::orientation)), upright, mean yaw of the feet | 20 /s | 1e-2 |
//! | 4 | posture ([`walking_keyframe`]: `walk`, else the `home` half-sitting keyframe; every hinge) | 1 /s | 1e-2 |
//!
//! Level 1's rate 1/T makes each step a (damped) Newton step towards the next sample's targets
//! (`q_{k+1} = q_k − J⁺ e`), so the tracking error is the linearisation residual of one step,
//! not a lag. Targets farther than `max_target_step` (10 mm) or `max_target_turn` (0.05 rad)
//! from the current pose are approached that far per sample, and q̇ is scaled down to
//! `max_joint_speed`, so that an unreachable target gives a bounded step, not a divergence;
//! a configuration beyond a joint limit is clamped onto it and counted. After each step the
//! achieved errors are measured and every sample where a level-1 error exceeds its tolerance
//! is listed in [`WholeBodyMotion::violations`] with its value.
//!
//! [`Stepper`] is the same walk one control tick at a time, with an optional [`GazeSlot`]
//! (centering and visual [`GazeTask`](crate::sot::GazeTask)s after level 1, fed from outside
//! each tick); [`track`] is a loop over it without a gaze slot.
//!
//! Frames and units: world frame (z up, ground at z = 0), metres, radians, seconds; `q` in the
//! model's (MuJoCo's) qpos order, poses as position + quaternion (w, x, y, z).

mod error;
mod estimator;
mod stabilizer;
mod stepper;
mod tracker;

pub use error::WalkError;
pub use estimator::{Estimate, Estimator, EstimatorParams, GRAVITY, Sensed};
pub use stabilizer::{Stabilizer, StabilizerParams, StabilizerState};
pub use stepper::{Correction, GazeSlot, Stepper, Tick, TickErrors, walking_keyframe};
pub use tracker::{
    JointLimitReport, TrackingParams, TrackingViolation, WholeBodyMotion, mean_yaw,
    pattern_params_for, track,
};
