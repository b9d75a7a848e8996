//! An independent oracle for the free-space synthesis (`vigil_planner::synthesis`): two brute-force
//! optimisers that share no code with it (std only), used by the tests to check its costs.
//!
//! Both work in the *unit frame*: landmark at the origin, start at (1, 0), goal headings
//! free (rotations in place cost nothing), bearings φ− ≤ φ ≤ φ+ in radians counter-clockwise
//! from the heading (`docs/synthesis.md` §1), cost = forward length + Q × backward length.
//! - [`lattice_costs`]: Dijkstra on a log-polar lattice whose edges are exact feasible
//!   motions — an upper bound for every goal at once ([`lattice`]).
//! - [`direct_cost`]: the minimum over the reversal point of d_f(P, X) + Q·d_f(G, X) with the
//!   forward-only optimum d_f derived from first principles ([`direct`]).
//!
//! ```
//! use vigil_planner_verify::oracle::{direct_cost, lattice_costs, LatticeParams};
//! let phi = 30f64.to_radians();
//! let goal = [0.5 * 0.1f64.cos(), 0.5 * 0.1f64.sin()];
//! let direct = direct_cost(-phi, phi, 1.0, goal);
//! let lattice = lattice_costs(-phi, phi, 1.0, &[goal], &LatticeParams::default())[0];
//! assert!(direct <= lattice + 1e-9 && lattice < direct * 1.01);
//! ```

mod cone;
pub mod direct;
mod forward;
pub mod lattice;
mod nelder_mead;

pub use direct::{DirectSolution, Family, direct, direct_cost};
pub use lattice::{Lattice, LatticeCosts, LatticeParams, lattice_costs};

#[cfg(test)]
mod tests {
    use super::cone::Cone;
    use super::forward::forward_cost;
    use super::*;

    /// The forward-only optimum d_f (derived in [`forward`]) against a lattice that cannot
    /// drive backward (Q = ∞): never above it, and within the lattice's resolution of it.
    #[test]
    fn the_forward_optimum_matches_a_forward_only_lattice() {
        let (lo, hi) = (-25f64.to_radians(), 40f64.to_radians());
        let cone = Cone::new(lo, hi);
        let params = LatticeParams {
            n_psi: 360,
            r_min: 0.05,
            r_max: 1.5,
            max_offset: 8,
        };
        let mut goals = Vec::new();
        for i in 1..=12 {
            let rho = -2.5 * i as f64 / 12.0;
            for j in 0..=8 {
                let side = -1.0 + 2.0 * j as f64 / 8.0;
                let beta = if side < 0.0 {
                    side * cone.slope_minus() * -rho
                } else {
                    side * cone.slope_plus() * -rho
                };
                goals.push((rho, beta));
            }
        }
        let points: Vec<[f64; 2]> = goals
            .iter()
            .map(|&(rho, beta)| [rho.exp() * beta.cos(), rho.exp() * beta.sin()])
            .collect();
        let lattice = lattice_costs(lo, hi, f64::INFINITY, &points, &params);
        let mut gaps = Vec::new();
        for (&(rho, beta), bound) in goals.iter().zip(&lattice) {
            let exact = forward_cost(&cone, rho, beta);
            assert!(
                exact <= bound + 1e-12,
                "({rho}, {beta}): {exact} > lattice {bound}"
            );
            gaps.push((bound - exact) / exact);
        }
        gaps.sort_by(f64::total_cmp);
        let (median, max) = (gaps[gaps.len() / 2], gaps[gaps.len() - 1]);
        assert!(median < 2e-4 && max < 5e-3, "median {median}, max {max}");
    }

    /// Points outside the forward cone have no forward-only lattice path either.
    #[test]
    fn the_forward_cone_is_the_forward_only_lattice_reach() {
        let (lo, hi) = (-25f64.to_radians(), 40f64.to_radians());
        let cone = Cone::new(lo, hi);
        let params = LatticeParams {
            n_psi: 360,
            r_min: 0.05,
            r_max: 1.5,
            max_offset: 8,
        };
        let rho: f64 = -1.0;
        let outside = [1.05 * cone.slope_plus(), -1.05 * cone.slope_minus()];
        let points: Vec<[f64; 2]> = outside
            .iter()
            .map(|side| {
                let beta = side * -rho;
                [rho.exp() * beta.cos(), rho.exp() * beta.sin()]
            })
            .collect();
        for (side, bound) in
            outside
                .iter()
                .zip(lattice_costs(lo, hi, f64::INFINITY, &points, &params))
        {
            assert_eq!(forward_cost(&cone, rho, side * -rho), f64::INFINITY);
            assert_eq!(bound, f64::INFINITY);
        }
    }
}
