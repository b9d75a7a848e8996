//! The cart-table model of Kajita et al. (2003), one horizontal axis: state (c, ċ, c̈) of the
//! CoM, jerk input, output the ZMP p = c − (z_c / g) c̈, discretised exactly at period T.

use nalgebra::{Matrix3, RowVector3, Vector3};

/// Discrete cart-table dynamics x⁺ = A x + B u, p = C x with x = (c, ċ, c̈) (m, m/s, m/s²) and
/// u the CoM jerk (m/s³) held constant over a period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CartTable {
    /// State transition over one period.
    pub a: Matrix3<f64>,
    /// Input (jerk) to state over one period.
    pub b: Vector3<f64>,
    /// State to ZMP: (1, 0, −z_c/g).
    pub c: RowVector3<f64>,
}

impl CartTable {
    /// The model for sampling period `period` (s), CoM height `com_height` above the ground (m)
    /// and gravity `gravity` (m/s²).
    pub fn new(period: f64, com_height: f64, gravity: f64) -> Self {
        let t = period;
        Self {
            a: Matrix3::new(1.0, t, 0.5 * t * t, 0.0, 1.0, t, 0.0, 0.0, 1.0),
            b: Vector3::new(t * t * t / 6.0, 0.5 * t * t, t),
            c: RowVector3::new(1.0, 0.0, -com_height / gravity),
        }
    }

    /// The state one period after `state` under constant jerk `jerk`.
    pub fn step(&self, state: &Vector3<f64>, jerk: f64) -> Vector3<f64> {
        self.a * state + self.b * jerk
    }

    /// The ZMP (m) of `state`.
    pub fn zmp(&self, state: &Vector3<f64>) -> f64 {
        (self.c * state)[0]
    }
}
