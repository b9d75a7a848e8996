//! The field-of-view limits as a cone of admissible motion directions.

/// The bearing limits φ− < 0 < φ+ (radians, counter-clockwise from the heading, `docs/synthesis.md` §1)
/// and the slopes they give in log-polar coordinates (ρ = ln r, ψ) about the landmark.
///
/// A forward step of depth d = −Δρ > 0 with the landmark at the constant bearing φ turns ψ by
/// d·tan φ, so forward motion reaches exactly the directions with
/// −d·tan|φ−| ≤ Δψ ≤ d·tan φ+; backward motion is the same cone, reversed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Cone {
    /// Lower bearing limit φ− (radians, in (−π/2, 0)).
    pub(crate) phi_minus: f64,
    /// Upper bearing limit φ+ (radians, in (0, π/2)).
    pub(crate) phi_plus: f64,
}

impl Cone {
    /// The cone of the bearing limits `fov_min` < 0 < `fov_max` (radians).
    ///
    /// # Panics
    /// If the limits are not −π/2 < `fov_min` < 0 < `fov_max` < π/2: the oracle is a test
    /// instrument and refuses to guess.
    pub(crate) fn new(fov_min: f64, fov_max: f64) -> Cone {
        let half_pi = std::f64::consts::FRAC_PI_2;
        assert!(
            -half_pi < fov_min && fov_min < 0.0 && 0.0 < fov_max && fov_max < half_pi,
            "oracle: fov must satisfy -pi/2 < fov_min < 0 < fov_max < pi/2, got ({fov_min}, {fov_max})"
        );
        Cone {
            phi_minus: fov_min,
            phi_plus: fov_max,
        }
    }

    /// tan φ+: the ψ gained per unit of depth along the forward S+ spiral.
    pub(crate) fn slope_plus(&self) -> f64 {
        self.phi_plus.tan()
    }

    /// tan|φ−|: the ψ lost per unit of depth along the forward S− spiral.
    pub(crate) fn slope_minus(&self) -> f64 {
        (-self.phi_minus).tan()
    }

    /// Whether the bearing `phi` (radians) is inside [φ−, φ+].
    pub(crate) fn admits(&self, phi: f64) -> bool {
        self.phi_minus <= phi && phi <= self.phi_plus
    }

    /// Log-polar (ρ, ψ) of the point with spiral coordinates a = ψ + ρ·tan φ+ and
    /// b = ψ − ρ·tan|φ−| (radians).
    pub(crate) fn log_polar(&self, a: f64, b: f64) -> (f64, f64) {
        let (kp, km) = (self.slope_plus(), self.slope_minus());
        ((a - b) / (kp + km), (km * a + kp * b) / (kp + km))
    }

    /// The same limits seen in the mirror y ↦ −y (φ ↦ −φ), which swaps S+ and S−.
    pub(crate) fn mirrored(&self) -> Cone {
        Cone {
            phi_minus: -self.phi_plus,
            phi_plus: -self.phi_minus,
        }
    }
}
