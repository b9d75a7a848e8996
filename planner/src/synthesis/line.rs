//! Straight lines (ω = 0), world frame. Along a forward line |φ| grows, along a backward one
//! it shrinks (φ̇ = (v/r) sin φ), so a forward line is feasible iff its end bearing is inside
//! the field of view and a backward one iff its start bearing is.

use super::Pose;

/// Pose after travelling arc length `s` (metres) from `start` in direction `dir` (+1
/// forward, −1 backward) along a straight line.
pub fn pose_at(start: Pose, dir: f64, s: f64) -> Pose {
    let (sin, cos) = start.theta.sin_cos();
    Pose {
        x: start.x + dir * s * cos,
        y: start.y + dir * s * sin,
        theta: start.theta,
    }
}
