//! W8, `L S+ R S- L`: lead-ins on both sides, the core at the optimal ratios. Stationarity
//! in both lead-in sweeps gives sin a · r_T = Q sin b · r_TG = λ; with x = a − t = asin λ
//! and y = b − t_G = asin(λ/(Q r)), the closure x + y = A with
//! A := a + b − ψ + k_a ln(1/σ_P) + k_b ln(1/σ_G), and sin x = Q r sin y give the closed
//! form tan y = sin A / (Q r + cos A). Valid iff σ_G < 1, 0 ≤ x ≤ a and 0 ≤ y ≤ b.

use super::{Constants, Polar, Shape};

/// The W8 candidate, if its construction closes.
pub(crate) fn candidate(c: &Constants, g: Polar) -> Option<Shape> {
    if c.sigma_g >= 1.0 {
        return None;
    }
    let big_a = c.a + c.b - g.psi + c.ka * c.ln_inv_sigma_p + c.kb * c.ln_inv_sigma_g;
    if !(big_a > 0.0 && big_a < c.a + c.b) {
        return None;
    }
    let qr = c.q * g.r;
    let (sin_a, cos_a) = big_a.sin_cos();
    let y = sin_a.atan2(qr + cos_a);
    let x = big_a - y;
    if !(0.0..=c.a).contains(&x) || !(0.0..=c.b).contains(&y) {
        return None;
    }
    let lambda = x.sin();
    let (t, t_g) = (c.a - x, c.b - y);
    let r_t = lambda / c.sa;
    let r_tg = lambda / (c.q * c.sb);
    let r_x = c.sigma_p * r_t;
    let psi_tg = g.psi - t_g;
    Some(Shape {
        cost: t.sin() / c.sa
            + (r_t - r_x) / c.ca
            + c.q * (g.r * t_g.sin() / c.sb + (r_tg - r_x) / c.cb),
        t: Polar { r: r_t, psi: t },
        x: Polar {
            r: r_x,
            psi: t + c.ka * c.ln_inv_sigma_p,
        },
        tg: Polar {
            r: r_tg,
            psi: psi_tg,
        },
    })
}
