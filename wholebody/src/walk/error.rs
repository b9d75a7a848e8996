//! The walk module's error type.

use crate::ModelError;
use crate::sot::SotError;
use thiserror::Error;

/// What can go wrong while tracking a walking pattern with the whole body.
#[derive(Debug, Error)]
pub enum WalkError {
    /// The model lacks something the walk needs (a site, the `home` keyframe).
    #[error("model: {0}")]
    Model(#[from] ModelError),
    /// The stack of tasks failed to build or solve.
    #[error("stack of tasks: {0}")]
    Sot(#[from] SotError),
    /// A tracking parameter is out of range.
    #[error("tracking parameter `{name}` = {value}: {reason}")]
    Parameter {
        /// The field of [`TrackingParams`](super::TrackingParams).
        name: &'static str,
        /// Its value.
        value: f64,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// The pattern has no samples.
    #[error("the pattern has no samples")]
    EmptyPattern,
    /// The robot could not be brought onto the pattern's initial stance.
    #[error(
        "initial stance not reached after {iterations} iterations: feet {position:.4} m / {rotation:.4} rad, CoM {com:.4} m from the targets"
    )]
    InitialStance {
        /// Iterations spent.
        iterations: usize,
        /// Largest foot position error, metres.
        position: f64,
        /// Largest foot rotation error, radians.
        rotation: f64,
        /// CoM error, metres.
        com: f64,
    },
    /// The integration produced a non-finite configuration.
    #[error("sample {sample} (t = {time:.3} s): the configuration became non-finite")]
    NonFinite {
        /// Sample index.
        sample: usize,
        /// Its time, seconds.
        time: f64,
    },
    /// [`Stepper::step`](super::Stepper::step) past the pattern's last sample.
    #[error("the pattern is done: all {samples} samples were stepped")]
    Finished {
        /// Samples of the pattern.
        samples: usize,
    },
    /// A gaze call on a stepper built without a gaze slot.
    #[error("the stepper has no gaze slot (build it with a GazeSlot)")]
    NoGazeSlot,
    /// Gaze features of the wrong shape.
    #[error("gaze task {task:?}: {reason}")]
    Gaze {
        /// `visual` or `centering`.
        task: String,
        /// What is wrong.
        reason: String,
    },
    /// Sensor readings of the wrong shape or not finite, or a bad estimator or stabiliser
    /// parameter.
    #[error("sensed: {0}")]
    Sensed(String),
    /// [`Stepper::replace_pattern`](super::Stepper::replace_pattern) with a pattern that does
    /// not continue the current one.
    #[error("replacing the pattern: {0}")]
    Replace(String),
}
