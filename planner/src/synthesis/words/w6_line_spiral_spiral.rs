//! W6, `L S+ R S-`: a lead-in line tangent to S+ at T (sweep t), the S+ spiral down to the
//! apex at the optimal ratio r_X = σ_P r_T, then G's S− spiral. The closure
//! t − k_b ln(sin(a − t)/sin a) = ψ − k_b ln r − K ln(1/σ_P) is monotone in t; valid iff
//! the right side is positive and the apex is below G.

use super::{Constants, Polar, SLACK, Shape};
use crate::synthesis::tangent::solve_opposed;

/// The W6 candidate, if its construction closes.
pub(crate) fn candidate(c: &Constants, g: Polar) -> Option<Shape> {
    let rhs = g.psi - c.kb * g.r.ln() - c.k_sum * c.ln_inv_sigma_p;
    if rhs <= 0.0 {
        return None;
    }
    let lead = solve_opposed(c.a, c.kb, rhs);
    let (t, r_t) = (lead.t, lead.ratio);
    let r_x = c.sigma_p * r_t;
    if r_x > g.r * (1.0 + SLACK) {
        return None;
    }
    let r_x = r_x.min(g.r);
    Some(Shape {
        cost: t.sin() / c.sa + (r_t - r_x) / c.ca + c.q * (g.r - r_x) / c.cb,
        t: Polar { r: r_t, psi: t },
        x: Polar {
            r: r_x,
            psi: t + c.ka * c.ln_inv_sigma_p,
        },
        tg: g,
    })
}
