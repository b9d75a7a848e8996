//! W10, `S+ R L` (large Q, σ_G ≥ 1): P's S+ spiral down to the apex X, then a straight
//! backward line to G leaving X at the refraction bearing −φ_h (cos γ = 1/Q between the
//! line and the spiral's tangent). Seen from G, the line sweeps δ and ends at
//! r_X = r sin(φ_h − δ)/sin φ_h; X on P's spiral gives
//! δ − k_a ln(sin(φ_h − δ)/sin φ_h) = ψ + k_a ln r (monotone). Valid iff the right side is
//! non-negative and X is below P.

use super::{Constants, Polar, SLACK, Shape};
use crate::synthesis::tangent::solve_opposed;

/// The W10 candidate, if its construction closes.
pub(crate) fn candidate(c: &Constants, g: Polar) -> Option<Shape> {
    let refraction = c.refraction?;
    let rhs = g.psi + c.ka * g.r.ln();
    if rhs < 0.0 {
        return None;
    }
    let lead = solve_opposed(refraction.phi_h, c.ka, rhs);
    let (delta, r_x) = (lead.t, g.r * lead.ratio);
    if r_x > 1.0 + SLACK {
        return None;
    }
    let r_x = r_x.min(1.0);
    let x = Polar {
        r: r_x,
        psi: g.psi - delta,
    };
    Some(Shape {
        cost: (1.0 - r_x) / c.ca + c.q * g.r * delta.sin() / refraction.sin_phi_h,
        t: Polar::START,
        x,
        tg: x,
    })
}
