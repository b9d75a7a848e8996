//! W11, `L S+ R L` (large Q, σ_G ≥ 1): a lead-in line tangent to S+ at T (sweep t), the S+
//! spiral to the apex with r_X/r_T = sin a / m (stationarity of d_f(P, X) + Q|XG|: the
//! gradient of the forward distance has norm Q), then the straight backward line to G at
//! the refraction bearing. Closed form (`docs/synthesis.md` §4): with
//! δ = ψ − k_a ln(m/sin a) − t the line's sweep seen from G, r m sin(B + t) = sin φ_h sin(a − t)
//! for B = φ_h − ψ + k_a ln(m/sin a), so
//! tan t = (sin φ_h sin a − r m sin B)/(r m cos B + sin φ_h cos a). Valid iff t ∈ [0, a] and
//! δ ∈ [0, φ_h].

use super::{Constants, Polar, Shape};
use std::f64::consts::PI;

/// The W11 candidate, if its construction closes.
pub(crate) fn candidate(c: &Constants, g: Polar) -> Option<Shape> {
    let refraction = c.refraction?;
    let (phi_h, sin_h, m) = (refraction.phi_h, refraction.sin_phi_h, refraction.m);
    let big_b = phi_h - g.psi + refraction.spiral_sweep;
    let rm = g.r * m;
    let (sin_b, cos_b) = big_b.sin_cos();
    let mut t = (sin_h * c.sa - rm * sin_b).atan2(rm * cos_b + sin_h * c.ca);
    if t < 0.0 {
        t += PI;
    }
    let delta = g.psi - refraction.spiral_sweep - t;
    if !(0.0..=c.a).contains(&t) || !(0.0..=phi_h).contains(&delta) {
        return None;
    }
    let r_t = (c.a - t).sin() / c.sa;
    let r_x = (c.a - t).sin() / m;
    let x = Polar {
        r: r_x,
        psi: t + refraction.spiral_sweep,
    };
    Some(Shape {
        cost: t.sin() / c.sa + (r_t - r_x) / c.ca + c.q * g.r * delta.sin() / sin_h,
        t: Polar { r: r_t, psi: t },
        x,
        tg: x,
    })
}
