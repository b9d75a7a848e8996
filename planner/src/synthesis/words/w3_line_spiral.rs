//! W3, `L S+` forward: a line from P tangent to the S+ spiral through G. The lead-in sweep t
//! solves t + k_a ln(sin(a − t)/sin a) = ψ + k_a ln r (needs G inside P's S+ spiral,
//! ψ ≤ k_a ln(1/r)); valid iff the tangent point is above G (r_T ≥ r).

use super::{Constants, Polar, SLACK, Shape};
use crate::synthesis::tangent::solve_aligned;

/// The W3 candidate, if G is forward-reachable this way.
pub(crate) fn candidate(c: &Constants, g: Polar) -> Option<Shape> {
    let rhs = g.psi + c.ka * g.r.ln();
    if rhs > 0.0 {
        return None;
    }
    let lead = solve_aligned(c.a, c.ka, rhs);
    let (t, r_t) = (lead.t, lead.ratio);
    if r_t < g.r * (1.0 - SLACK) {
        return None;
    }
    Some(Shape {
        cost: t.sin() / c.sa + (r_t - g.r).max(0.0) / c.ca,
        t: Polar { r: r_t, psi: t },
        x: g,
        tg: g,
    })
}
