//! Per-query constants of the synthesis in the normalised frame, for one orientation (S+
//! leaves the start, S− reaches the goal): the asymmetric-FOV and Q generalisations of
//! `docs/synthesis.md` §3–4.
//!
//! With a = φ+ (the start side's bound) and b = |φ−| (the goal side's), k = tan, and
//! D = 1/cos a + Q/cos b, K = k_a + k_b:
//! - apex-to-tangent radius ratios at an optimum: σ_P = sin a · K/D on the forward side,
//!   σ_G = Q sin b · K/D on the backward side (σ_f = 2s²/(1+Q), σ_b = 2Qs²/(1+Q) when
//!   symmetric);
//! - when σ_G ≥ 1 (⇔ −Q cos(a + b) ≥ 1) the backward leg is a straight line leaving the
//!   apex at the refraction bearing −φ_h, φ_h = π − a − arccos(1/Q), and a lead-in forward
//!   leg has r_X/r_T = sin a / m with m = sin a + cos a √(Q² − 1);
//! - `sweep_max` bounds the polar angle an optimal reversing path can sweep.

use std::f64::consts::PI;

/// The large-Q constants (a straight backward leg).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Refraction {
    /// φ_h = π − a − arccos(1/Q): |bearing| on the backward line at the apex.
    pub phi_h: f64,
    /// sin φ_h.
    pub sin_phi_h: f64,
    /// m = sin a + cos a √(Q² − 1) (so r_X / r_T = sin a / m).
    pub m: f64,
    /// k_a ln(m / sin a): spiral sweep from tangent to apex.
    pub spiral_sweep: f64,
}

/// Constants of one orientation.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Constants {
    pub a: f64,
    pub sa: f64,
    pub ca: f64,
    pub ka: f64,
    pub b: f64,
    pub sb: f64,
    pub cb: f64,
    pub kb: f64,
    pub q: f64,
    /// k_a + k_b.
    pub k_sum: f64,
    /// 1/cos a + Q/cos b: cost per unit of radius of a forward-then-backward spiral pair.
    pub d: f64,
    pub sigma_p: f64,
    /// ln(1/σ_P).
    pub ln_inv_sigma_p: f64,
    pub sigma_g: f64,
    /// ln(1/σ_G) (meaningful when σ_G < 1).
    pub ln_inv_sigma_g: f64,
    /// Present iff σ_G ≥ 1.
    pub refraction: Option<Refraction>,
    /// Largest polar angle an optimal reversing path sweeps.
    pub sweep_max: f64,
}

impl Constants {
    /// Constants for the start-side bound `a` = φ+ and goal-side bound `b` = |φ−| (both in
    /// (0, π/2)) and penalty `q` ≥ 1.
    pub fn new(a: f64, b: f64, q: f64) -> Constants {
        let (sa, ca) = a.sin_cos();
        let (sb, cb) = b.sin_cos();
        let (ka, kb) = (sa / ca, sb / cb);
        let k_sum = ka + kb;
        let d = 1.0 / ca + q / cb;
        let sigma_p = sa * k_sum / d;
        let sigma_g = q * sb * k_sum / d;
        let ln_inv_sigma_p = -sigma_p.ln();
        let ln_inv_sigma_g = -sigma_g.ln();
        let refraction = (sigma_g >= 1.0).then(|| {
            let phi_h = (PI - a - (1.0 / q).acos()).min(b);
            let m = sa + ca * (q * q - 1.0).sqrt();
            Refraction {
                phi_h,
                sin_phi_h: phi_h.sin(),
                m,
                spiral_sweep: ka * (m / sa).ln(),
            }
        });
        let sweep_max = match refraction {
            None => a + b + ka * ln_inv_sigma_p + kb * ln_inv_sigma_g,
            Some(r) => a + r.phi_h + r.spiral_sweep,
        };
        Constants {
            a,
            sa,
            ca,
            ka,
            b,
            sb,
            cb,
            kb,
            q,
            k_sum,
            d,
            sigma_p,
            ln_inv_sigma_p,
            sigma_g,
            ln_inv_sigma_g,
            refraction,
            sweep_max,
        }
    }
}
