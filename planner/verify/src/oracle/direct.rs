//! The direct family optimiser (`docs/synthesis.md` §3): the optimal cost as a
//! minimum over the apex of one reversal, computed without any word table.
//!
//! A path with one reversal is a forward path P → X followed by a backward path X → G; the
//! latter, driven in reverse, is a forward path G → X, so the cheapest such path costs
//! d_f(P, X) + Q·d_f(G, X) with d_f the forward-only optimum ([`super::forward`]). X ranges
//! over C_in(P) ∩ C_in(G), the points forward-reachable from both. In spiral coordinates
//! a = ψ + ρ·tan φ+ and b = ψ − ρ·tan|φ−| (constant along S+ and S− spirals) that set is the
//! quadrant a ≤ min(a_P, a_G), b ≥ max(b_P, b_G); it is searched as a = a₀ − x², b = b₀ + y²,
//! so that optima on its edges (pure spirals, the start or the goal as apex) are smooth
//! interior minima in (x, y). Pure forward (X = G) and pure backward (X = P) paths are its
//! corner. The out-then-in family Λ (backward P → X, forward X → G, X ∈ C_out(P) ∩ C_out(G))
//! is searched the same way. Both run for the windings β + 2πw, w ∈ {−2, …, 2}, on a coarse
//! grid (depth × side, 41 × 41), then Nelder–Mead from the eight best local minima of the
//! grids (a seed per basin: the best grid points alone can all sit in one basin).
//!
//! Behind the landmark (W9, `docs/synthesis.md` §3) the infimum is approached only as X → O: driving
//! radially in, circling at a vanishing radius and backing out costs 1 + Q·r_G in the limit
//! and that value is a candidate of its own ([`Family::ThroughLandmark`], not attained).

use std::f64::consts::TAU;

use super::cone::Cone;
use super::forward::forward_cost;
use super::nelder_mead::minimise;

/// The kind of path whose cost [`direct`] returns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Family {
    /// Forward to the apex, then backward (includes pure forward and pure backward paths).
    InThenOut,
    /// Backward to the apex, then forward.
    OutThenIn,
    /// The infimum 1 + Q·r_G of paths through an ever smaller neighbourhood of the landmark:
    /// not attained by any path.
    ThroughLandmark,
}

/// The direct optimiser's answer, in the unit frame (landmark at the origin, start at (1, 0)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DirectSolution {
    /// Optimal cost (or infimum for [`Family::ThroughLandmark`]): forward length plus Q times
    /// backward length.
    pub cost: f64,
    /// Which family achieved it.
    pub family: Family,
    /// The winding w: the apex's polar angle was searched relative to the goal's β + 2πw.
    pub winding: i32,
    /// The reversal point (x, y); the origin for [`Family::ThroughLandmark`].
    pub apex: [f64; 2],
}

/// The optimal cost from (1, 0) to `goal` (unit frame: landmark at the origin; goal heading
/// free) for the bearing limits `fov_min` < 0 < `fov_max` (radians) and backward penalty
/// `q` ≥ 1, by the direct family optimiser. See [`direct`].
///
/// # Panics
/// See [`direct`].
pub fn direct_cost(fov_min: f64, fov_max: f64, q: f64, goal: [f64; 2]) -> f64 {
    direct(fov_min, fov_max, q, goal).cost
}

/// The optimal cost, family, winding and apex from (1, 0) to `goal` (see the module docs).
///
/// # Panics
/// On limits outside −π/2 < fov_min < 0 < fov_max < π/2, q < 1, or a goal at the landmark
/// (the origin) or not finite.
pub fn direct(fov_min: f64, fov_max: f64, q: f64, goal: [f64; 2]) -> DirectSolution {
    let cone = Cone::new(fov_min, fov_max);
    assert!(q >= 1.0, "oracle direct: q must be >= 1, got {q}");
    let r_goal = goal[0].hypot(goal[1]);
    assert!(
        r_goal > 0.0 && r_goal.is_finite(),
        "oracle direct: goal must be finite and away from the landmark, got {goal:?}"
    );
    let rho_goal = r_goal.ln();
    let beta = goal[1].atan2(goal[0]);
    let mut seeds = Vec::new();
    let families = (-2..=2).flat_map(|w| {
        [Family::InThenOut, Family::OutThenIn].map(|family| Search {
            cone,
            q,
            rho_goal,
            beta: beta + TAU * w as f64,
            family,
            winding: w,
        })
    });
    let searches: Vec<Search> = families.collect();
    for (index, search) in searches.iter().enumerate() {
        for (point, value, step) in search.grid_minima() {
            seeds.push((value, index, point, step));
        }
    }
    seeds.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut best = DirectSolution {
        cost: 1.0 + q * r_goal,
        family: Family::ThroughLandmark,
        winding: 0,
        apex: [0.0, 0.0],
    };
    for &(_, index, point, step) in seeds.iter().take(8) {
        let search = &searches[index];
        let (at, value) = minimise(&|p| search.cost(p), point, step);
        if value < best.cost {
            let (rho, psi) = search.apex(at);
            best = DirectSolution {
                cost: value,
                family: search.family,
                winding: search.winding,
                apex: [rho.exp() * psi.cos(), rho.exp() * psi.sin()],
            };
        }
    }
    best
}

