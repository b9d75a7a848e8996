//! Angle wrapping.

use std::f64::consts::{PI, TAU};

/// `angle` wrapped to (−π, π], radians: the shortest signed turn equivalent to it.
pub fn wrap_angle(angle: f64) -> f64 {
    let a = angle.rem_euclid(TAU);
    if a > PI { a - TAU } else { a }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn range_is_minus_pi_exclusive_to_pi_inclusive() {
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
        assert_eq!(wrap_angle(3.0 * PI), PI);
        assert_eq!(wrap_angle(0.0), 0.0);
        for k in -2000..=2000 {
            let a = f64::from(k) * 0.0137;
            let w = wrap_angle(a);
            assert!(-PI < w && w <= PI, "{a} → {w}");
            let turns = (a - w) / TAU;
            assert!((turns - turns.round()).abs() < 1e-9, "{a} → {w}");
        }
    }

    #[test]
    fn small_angles_are_unchanged() {
        for a in [-3.0, -1e-12, 1e-12, 0.5, 3.1] {
            assert!((wrap_angle(a) - a).abs() < 1e-15);
        }
    }

    #[test]
    fn non_finite_stays_non_finite() {
        assert!(wrap_angle(f64::NAN).is_nan());
        assert!(wrap_angle(f64::INFINITY).is_nan());
    }
}
