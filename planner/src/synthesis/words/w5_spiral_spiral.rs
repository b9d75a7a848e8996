//! W5, `S+ R S-`: P's forward S+ spiral meets G's S− spiral at the apex
//! ln r_X = (k_b ln r − ψ)/(k_a + k_b) (closed form); valid iff the apex is below both ends.
//! Costs (1 − r_X)/cos a + Q (r − r_X)/cos b.

use super::{Constants, Polar, SLACK, Shape};

/// The W5 candidate, if the two spirals meet below P and G.
pub(crate) fn candidate(c: &Constants, g: Polar) -> Option<Shape> {
    let rho_x = (c.kb * g.r.ln() - g.psi) / c.k_sum;
    let r_x = rho_x.exp();
    if r_x > 1.0 + SLACK || r_x > g.r * (1.0 + SLACK) {
        return None;
    }
    let r_x = r_x.min(1.0).min(g.r);
    // 1 − r_X and r − r_X through expm1: exact even for goals next to the start.
    let drop_p = -rho_x.min(0.0).exp_m1();
    let rise_g = -g.r * (rho_x - g.r.ln()).min(0.0).exp_m1();
    Some(Shape {
        cost: drop_p / c.ca + c.q * rise_g / c.cb,
        t: Polar::START,
        x: Polar {
            r: r_x,
            psi: -c.ka * rho_x,
        },
        tg: g,
    })
}
