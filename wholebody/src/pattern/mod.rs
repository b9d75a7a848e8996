//! # ZMP preview-control pattern generator (Kajita et al. 2003)
//!
//! Footprints (world frame, sole centres) are validated, scheduled into single- and
//! double-support phases, turned into a reference ZMP, and tracked by the preview controller of
//! the cart-table model; the result is the CoM trajectory (constant height), the cart-table ZMP
//! and the swing-foot trajectories, sampled every T = 5 ms.
//!
//! ```
//! use vigil_wholebody::pattern::{Foot, Footstep, PatternGenerator, PatternParams};
//!
//! let generator = PatternGenerator::new(PatternParams::default()).unwrap();
//! let steps = [
//!     Footstep::new(Foot::Left, 0.0, 0.095, 0.0),
//!     Footstep::new(Foot::Right, 0.0, -0.095, 0.0),
//!     Footstep::new(Foot::Left, 0.2, 0.095, 0.0),
//!     Footstep::new(Foot::Right, 0.2, -0.095, 0.0),
//! ];
//! let pattern = generator.generate(&steps).unwrap();
//! assert!(pattern.max_tracking_error() < 0.02);
//! let end = pattern.com[pattern.len() - 1];
//! assert!((end[0] - 0.2).abs() < 0.01 && end[1].abs() < 0.01);
//! ```

mod cart_table;
mod error;
mod footstep;
mod generator;
mod preview;
mod riccati;
mod smoothstep;
mod stepping;
mod support_polygon;
mod swing;
mod timing;
mod zmp_reference;

pub use cart_table::CartTable;
pub use error::PatternError;
pub use footstep::{
    Foot, Footstep, ReachLimits, SoleRectangle, footsteps_from_json, validate_footsteps, wrap_angle,
};
pub use generator::{Pattern, PatternGenerator, PatternParams, Support};
pub use preview::{AxisTrajectory, PreviewController, PreviewParams, TrackState};
pub use riccati::{DareSolution, dare_residual, solve_dare, spectral_radius};
pub use smoothstep::smoothstep;
pub use stepping::walk_footsteps;
pub use support_polygon::{signed_distance, support_polygon};
pub use swing::{FootState, Swing, yaw_quaternion};
pub use timing::{Phase, PhaseKind, Timing};
pub use zmp_reference::{ZmpTransfer, zmp_reference};
