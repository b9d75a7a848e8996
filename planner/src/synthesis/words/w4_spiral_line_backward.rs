//! W4, `S- L` backward: W3 computed from G to P and driven in reverse. G's forward lead-in
//! sweeps t_G (ψ decreasing) with t_G + k_b ln(sin(b − t_G)/sin b) = ψ − k_b ln r (needs
//! r ≥ 1); valid iff the tangent point is above P (r_TG ≥ 1). Costs Q × W3's length.

use super::{Constants, Polar, SLACK, Shape};
use crate::synthesis::tangent::solve_aligned;

/// The W4 candidate, if P is reachable from G forward this way.
pub(crate) fn candidate(c: &Constants, g: Polar) -> Option<Shape> {
    let rhs = g.psi - c.kb * g.r.ln();
    if rhs > 0.0 {
        return None;
    }
    let lead = solve_aligned(c.b, c.kb, rhs);
    let (t_g, r_tg) = (lead.t, g.r * lead.ratio);
    if r_tg < 1.0 - SLACK {
        return None;
    }
    Some(Shape {
        cost: c.q * (g.r * t_g.sin() / c.sb + (r_tg - 1.0).max(0.0) / c.cb),
        t: Polar::START,
        x: Polar::START,
        tg: Polar {
            r: r_tg,
            psi: g.psi - t_g,
        },
    })
}