/// One family at one winding: the quadrant of apexes and the cost of each.
#[derive(Clone, Copy, Debug)]
struct Search {
    cone: Cone,
    q: f64,
    rho_goal: f64,
    /// Goal polar angle including the winding.
    beta: f64,
    family: Family,
    winding: i32,
}

impl Search {
    /// Spiral coordinates (a, b) of the quadrant's corner and the signs of the moves into it.
    fn corner(&self) -> (f64, f64, f64) {
        let a_goal = self.beta + self.cone.slope_plus() * self.rho_goal;
        let b_goal = self.beta - self.cone.slope_minus() * self.rho_goal;
        match self.family {
            Family::OutThenIn => (a_goal.max(0.0), b_goal.min(0.0), -1.0),
            _ => (a_goal.min(0.0), b_goal.max(0.0), 1.0),
        }
    }

    /// Log-polar (ρ, ψ) of the apex at search coordinates `p`.
    fn apex(&self, p: [f64; 2]) -> (f64, f64) {
        let (a0, b0, inward) = self.corner();
        let a = a0 - inward * p[0] * p[0];
        let b = b0 + inward * p[1] * p[1];
        self.cone.log_polar(a, b)
    }

    /// Cost of the best path of this family through the apex at search coordinates `p`.
    fn cost(&self, p: [f64; 2]) -> f64 {
        let (rho, psi) = self.apex(p);
        let cone = &self.cone;
        match self.family {
            Family::OutThenIn => {
                let scale = rho.exp();
                scale
                    * (self.q * forward_cost(cone, -rho, -psi)
                        + forward_cost(cone, self.rho_goal - rho, self.beta - psi))
            }
            _ => {
                forward_cost(cone, rho, psi)
                    + self.q
                        * self.rho_goal.exp()
                        * forward_cost(cone, rho - self.rho_goal, psi - self.beta)
            }
        }
    }

