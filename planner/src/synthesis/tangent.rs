//! Straight lead-ins tangent to a spiral (`docs/synthesis.md` §3). A forward line from a point at
//! radius ρ that sweeps the polar angle t and meets a spiral of bound φ tangentially does so
//! at radius ρ · sin(φ − t)/sin φ (law of sines in the triangle landmark–start–tangent point,
//! whose angle at the tangent point is π − φ), after a length ρ · sin t / sin φ. The two
//! monotone equations below place the tangent point so that a spiral through it closes a
//! word; t ∈ [0, φ).

use super::root::solve;

/// A solved lead-in: its sweep t and the radius ratio sin(φ − t)/sin φ of its tangent
/// point (kept separately: near t = φ it is not recoverable from t in floating point).
#[derive(Clone, Copy, Debug)]
pub(crate) struct LeadIn {
    pub t: f64,
    pub ratio: f64,
}

/// Both equations are solved for u = ln(sin(φ − t)/sin φ) ∈ (−∞, 0], in which they are well
/// conditioned, with t = φ − asin(sin φ · e^u).
fn lead_in(phi: f64, u: f64) -> LeadIn {
    let ratio = u.exp();
    LeadIn {
        t: phi - (phi.sin() * ratio).min(1.0).asin(),
        ratio,
    }
}

/// The lead-in with t − k ln(sin(φ − t)/sin φ) = `rhs` ≥ 0 (the line sweeps t and the
/// spiral from the tangent point sweeps the other way): in u, φ − asin(sin φ e^u) − k u = rhs,
/// decreasing with slope ≤ −k, bracketed by [−rhs/k, 0].
pub(crate) fn solve_opposed(phi: f64, k: f64, rhs: f64) -> LeadIn {
    if rhs <= 0.0 {
        return LeadIn { t: 0.0, ratio: 1.0 };
    }
    let s = phi.sin();
    let f = |u: f64| {
        let y = s * u.exp();
        let root = (1.0 - y * y).max(f64::MIN_POSITIVE).sqrt();
        (phi - y.min(1.0).asin() - k * u - rhs, -y / root - k)
    };
    let u0 = -rhs / (k + phi.tan());
    lead_in(phi, solve(f, -rhs / k, 0.0, u0, false))
}

/// The lead-in with t + k ln(sin(φ − t)/sin φ) = `rhs` ≤ 0 (the line and the spiral sweep
/// the same way): in u, φ − asin(sin φ e^u) + k u = rhs, increasing (its slope vanishes at
/// u = 0, where the line is tangent to the spiral through the start), bracketed by
/// [(rhs − φ)/k, 0]. Near t = 0 the left side is −t²/(2 sin φ cos φ), which gives the first
/// guess.
pub(crate) fn solve_aligned(phi: f64, k: f64, rhs: f64) -> LeadIn {
    if rhs >= 0.0 {
        return LeadIn { t: 0.0, ratio: 1.0 };
    }
    let s = phi.sin();
    let f = |u: f64| {
        let y = s * u.exp();
        let root = (1.0 - y * y).max(f64::MIN_POSITIVE).sqrt();
        (phi - y.min(1.0).asin() + k * u - rhs, k - y / root)
    };
    let t0 = (-2.0 * rhs * s * phi.cos()).sqrt().min(0.5 * phi);
    let u0 = ((phi - t0).sin() / s).ln();
    lead_in(phi, solve(f, (rhs - phi) / k, 0.0, u0, true))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn opposed_roots_solve_their_equation() {
        for (phi, k, rhs) in [
            (0.5, 0.58, 1e-12),
            (0.5, 0.58, 0.3),
            (1.2, 2.6, 40.0),
            (0.1, 0.1, 5.0),
        ] {
            let LeadIn { t, ratio } = solve_opposed(phi, k, rhs);
            let lhs = t - k * ratio.ln();
            assert!((0.0..=phi).contains(&t));
            assert!(
                (lhs - rhs).abs() <= 1e-12 * rhs.max(1.0),
                "{phi} {k} {rhs}: {lhs}"
            );
        }
    }

    #[test]
    fn aligned_roots_solve_their_equation() {
        for (phi, k, rhs) in [
            (0.5, 0.55, -1e-14),
            (0.5, 0.55, -0.3),
            (1.2, 2.6, -40.0),
            (0.1, 0.1, -5.0),
        ] {
            let LeadIn { t, ratio } = solve_aligned(phi, k, rhs);
            let lhs = t + k * ratio.ln();
            assert!((0.0..=phi).contains(&t));
            assert!(
                (lhs - rhs).abs() <= 1e-12 * rhs.abs().max(1.0),
                "{phi} {k} {rhs}: {lhs}"
            );
        }
    }
}
