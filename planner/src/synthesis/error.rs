//! Why a synthesis query was refused.

/// The error of [`crate::synthesis::shortest`] and of [`crate::synthesis::Fov::new`]: each
/// message names the query field at fault (`start`, `goal`, `landmark`, `fov`, `q`, `r_min`,
/// `r_max`) and the reason.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SynthesisError {
    /// A number of the query is NaN or infinite.
    #[error("{field}: {value} is not a finite number")]
    NotFinite {
        /// The query field, e.g. `start.theta`.
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The field-of-view bounds are not −90° < min < 0 < max < 90°.
    #[error(
        "fov: the bounds must satisfy -90° < min < 0 < max < 90°, got min = {min_deg:.4}°, max = {max_deg:.4}°"
    )]
    InvalidFov {
        /// The lower bound, degrees.
        min_deg: f64,
        /// The upper bound, degrees.
        max_deg: f64,
    },
    /// The backward penalty Q is below 1.
    #[error("q: the backward penalty must be at least 1, got {0}")]
    InvalidQ(f64),
    /// The sensor range limits are inconsistent (non-positive r_min, r_min ≥ r_max).
    #[error("{field}: {reason}")]
    InvalidRange {
        /// `r_min` or `r_max`.
        field: &'static str,
        /// What is wrong, in words.
        reason: String,
    },
    /// The start or the goal coincides with the landmark, where the bearing is undefined.
    #[error("{field}: the point coincides with the landmark, where its bearing is undefined")]
    AtLandmark {
        /// `start` or `goal`.
        field: &'static str,
    },
    /// The start or the goal lies outside the sensor's distance limits.
    #[error(
        "{field}: its distance {distance} m to the landmark is outside the sensor range [{r_min}, {r_max}] m"
    )]
    OutOfRange {
        /// `start` or `goal`.
        field: &'static str,
        /// Distance to the landmark, metres.
        distance: f64,
        /// Minimum range in force, metres.
        r_min: f64,
        /// Maximum range in force, metres (infinite when none was given).
        r_max: f64,
    },
    /// At the given heading the landmark is outside the field of view; a rotation in place
    /// cannot fix it without losing the landmark.
    #[error(
        "{field}: at this heading the landmark's bearing is {phi_deg:.4}°, outside the field of view [{min_deg:.4}°, {max_deg:.4}°]"
    )]
    HeadingOutsideFov {
        /// `start.theta` or `goal.theta`.
        field: &'static str,
        /// The bearing φ, degrees.
        phi_deg: f64,
        /// Lower FOV bound, degrees.
        min_deg: f64,
        /// Upper FOV bound, degrees.
        max_deg: f64,
    },
}
