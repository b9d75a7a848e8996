//! Straight lead-ins tangent to a spiral (PLANNER.md §3). A forward line from a point at
//! radius ρ that sweeps the polar angle t and meets a spiral of bound φ tangentially does so
//! at radius ρ · sin(φ − t)/sin φ (law of sines in the triangle landmark–start–tangent point,
//! whose angle at the tangent point is π − φ), after a length ρ · sin t / sin φ. The two
//! monotone equations below place the tangent point so that a spiral through it closes a
//! word; t ∈ [0, φ).

use super::root::solve;

/// The t ∈ [0, φ) with t − k ln(sin(φ − t)/sin φ) = `rhs` ≥ 0 (increasing and convex in t:
/// the lead-in line sweeps t and the spiral from the tangent point sweeps the other way).
pub(crate) fn solve_opposed(phi: f64, k: f64, rhs: f64) -> f64 {
    if rhs <= 0.0 {
        return 0.0;
    }
    let sin_phi = phi.sin();
    let f = |t: f64| {
        let (sin, cos) = (phi - t).sin_cos();
        (t - k * (sin / sin_phi).ln() - rhs, 1.0 + k * cos / sin)
    };
    let x0 = rhs / (1.0 + k / phi.tan());
    solve(f, 0.0, phi, x0, true)
}

/// The t ∈ [0, φ) with t + k ln(sin(φ − t)/sin φ) = `rhs` ≤ 0 (decreasing and concave in
/// t: the lead-in line and the spiral sweep the same way). Near t = 0 the left side is
/// −t²/(2 sin φ cos φ)·(1 + O(t)), which gives the first guess.
pub(crate) fn solve_aligned(phi: f64, k: f64, rhs: f64) -> f64 {
    if rhs >= 0.0 {
        return 0.0;
    }
    let sin_phi = phi.sin();
    let f = |t: f64| {
        let (sin, cos) = (phi - t).sin_cos();
        (t + k * (sin / sin_phi).ln() - rhs, 1.0 - k * cos / sin)
    };
    let x0 = (-2.0 * rhs * phi.sin() * phi.cos()).sqrt().min(0.5 * phi);
    solve(f, 0.0, phi, x0, false)
}
