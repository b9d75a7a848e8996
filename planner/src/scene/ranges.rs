//! The range of every number a scene file holds, as told to the user in its errors and in
//! `docs/scene-format.md`.
//!
//! The limits are wide enough for any humanoid scene and narrow enough that the planner's
//! memory and time stay bounded and that no stage overflows:
//! - coordinates lie within ±[`MAX_COORDINATE`] metres. The free spaces lie inside the bounds,
//!   and the segment Voronoi diagram snaps them to [`crate::roadmap::voronoi::SCALE`] = 10⁵
//!   integer units per metre, as 32-bit signed integers for Boost.Polygon: ±10⁴ m is ±10⁹
//!   units, half of the ±2³¹ ≈ ±2.1·10⁹ the library takes. geo's boolean operations
//!   (i_overlay) take coordinates up to 2⁵⁰⁰ and scale each operation's bounding box to
//!   32-bit integers, so at 10⁴ m they still resolve about 10 µm;
//! - lengths and heights stay within what a humanoid and its camera see;
//! - the planner's weights stay within three orders of magnitude of their defaults, the
//!   shortcut attempts within [`MAX_SHORTCUT_ITERATIONS`].

use std::fmt;

/// Largest absolute coordinate, metres (bounds, landmark x and y, obstacle vertices, query
/// positions): vigil-geom's, the range the footprint reader takes too.
pub const MAX_COORDINATE: f64 = vigil_geom::MAX_COORDINATE;

/// Largest number of random shortcut attempts.
pub const MAX_SHORTCUT_ITERATIONS: u32 = 1_000_000;

/// The unit a range is written in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unit {
    /// Metres: written after the interval, `[0.05, 2] m`.
    Metre,
    /// Degrees: written after each end, `[-360°, 360°]`, and after the value.
    Degree,
    /// A plain number.
    None,
}

/// A closed interval of allowed values, or one open at its lower end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    pub min: f64,
    pub max: f64,
    /// Whether `min` itself is excluded: (min, max] rather than [min, max].
    pub min_excluded: bool,
    pub unit: Unit,
}

impl Range {
    const fn closed(min: f64, max: f64, unit: Unit) -> Range {
        Range {
            min,
            max,
            min_excluded: false,
            unit,
        }
    }

    const fn open_below(min: f64, max: f64, unit: Unit) -> Range {
        Range {
            min,
            max,
            min_excluded: true,
            unit,
        }
    }

    /// Whether `v` lies in the range (never for NaN).
    pub fn contains(&self, v: f64) -> bool {
        let above = if self.min_excluded {
            v > self.min
        } else {
            v >= self.min
        };
        above && v <= self.max
    }

    /// Why `v` is refused: `must lie in [0.05, 2] m, got 1e-9`.
    pub fn reason(&self, v: f64) -> String {
        let deg = if self.unit == Unit::Degree { "°" } else { "" };
        format!("must lie in {self}, got {}{deg}", number(v))
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let open = if self.min_excluded { '(' } else { '[' };
        let (lo, hi) = (number(self.min), number(self.max));
        match self.unit {
            Unit::Metre => write!(f, "{open}{lo}, {hi}] m"),
            Unit::Degree => write!(f, "{open}{lo}°, {hi}°]"),
            Unit::None => write!(f, "{open}{lo}, {hi}]"),
        }
    }
}

/// `v` as a user wrote it, short: plain decimals between 10⁻⁴ and 10¹⁵ in magnitude (and for
/// zero), scientific notation (`1e-9`, `-1e308`) elsewhere.
pub fn number(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || !a.is_finite() || (1e-4..1e15).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Each coordinate of the bounds, landmarks, obstacle vertices and query positions.
pub const COORDINATE: Range = Range::closed(-MAX_COORDINATE, MAX_COORDINATE, Unit::Metre);
/// A landmark's height (z of its centre) and an obstacle's height, metres.
pub const HEIGHT: Range = Range::open_below(0.0, 100.0, Unit::Metre);
/// The robot's radius, metres: from a small toy to far more than any humanoid.
pub const RADIUS: Range = Range::closed(0.01, 10.0, Unit::Metre);
/// The sensor's largest range r_max, metres.
pub const RANGE_MAX: Range = Range::open_below(0.0, MAX_COORDINATE, Unit::Metre);
/// Step length and step width, metres: 5 cm keeps the footprints of a walk across the bounds
/// countable, 2 m is beyond any humanoid's stride.
pub const STEP: Range = Range::closed(0.05, 2.0, Unit::Metre);
/// An AprilTag's black-border side, metres.
pub const TAG_SIZE: Range = Range::open_below(0.0, 10.0, Unit::Metre);
/// Headings: a landmark's `facing_deg` and the third element of a query pose. One turn either
/// way covers every heading; larger values lose precision once converted to radians.
pub const HEADING: Range = Range::closed(-360.0, 360.0, Unit::Degree);
/// The backward penalty Q.
pub const Q_BACKWARD: Range = Range::closed(1.0, 1000.0, Unit::None);
/// μ of the GVG edge weight.
pub const MU: Range = Range::open_below(0.0, 1000.0, Unit::None);
/// γ of the GVG edge weight.
pub const GAMMA: Range = Range::closed(0.0, 1000.0, Unit::None);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_written_as_intervals_with_their_units() {
        assert_eq!(STEP.to_string(), "[0.05, 2] m");
        assert_eq!(HEIGHT.to_string(), "(0, 100] m");
        assert_eq!(HEADING.to_string(), "[-360°, 360°]");
        assert_eq!(MU.to_string(), "(0, 1000]");
        assert_eq!(STEP.reason(1e-9), "must lie in [0.05, 2] m, got 1e-9");
        assert_eq!(HEADING.reason(400.0), "must lie in [-360°, 360°], got 400°");
        assert_eq!(
            COORDINATE.reason(-1e308),
            "must lie in [-10000, 10000] m, got -1e308"
        );
    }

    #[test]
    fn open_lower_ends_exclude_their_value_and_nan_lies_nowhere() {
        assert!(!HEIGHT.contains(0.0) && HEIGHT.contains(1e-9) && HEIGHT.contains(100.0));
        assert!(GAMMA.contains(0.0) && !GAMMA.contains(-0.1) && !GAMMA.contains(1000.5));
        assert!(!STEP.contains(f64::NAN) && !COORDINATE.contains(f64::INFINITY));
    }

    #[test]
    fn numbers_are_short() {
        assert_eq!(number(0.5), "0.5");
        assert_eq!(number(-0.0), "-0");
        assert_eq!(number(1e300), "1e300");
        assert_eq!(number(1e-300), "1e-300");
        assert_eq!(number(12345.0), "12345");
        assert_eq!(number(f64::NAN), "NaN");
    }
}
