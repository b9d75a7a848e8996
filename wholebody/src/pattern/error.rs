//! The pattern generator's error type: every message names the input (footprint index, parameter
//! name) and the reason.

use thiserror::Error;

/// What can go wrong while turning footprints into a walking pattern.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PatternError {
    /// A walk cannot be continued onto the footprints given (`PatternGenerator::regenerate`).
    #[error("pattern regeneration: {reason}")]
    Regenerate {
        /// Why, with the counts or the footprint.
        reason: String,
    },
    /// A generator parameter is out of its domain (e.g. a negative step period).
    #[error("pattern parameter `{name}` = {value}: {reason}")]
    Parameter {
        /// Name of the parameter, as spelled in the Rust struct (`step_period`, `com_height`, ...).
        name: &'static str,
        /// The offending value.
        value: f64,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// The footprint list is shorter than the initial stance (two footprints) and one step.
    #[error(
        "footprint list has {count} footprint(s): at least 3 are needed (the initial stance and \
         one step)"
    )]
    TooFewFootprints {
        /// Number of footprints given.
        count: usize,
    },
    /// A footprint has a NaN or infinite coordinate.
    #[error("footprint {index}: field `{field}` is not finite ({value})")]
    NonFinite {
        /// Index of the footprint in the list (0-based).
        index: usize,
        /// `x`, `y` or `theta`.
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// Two consecutive footprints belong to the same foot.
    #[error(
        "footprint {index}: feet do not alternate (footprint {previous} is also the {foot} foot)"
    )]
    NotAlternating {
        /// Index of the footprint in the list (0-based).
        index: usize,
        /// Index of the previous footprint.
        previous: usize,
        /// `left` or `right`.
        foot: &'static str,
    },
    /// A footprint's sole rectangle intersects the previous (stance) footprint's.
    #[error(
        "footprint {index}: the {foot} sole overlaps the sole of footprint {previous} \
         (penetration {depth:.4} m)"
    )]
    Overlapping {
        /// Index of the footprint in the list (0-based).
        index: usize,
        /// Index of the previous footprint.
        previous: usize,
        /// `left` or `right`.
        foot: &'static str,
        /// Minimum translation that separates the two rectangles, metres.
        depth: f64,
    },
    /// A footprint is out of the legs' reach from the stance foot.
    #[error(
        "footprint {index}: step beyond reach from footprint {previous}: {quantity} = {value:.4} \
         exceeds the limit {limit:.4}"
    )]
    BeyondReach {
        /// Index of the footprint in the list (0-based).
        index: usize,
        /// Index of the stance footprint it is measured from.
        previous: usize,
        /// `step length` (m, along the stance foot's x), `step width` (m, along its y),
        /// `turn` (rad) or `crossing` (m the foot is on the wrong side of the stance foot).
        quantity: &'static str,
        /// The measured value (absolute, in m or rad).
        value: f64,
        /// The configured limit.
        limit: f64,
    },
    /// The discrete algebraic Riccati equation did not converge to a stabilising solution.
    #[error("Riccati equation: {reason} after {iterations} iterations (residual {residual:e})")]
    Riccati {
        /// What failed (no convergence, unstable closed loop).
        reason: &'static str,
        /// Iterations performed.
        iterations: usize,
        /// Relative DARE residual of the last iterate.
        residual: f64,
    },
    /// A footprint JSON document could not be read.
    #[error("footprint JSON: {0}")]
    Json(String),
}
