//! Footprints along a planned path (paper §4.4): where the left and right soles stand, in the
//! order the whole body steps on them.
//!
//! The path is a sequence of [`Segment`]s in the world frame (spirals, lines, rotations in
//! place), each with the landmark (x, y) its spiral winds about. [`footprints`] cuts it into
//! *runs*: maximal stretches driven in one direction (forward or backward) with a continuous
//! heading, and rotations in place. The feet start side by side at the start pose (a
//! double-support pair), then on each run:
//! - **moving run**: alternate feet are set beside the path (±`step_width`/2 across the
//!   heading, aligned with it) at equally spaced arc positions, as few as keep every step —
//!   the offset of a footprint from the previous one, in the previous one's frame — within
//!   `step_length` and `max_turn`; backward runs give backward steps (feet still face the
//!   heading). The run ends with the trailing foot brought beside the leading one, so the robot
//!   stops in double support before a cusp (a reversal), a rotation in place or the goal;
//! - **rotation in place**: alternate feet turn about the robot's centre in equal steps of at
//!   most `max_turn`, ending side by side.
//!
//! The last two footprints are a double-support pair at the goal pose. Feet alternate
//! throughout (left first), as the whole body's pattern generator requires.
//!
//! Frames and units: world frame, metres, radians; a footprint is its sole centre and the
//! sole's heading (its x axis points forward).

mod place;
mod runs;

use crate::scene::ReducedRobot;
use crate::synthesis::Segment;

/// Feet, footprints and the sole are vigil-geom's.
pub use vigil_geom::{Foot, Footprint, Sole};

/// What the footprints are made from: the robot's stepping limits (metres, radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stepping {
    /// Largest forward (or backward) offset of a footprint from the previous one, in the
    /// previous one's frame, metres.
    pub step_length: f64,
    /// Distance between the two sole centres across the heading, metres.
    pub step_width: f64,
    /// Largest heading change from one footprint to the next, radians.
    pub max_turn: f64,
}

/// Default [`Stepping::max_turn`]: 0.3 rad (17°), at which an HRP-2-scale pair of soles
/// (0.24 m × 0.14 m, 0.19 m apart) turning in place stays 13 mm apart.
pub const DEFAULT_MAX_TURN: f64 = 0.3;

impl Stepping {
    /// The robot's `step_length` and `step_width`, with [`DEFAULT_MAX_TURN`].
    pub fn from_robot(robot: &ReducedRobot) -> Stepping {
        Stepping {
            step_length: robot.step_length,
            step_width: robot.step_width,
            max_turn: DEFAULT_MAX_TURN,
        }
    }
}

/// Most footprints a path may have: a walk of 5 km at the smallest step length of a scene
/// (`scene::ranges::STEP`, 5 cm). A longer path is refused ([`FootprintError::TooMany`])
/// rather than allocated.
pub const MAX_FOOTPRINTS: usize = 100_000;

/// Why footprints could not be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FootprintError {
    /// A stepping parameter is not a positive finite number.
    #[error("stepping parameter `{field}` is {value}, expected a positive finite number")]
    BadStepping { field: &'static str, value: f64 },
    /// A segment does not start where the previous one ended.
    #[error("segment {index} starts {gap:.3e} m / {turn:.3e} rad away from the end of segment {previous}", previous = index - 1)]
    Discontinuous { index: usize, gap: f64, turn: f64 },
    /// A segment holds a non-finite number.
    #[error("segment {index} holds a non-finite pose or length")]
    NotFinite { index: usize },
    /// The path needs more than [`MAX_FOOTPRINTS`] footprints.
    #[error(
        "the path needs more than {MAX_FOOTPRINTS} footprints ({length:.1} m at a step length of {step_length} m)"
    )]
    TooMany { length: f64, step_length: f64 },
}

/// The footprints of the path `pieces` (each segment with the landmark (x, y) its spiral winds
/// about, world frame), for the stepping limits `stepping`; see the module documentation. An
/// empty path gives the double-support pair at `start`.
pub fn footprints(
    start: crate::synthesis::Pose,
    pieces: &[(Segment, [f64; 2])],
    stepping: &Stepping,
) -> Result<Vec<Footprint>, FootprintError> {
    for (field, value) in [
        ("step_length", stepping.step_length),
        ("step_width", stepping.step_width),
        ("max_turn", stepping.max_turn),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(FootprintError::BadStepping { field, value });
        }
    }
    let runs = runs::split(start, pieces)?;
    let mut out = place::pair(start, stepping.step_width).to_vec();
    for run in &runs {
        if !place::run(run, stepping, MAX_FOOTPRINTS, &mut out) {
            return Err(FootprintError::TooMany {
                length: runs.iter().map(runs::Run::length).sum(),
                step_length: stepping.step_length,
            });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests;
