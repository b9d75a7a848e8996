//! Logarithmic spirals about the landmark keeping the bearing φ constant (`docs/synthesis.md` §2),
//! world frame. With (r, ψ) the polar coordinates about the landmark, ṙ = −v cos φ and
//! dψ/d ln r = −tan φ in both directions, so after arc length s driven with direction d:
//! r(s) = r₀ − d s cos φ, ψ(s) = ψ₀ − tan φ · ln(r(s)/r₀), θ(s) = θ₀ + ψ(s) − ψ₀.
//! The length between radii r₀ and r₁ is |r₁ − r₀| / cos φ.

use super::{Pose, primitive::bearing};

/// Pose after travelling arc length `s` (metres) from `start` along the spiral about
/// `landmark` through it (its bearing φ is the start's), direction `dir` (+1 forward,
/// −1 backward).
pub fn pose_at(start: Pose, landmark: [f64; 2], dir: f64, s: f64) -> Pose {
    let phi = bearing(start, landmark);
    let (dx, dy) = (start.x - landmark[0], start.y - landmark[1]);
    let r0 = dx.hypot(dy);
    let psi0 = dy.atan2(dx);
    let r = r0 - dir * s * phi.cos();
    let dpsi = -phi.tan() * (r / r0).ln();
    let (sin, cos) = (psi0 + dpsi).sin_cos();
    Pose {
        x: landmark[0] + r * cos,
        y: landmark[1] + r * sin,
        theta: start.theta + dpsi,
    }
}

/// Arc length of a spiral at bearing `phi` between radii `r0` and `r1`.
pub fn length(phi: f64, r0: f64, r1: f64) -> f64 {
    (r1 - r0).abs() / phi.cos()
}