    /// The coarse grid: depth (distance x² + y² of the apex from the corner, geometric over
    /// eight decades, plus 0) × side (splits between the two spiral directions), 41 × 41
    /// points. Returns the grid's local minima (no lower neighbour among the eight around),
    /// each with its cost and a Nelder–Mead step suited to its scale, so that every basin of
    /// the cost gets a seed.
    fn grid_minima(&self) -> Vec<([f64; 2], f64, f64)> {
        const DEPTHS: usize = 41;
        const SIDES: usize = 41;
        let (kp, km) = (self.cone.slope_plus(), self.cone.slope_minus());
        let (a0, b0, _) = self.corner();
        let rho_corner = (a0 - b0) / (kp + km);
        let span = match self.family {
            Family::OutThenIn => self.rho_goal.max(0.0) + 3.0 - rho_corner,
            _ => rho_corner - (self.rho_goal.min(0.0) - 7.0),
        };
        let extent = (kp + km) * span.max(1e-3);
        let depth_of = |index: usize| {
            if index == 0 {
                0.0
            } else {
                extent * 10f64.powf(-8.0 + 8.0 * (index - 1) as f64 / (DEPTHS - 2) as f64)
            }
        };
        let point = |depth_index: usize, side_index: usize| {
            let depth = depth_of(depth_index);
            let side = side_index as f64 / (SIDES - 1) as f64;
            [(side * depth).sqrt(), ((1.0 - side) * depth).sqrt()]
        };
        let values: Vec<Vec<f64>> = (0..DEPTHS)
            .map(|d| {
                (0..SIDES)
                    .map(|side| {
                        let value = self.cost(point(d, side));
                        if value.is_finite() {
                            value
                        } else {
                            f64::INFINITY
                        }
                    })
                    .collect()
            })
            .collect();
        let mut minima = Vec::new();
        for d in 0..DEPTHS {
            for side in 0..SIDES {
                let value = values[d][side];
                if !value.is_finite() || (d == 0 && side > 0) {
                    continue;
                }
                let lower_neighbour = (d.saturating_sub(1)..=(d + 1).min(DEPTHS - 1)).any(|dn| {
                    (side.saturating_sub(1)..=(side + 1).min(SIDES - 1))
                        .any(|sn| (dn, sn) != (d, side) && values[dn][sn] < value)
                });
                if !lower_neighbour {
                    let step = 0.3 * depth_of(d).sqrt() + 1e-3 * extent.sqrt();
                    minima.push((point(d, side), value, step));
                }
            }
        }
        minima
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DEG: f64 = std::f64::consts::PI / 180.0;

    fn polar(r: f64, beta: f64) -> [f64; 2] {
        [r * beta.cos(), r * beta.sin()]
    }

    #[test]
    fn radial_goals_cost_the_radial_distance_times_q_outward() {
        for q in [1.0, 2.3, 5.0] {
            assert!((direct_cost(-0.5, 0.5, q, [0.3, 0.0]) - 0.7).abs() < 1e-13);
            assert!((direct_cost(-0.5, 0.5, q, [1.8, 0.0]) - 0.8 * q).abs() < 1e-13);
        }
    }

    #[test]
    fn a_goal_on_the_start_spiral_costs_the_spiral_length() {
        let phi: f64 = 45.0 * DEG;
        let beta = 0.3;
        let r = (-beta / phi.tan()).exp();
        assert!(r > phi.sin().powi(2));
        let cost = direct_cost(-phi, phi, 1.0, polar(r, beta));
        assert!((cost - (1.0 - r) / phi.cos()).abs() < 1e-12, "{cost}");
    }

    #[test]
    fn a_goal_in_the_lens_costs_the_straight_distance() {
        let phi: f64 = 30.0 * DEG;
        let (r, beta) = (0.5_f64, 0.15_f64);
        assert!(r <= (phi - beta).sin() / phi.sin());
        let goal = polar(r, beta);
        let cost = direct_cost(-phi, phi, 3.0, goal);
        assert!(
            (cost - (goal[0] - 1.0).hypot(goal[1])).abs() < 1e-12,
            "{cost}"
        );
    }

    #[test]
    fn a_goal_in_the_wedge_costs_the_straight_distance_backward_at_q_1() {
        let phi: f64 = 30.0 * DEG;
        let (r, beta) = (2.5_f64, 0.2_f64);
        assert!(r >= phi.sin() / (phi - beta).sin());
        let goal = polar(r, beta);
        let cost = direct_cost(-phi, phi, 1.0, goal);
        assert!(
            (cost - (goal[0] - 1.0).hypot(goal[1])).abs() < 1e-12,
            "{cost}"
        );
    }

    #[test]
    fn the_pure_v_apex_matches_its_closed_form() {
        let phi: f64 = 30.0 * DEG;
        let (s, c, k) = (phi.sin(), phi.cos(), phi.tan());
        let (r, beta) = (0.9_f64, 0.5_f64);
        let apex = r.sqrt() * (-beta / (2.0 * k)).exp();
        assert!(s * s * r.max(1.0) <= apex && apex < r.min(1.0));
        let cost = direct_cost(-phi, phi, 1.0, polar(r, beta));
        assert!((cost - (1.0 + r - 2.0 * apex) / c).abs() < 1e-12, "{cost}");
    }

    /// `docs/synthesis.md` §4: when 2Q sin²Φ/(1 + Q) ≥ 1 the backward leg has no spiral; it
    /// is a straight line leaving an apex on the start's S+ spiral at the bearing
    /// π − Φ − arccos(1/Q) (49.47° for Φ = 60°, Q = 3). The optimiser is not told this.
    #[test]
    fn at_large_q_the_backward_leg_refracts_off_the_start_spiral() {
        let (phi, q): (f64, f64) = (60.0 * DEG, 3.0);
        assert!(2.0 * q * phi.sin().powi(2) / (1.0 + q) >= 1.0);
        let goal = polar(1.5, 60.0 * DEG);
        let solution = direct(-phi, phi, q, goal);
        assert_eq!(solution.family, Family::InThenOut);
        let apex = solution.apex;
        let (r, psi) = (apex[0].hypot(apex[1]), apex[1].atan2(apex[0]));
        assert!(
            (psi + phi.tan() * r.ln()).abs() < 1e-9,
            "apex off the S+ spiral"
        );
        let heading = [apex[0] - goal[0], apex[1] - goal[1]];
        let to_landmark = [-apex[0], -apex[1]];
        let bearing = (heading[0] * to_landmark[1] - heading[1] * to_landmark[0])
            .atan2(heading[0] * to_landmark[0] + heading[1] * to_landmark[1]);
        let expected = std::f64::consts::PI - phi - (1.0 / q).acos();
        assert!(
            (bearing.abs() - expected).abs() < 1e-6,
            "{}°",
            bearing.to_degrees()
        );
    }

    #[test]
    fn behind_the_landmark_the_infimum_goes_through_it() {
        let q = 2.0;
        let solution = direct(-20.0 * DEG, 20.0 * DEG, q, polar(0.8, 179.0 * DEG));
        assert_eq!(solution.family, Family::ThroughLandmark);
        assert!((solution.cost - (1.0 + q * 0.8)).abs() < 1e-15);
    }

    #[test]
    fn costs_respect_the_radial_lower_bound_and_the_landmark_upper_bound() {
        let q = 2.3;
        for i in 0..30 {
            let r = 0.1 + 0.1 * i as f64;
            let goal = polar(r, 0.41 * i as f64);
            let cost = direct_cost(-40.0 * DEG, 25.0 * DEG, q, goal);
            let lower = (1.0 - r).max(0.0) + q * (r - 1.0).max(0.0);
            assert!(
                cost >= lower - 1e-12 && cost <= 1.0 + q * r + 1e-12,
                "{goal:?}: {cost}"
            );
        }
    }
}
