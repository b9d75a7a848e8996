//! The poses along a segment, re-derived by integrating the unicycle ẋ = v cos θ,
//! ẏ = v sin θ, θ̇ = ω from the checker's own pose, not read from the planner.
//!
//! - line: θ constant, p(s) = p₀ + d·s·(cos θ, sin θ), d = ±1;
//! - spiral about L at constant bearing φ: with u = L − p, r = |u| and α its polar angle,
//!   α̇ = d·sin φ / r and ṙ = −d·cos φ per unit of arc, so r(s) = r₀ − d·s·cos φ,
//!   α(s) = α₀ − tan φ·ln(r(s)/r₀), θ = α − φ, p = L − r·(cos α, sin α);
//! - rotation: θ(u) = θ₀ + u·Δ, Δ the signed turn, position fixed.

/// A pose (x, y, θ): metres, radians.
pub type Pose3 = [f64; 3];

/// The motion of one segment, from the checker's current pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Motion {
    /// Straight, d = ±1.
    Line { start: Pose3, d: f64 },
    /// Constant-bearing spiral about `landmark`, bearing `phi`, d = ±1.
    Spiral {
        landmark: [f64; 2],
        r0: f64,
        alpha0: f64,
        phi: f64,
        d: f64,
    },
    /// Rotation in place by `turn` (radians, signed).
    Rotate { start: Pose3, turn: f64 },
}

impl Motion {
    /// A spiral through `start` about `landmark` (its bearing φ is the one at `start`).
    pub fn spiral(start: Pose3, landmark: [f64; 2], d: f64) -> Motion {
        let u = [landmark[0] - start[0], landmark[1] - start[1]];
        let alpha0 = u[1].atan2(u[0]);
        Motion::Spiral {
            landmark,
            r0: u[0].hypot(u[1]),
            alpha0,
            phi: super::geometry::wrap(alpha0 - start[2]),
            d,
        }
    }

    /// The pose after arc length `s` (metres; for rotations, the fraction `s` ∈ [0, 1] of the
    /// turn).
    pub fn at(&self, s: f64) -> Pose3 {
        match *self {
            Motion::Line { start, d } => [
                start[0] + d * s * start[2].cos(),
                start[1] + d * s * start[2].sin(),
                start[2],
            ],
            Motion::Spiral {
                landmark,
                r0,
                alpha0,
                phi,
                d,
            } => {
                let r = r0 - d * s * phi.cos();
                let alpha = alpha0 - phi.tan() * (r / r0).ln();
                [
                    landmark[0] - r * alpha.cos(),
                    landmark[1] - r * alpha.sin(),
                    alpha - phi,
                ]
            }
            Motion::Rotate { start, turn } => [start[0], start[1], start[2] + s * turn],
        }
    }
}
