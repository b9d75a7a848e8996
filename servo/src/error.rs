//! [`ServoError`]: every way a feature set, a desired pose or a law option can be rejected.

use thiserror::Error;

/// An input the servo refuses, naming the feature (index in its set, or a name) and the field.
/// A step that returns an error leaves no velocity behind: the caller never sees a NaN.
#[derive(Debug, Error)]
pub enum ServoError {
    /// A feature is unusable: behind the camera, not finite, a depth ≤ 0.
    #[error("servo feature {feature}, field `{field}`: {reason}")]
    Feature {
        /// Which feature: e.g. `"current point 2"`, `"desired point 0"`.
        feature: String,
        /// The offending field, e.g. `"z"`, `"x"`, `"pose"`.
        field: &'static str,
        /// Why, with the value.
        reason: String,
    },
    /// Two lists that must match do not (current vs desired, points vs depths, capacity).
    #[error("servo {what}: {reason}")]
    Count {
        /// What was counted, e.g. `"features"`.
        what: &'static str,
        /// Both counts.
        reason: String,
    },
    /// An option of the control law is out of range (a gain ≤ 0, μ < 0, a non-finite time).
    #[error("servo law option `{option}`: {reason}")]
    Option {
        /// The option's name.
        option: &'static str,
        /// Why, with the value.
        reason: String,
    },
    /// The stack of tasks rejected what the servo fed it.
    #[error("servo → stack of tasks: {0}")]
    Stack(#[from] vigil_wholebody::sot::SotError),
    /// The whole-body walk rejected a command or failed a tick.
    #[error("servo → walk: {0}")]
    Walk(#[from] vigil_wholebody::walk::WalkError),
}
