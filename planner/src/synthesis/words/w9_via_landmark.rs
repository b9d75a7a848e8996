//! W9, the wedge behind the landmark (`docs/synthesis.md` §3): when the goal's polar angle exceeds
//! what an optimal reversing path can sweep, no optimum exists — the infimum 1 + Q r is
//! approached by paths through the landmark. With the sensor's minimum range r_min this
//! module builds the ε-optimal path: the W8 lead-ins with their apex pinned at r_min,
//! then "chatter" along r = r_min (n small V cores S− backward up, S+ forward down), then
//! G's lead-in.
//!
//! The lead-ins are chosen by marginal cost: a lead-in whose tangent radius is r_T buys
//! polar angle at λ = sin a · r_T per radian (the multiplier of W8), chatter at r_min buys
//! it at μ = r_min D/K per radian (in the limit of many cores), so the lead-ins use λ = μ —
//! exactly W8's tangent radii for an apex at r_min. If the lead-ins alone already sweep
//! more than needed (an optimum passing below r_min), λ is lowered by bisection and no
//! chatter is used (a V pinned at r_min). The same construction applies in the large-Q
//! case with G's straight backward line arriving at r_min at the refraction bearing.

use super::{Constants, Polar};

/// Largest number of chatter cores.
const MAX_CORES: usize = 16;
/// Target log-radius depth of one chatter core.
const CORE_DEPTH: f64 = 0.05;

/// The ε-optimal W9 path of one orientation (normalised frame).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Chatter {
    /// Cost, units of the start distance.
    pub cost: f64,
    /// P's lead-in tangent point.
    pub t: Polar,
    /// The minimum radius.
    pub r_min: f64,
    /// Polar angle where P's S+ spiral first reaches r_min.
    pub psi_first: f64,
    /// Number of chatter cores.
    pub cores: usize,
    /// Log-radius depth of each core.
    pub depth: f64,
    /// G's tangent point (G's S− spiral from r_min ends here), or, in the large-Q case,
    /// the apex on r_min where the straight backward line to G starts.
    pub tg: Polar,
}

/// The lead-ins for multiplier `lambda`: (P tangent, P sweep + cost, G tangent, G sweep +
/// cost).
struct Legs {
    t: Polar,
    tg: Polar,
    sweep: f64,
    cost: f64,
}

fn legs(c: &Constants, g: Polar, r_min: f64, lambda: f64) -> Legs {
    let lp = lambda.min(c.sa);
    let r_t = lp / c.sa;
    let t_p = c.a - lp.asin();
    let sweep_p = t_p + c.ka * (r_t / r_min).ln();
    let cost_p = t_p.sin() / c.sa + (r_t - r_min) / c.ca;
    let (t_g, r_tg, sweep_g, cost_g) = match c.refraction {
        None => {
            let lg = lambda.min(c.q * c.sb * g.r);
            let r_tg = lg / (c.q * c.sb);
            let t_g = c.b - (lg / (c.q * g.r)).asin();
            let cost = c.q * (g.r * t_g.sin() / c.sb + (r_tg - r_min) / c.cb);
            (t_g, r_tg, t_g + c.kb * (r_tg / r_min).ln(), cost)
        }
        Some(rf) => {
            let delta = rf.phi_h - (r_min * rf.sin_phi_h / g.r).asin();
            (delta, r_min, delta, c.q * g.r * delta.sin() / rf.sin_phi_h)
        }
    };
    Legs {
        t: Polar { r: r_t, psi: t_p },
        tg: Polar {
            r: r_tg,
            psi: g.psi - t_g,
        },
        sweep: sweep_p + sweep_g,
        cost: cost_p + cost_g,
    }
}

/// The ε-optimal path to `g` (ψ ≥ 0) keeping r ≥ `r_min`, if r_min is below both ends.
pub(crate) fn candidate(c: &Constants, g: Polar, r_min: f64) -> Option<Chatter> {
    if r_min >= g.r.min(1.0) {
        return None;
    }
    let mu = r_min * c.d / c.k_sum;
    let mut chosen = legs(c, g, r_min, mu);
    let rest = g.psi - chosen.sweep;
    let (cores, depth) = if rest > 0.0 {
        let n = ((rest / (c.k_sum * CORE_DEPTH)).ceil() as usize).clamp(1, MAX_CORES);
        (n, rest / (n as f64 * c.k_sum))
    } else {
        let lambda_lo = match c.refraction {
            None => c.sa.max(c.q * c.sb) * r_min,
            Some(_) => c.sa * r_min,
        };
        let low = legs(c, g, r_min, lambda_lo);
        if low.sweep > g.psi {
            return None;
        }
        let (mut lo, mut hi) = (lambda_lo, mu);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if legs(c, g, r_min, mid).sweep > g.psi {
                hi = mid;
            } else {
                lo = mid;
            }
            if hi - lo <= f64::EPSILON * hi {
                break;
            }
        }
        chosen = legs(c, g, r_min, lo);
        (0, 0.0)
    };
    let core_cost = r_min * depth.exp_m1() * c.d;
    Some(Chatter {
        cost: chosen.cost + cores as f64 * core_cost,
        t: chosen.t,
        r_min,
        psi_first: chosen.t.psi + c.ka * (chosen.t.r / r_min).ln(),
        cores,
        depth,
        tg: chosen.tg,
    })
}
