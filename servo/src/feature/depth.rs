//! [`DepthChoice`]: which depth the current features' interaction matrix uses.

/// The depth Z put in the interaction matrix of the *current* features (the desired features
/// always use their own depth Z*).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum DepthChoice {
    /// Each point's depth from the landmark's current pose estimate (the default).
    #[default]
    Current,
    /// Each point's desired depth Z* (when the current depth is not trusted).
    Desired,
    /// One constant depth for every point, metres.
    Constant(f64),
    /// The mean of the current depths, for every point.
    Mean,
}
