//! W7, `S+ R S- L`: W6 seen from the goal. P's S+ spiral down to the apex, G's S− spiral at
//! the optimal ratio r_X = σ_G r_TG, and G's lead-in line (sweep t_G). The closure
//! t_G − k_a ln(sin(b − t_G)/sin b) = ψ + k_a ln r − K ln(1/σ_G) is monotone; valid iff
//! σ_G < 1, the right side is positive and the apex is below P.

use super::{Constants, Polar, SLACK, Shape};
use crate::synthesis::tangent::solve_opposed;

/// The W7 candidate, if its construction closes.
pub(crate) fn candidate(c: &Constants, g: Polar) -> Option<Shape> {
    if c.sigma_g >= 1.0 {
        return None;
    }
    let rhs = g.psi + c.ka * g.r.ln() - c.k_sum * c.ln_inv_sigma_g;
    if rhs <= 0.0 {
        return None;
    }
    let lead = solve_opposed(c.b, c.ka, rhs);
    let (t_g, r_tg) = (lead.t, g.r * lead.ratio);
    let r_x = c.sigma_g * r_tg;
    if r_x > 1.0 + SLACK {
        return None;
    }
    let r_x = r_x.min(1.0);
    let psi_tg = g.psi - t_g;
    Some(Shape {
        cost: (1.0 - r_x) / c.ca + c.q * (g.r * t_g.sin() / c.sb + (r_tg - r_x) / c.cb),
        t: Polar::START,
        x: Polar {
            r: r_x,
            psi: psi_tg - c.kb * c.ln_inv_sigma_g,
        },
        tg: Polar {
            r: r_tg,
            psi: psi_tg,
        },
    })
}
