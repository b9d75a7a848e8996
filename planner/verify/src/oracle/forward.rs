//! The forward-only optimum d_f: the cheapest path that only drives forward (`docs/synthesis.md` §2).
//!
//! Derivation, in the frame where the path starts at A = (1, 0) (landmark at the origin) and
//! ends at B = (r, β) given in log-polar coordinates (ρ = ln r, β the polar angle, possibly
//! beyond ±π when the path winds):
//! - Forward motion decreases r and turns ψ by at most tan φ± per unit of depth, so B is
//!   reachable iff it lies in the cone −tan|φ−|·(−ρ) ≤ β ≤ tan φ+·(−ρ).
//! - Take β ≥ 0 (otherwise mirror, which swaps φ+ and |φ−|) and write Φ = φ+, s = sin Φ,
//!   c = cos Φ, k = tan Φ. The Euclidean segment AB is a forward path iff its bearing at B
//!   is at most Φ (|φ| grows along a forward line), i.e. β < Φ and r ≤ sin(Φ − β)/s: then
//!   it is optimal, being the shortest curve of all.
//! - Otherwise the bearing limit is active and the optimum drives a line from A until the
//!   bearing reaches Φ at a point T, then follows the S+ spiral (constant bearing Φ) to B.
//!   With t = ψ_T, the triangle O–A–T has the angle π − Φ at T and Φ − t at A, so
//!   r_T = sin(Φ − t)/s and |AT| = sin t / s; the spiral from T reaches B iff
//!   f(t) = ln(sin(Φ − t)/s) + t/k − ρ − β/k = 0. f(0) = −ρ − β/k ≥ 0 inside the cone,
//!   f(min(β, Φ)) ≤ 0 outside the lens and f' = 1/k − cot(Φ − t) < 0, so the root is unique.
//!   The cost is sin t / s + (r_T − r)/c; t = 0 is the pure spiral on the cone's edge.

use super::cone::Cone;

/// Relative slack accepted on the cone test, for points that sit on the cone's edge up to
/// rounding (they are moved onto the edge).
const EDGE_SLACK: f64 = 1e-12;

/// Cost (= length) of the cheapest forward-only path from (1, 0) to the point at log-radius
/// `rho` and polar angle `beta` (radians, measured in the universal cover: no wrapping), in the
/// unit frame of [`Cone`] (landmark at the origin). `f64::INFINITY` when the point is not
/// forward-reachable.
pub(crate) fn forward_cost(cone: &Cone, rho: f64, beta: f64) -> f64 {
    if beta < 0.0 {
        return forward_cost(&cone.mirrored(), rho, -beta);
    }
    let depth = -rho;
    let k = cone.slope_plus();
    let edge = k * depth.max(0.0);
    if depth < -EDGE_SLACK || beta > edge + EDGE_SLACK * (1.0 + beta) {
        return f64::INFINITY;
    }
    let depth = depth.max(0.0);
    let beta = beta.min(edge);
    let phi = cone.phi_plus;
    let (s, c) = phi.sin_cos();
    let r = (-depth).exp();
    if beta < phi && r <= (phi - beta).sin() / s {
        let half = (0.5 * beta).sin();
        let along = -(-depth).exp_m1() + 2.0 * r * half * half;
        return along.hypot(r * beta.sin());
    }
    let t = tangent_angle(phi, k, depth, beta);
    let r_t = (phi - t).sin() / s;
    t.sin() / s + (r_t - r).max(0.0) / c
}

/// The polar angle t ∈ [0, min(β, Φ)] of the tangent point T: the root of
/// f(t) = ln(sin(Φ − t)/sin Φ) + t/k + depth − β/k, by Newton's method kept inside a
/// shrinking bracket (bisection whenever a step leaves it).
fn tangent_angle(phi: f64, k: f64, depth: f64, beta: f64) -> f64 {
    let s = phi.sin();
    let f = |t: f64| ((phi - t).sin() / s).ln() + (t - beta) / k + depth;
    let mut lo = 0.0_f64;
    let mut hi = beta.min(phi);
    if f(lo) <= 0.0 {
        return 0.0;
    }
    let mut t = 0.5 * (lo + hi);
    for _ in 0..200 {
        let value = f(t);
        if value == 0.0 {
            return t;
        }
        if value > 0.0 {
            lo = t;
        } else {
            hi = t;
        }
        let slope = 1.0 / k - 1.0 / (phi - t).tan();
        let newton = t - value / slope;
        let next = if newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - t).abs() <= 1e-17 * phi || hi - lo <= 1e-17 * phi {
            return next;
        }
        t = next;
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cone(deg_minus: f64, deg_plus: f64) -> Cone {
        Cone::new(deg_minus.to_radians(), deg_plus.to_radians())
    }

    #[test]
    fn radial_inward_costs_the_radial_distance() {
        let c = cone(-30.0, 30.0);
        assert!((forward_cost(&c, 0.25_f64.ln(), 0.0) - 0.75).abs() < 1e-15);
    }

    #[test]
    fn outward_or_outside_the_cone_is_unreachable() {
        let c = cone(-30.0, 30.0);
        assert_eq!(forward_cost(&c, 0.1, 0.0), f64::INFINITY);
        let rho = -0.5;
        assert_eq!(
            forward_cost(&c, rho, 1.001 * c.slope_plus() * 0.5),
            f64::INFINITY
        );
    }

    #[test]
    fn a_point_on_the_spiral_edge_costs_the_spiral_length() {
        let c = cone(-20.0, 45.0);
        let rho = -0.7_f64;
        let r = rho.exp();
        let plus = forward_cost(&c, rho, c.slope_plus() * 0.7);
        assert!((plus - (1.0 - r) / 45f64.to_radians().cos()).abs() < 1e-14);
        let minus = forward_cost(&c, rho, -c.slope_minus() * 0.7);
        assert!((minus - (1.0 - r) / 20f64.to_radians().cos()).abs() < 1e-14);
    }

    #[test]
    fn a_point_in_the_lens_costs_the_straight_distance() {
        let c = cone(-30.0, 30.0);
        let (r, beta) = (0.4_f64, 0.2_f64);
        let expected = (1.0 + r * r - 2.0 * r * beta.cos()).sqrt();
        assert!((forward_cost(&c, r.ln(), beta) - expected).abs() < 1e-15);
    }

    #[test]
    fn the_cost_is_continuous_across_the_lens_boundary() {
        let c = cone(-30.0, 30.0);
        let beta = 0.2_f64;
        let phi = 30f64.to_radians();
        let r_lens = (phi - beta).sin() / phi.sin();
        let inside = forward_cost(&c, (r_lens * (1.0 - 1e-9)).ln(), beta);
        let outside = forward_cost(&c, (r_lens * (1.0 + 1e-9)).ln(), beta);
        assert!((inside - outside).abs() < 1e-8);
    }

    #[test]
    fn the_spiral_from_the_tangent_point_ends_at_the_goal() {
        let phi = 30f64.to_radians();
        let (rho, beta) = (-1.2_f64, 0.5_f64);
        let k = phi.tan();
        let t = tangent_angle(phi, k, -rho, beta);
        let r_t = (phi - t).sin() / phi.sin();
        assert!(t > 0.0 && t < beta);
        assert!((r_t.ln() - (beta - t) / k - rho).abs() < 1e-14);
    }
}
