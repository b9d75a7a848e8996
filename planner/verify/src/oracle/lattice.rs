//! A lattice in log-polar coordinates whose edges are exact feasible motions, searched by
//! Dijkstra: an upper bound on the optimal cost from (1, 0) to every point at once
//! (`docs/synthesis.md` §3).
//!
//! The lattice is laid out in *spiral coordinates* a = ψ + ρ·tan φ+ and b = ψ − ρ·tan|φ−|
//! (ρ = ln r, ψ the polar angle about the landmark), which are constant along the S+ and S−
//! spirals: nodes sit at (a, b) = (i·h, j·h) with h = 2π/N, so both boundary spirals run along
//! lattice lines even for an asymmetric field of view (a plain (ρ, ψ) grid can hold only one
//! of them on its diagonals). Since ψ ↦ ψ + 2π shifts a and b by 2π, nodes (i, j) and
//! (i + N, j + N) coincide: the lattice wraps around the landmark and every winding is
//! searched. Rows m = i − j are circles of constant ρ = m·h/(tan φ+ + tan|φ−|), kept for
//! r ∈ [r_min, r_max]; the start (1, 0) is the node (0, 0). In the symmetric case this is the
//! (ρ, ψ) grid with h_ρ = h_ψ/tan Φ at half the steps, keeping one node of two.
//!
//! Each node links to the nodes at offsets (Δi, Δj) with |Δi|, |Δj| ≤ K and Δi·Δj ≤ 0 (the
//! forward cone is exactly Δi ≤ 0 ≤ Δj, the backward cone its opposite), by the cheaper of two
//! exact motions when they are feasible:
//! - the constant-bearing spiral (a straight line in (ρ, ψ); bearing φ with tan φ = Δψ/(−Δρ)
//!   going in), feasible iff φ ∈ [φ−, φ+] (1e-12 relative slack for the boundary spirals);
//! - the straight chord, feasible iff the bearing at its inner end is in [φ−, φ+] (|φ| grows
//!   monotonically along a forward line and keeps its sign).
//!
//! Going in is forward and costs the length; going out is the same curve driven backward and
//! costs Q times its length. Rotations in place are free, so any chain of edges is a feasible
//! path and every value is an upper bound. By rotation and scale invariance an edge's cost is
//! e^ρ (of the node it leaves) times a unit cost that depends on the offset only, so the edges
//! are implicit: one table of offsets serves every node.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::f64::consts::{PI, TAU};

use super::cone::Cone;

/// Resolution and extent of the lattice (unit frame: landmark at the origin, start at (1, 0)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LatticeParams {
    /// Number of steps per turn N along each spiral coordinate (h = 2π/N).
    pub n_psi: usize,
    /// Smallest radius covered (unit frame, in (0, 1)).
    pub r_min: f64,
    /// Largest radius covered (unit frame, > 1).
    pub r_max: f64,
    /// Largest index offset K of an edge along each spiral coordinate.
    pub max_offset: usize,
}

impl Default for LatticeParams {
    /// N = 360, r ∈ [0.02, 4], K = 16.
    fn default() -> LatticeParams {
        LatticeParams {
            n_psi: 360,
            r_min: 0.02,
            r_max: 4.0,
            max_offset: 16,
        }
    }
}

/// One edge of the implicit neighbourhood: index offsets (row m = i − j, and i) and the
/// unit-scale cost (multiply by e^ρ of the node the edge leaves).
#[derive(Clone, Copy, Debug)]
struct Offset {
    d_row: i64,
    d_col: i64,
    unit_cost: f64,
}

/// The lattice of one (φ−, φ+, Q): geometry and the implicit edge table.
#[derive(Clone, Debug)]
pub struct Lattice {
    cone: Cone,
    q: f64,
    params: LatticeParams,
    /// Step h of both spiral coordinates (radians).
    step: f64,
    /// Row (m = i − j) of storage row 0.
    first_row: i64,
    rows: usize,
    /// e^ρ of each storage row.
    scale: Vec<f64>,
    edges: Vec<Offset>,
}

impl Lattice {
    /// Builds the lattice for the bearing limits `fov_min` < 0 < `fov_max` (radians) and the
    /// backward penalty `q` ≥ 1 (`f64::INFINITY` forbids backward motion).
    ///
    /// # Panics
    /// On limits outside −π/2 < fov_min < 0 < fov_max < π/2, q < 1, or parameters with
    /// n_psi < 8, max_offset = 0 or not r_min < 1 < r_max.
    pub fn new(fov_min: f64, fov_max: f64, q: f64, params: &LatticeParams) -> Lattice {
        let cone = Cone::new(fov_min, fov_max);
        assert!(q >= 1.0, "oracle lattice: q must be >= 1, got {q}");
        assert!(
            params.n_psi >= 8
                && params.max_offset >= 1
                && 0.0 < params.r_min
                && params.r_min < 1.0
                && params.r_max > 1.0,
            "oracle lattice: invalid parameters {params:?}"
        );
        let step = TAU / params.n_psi as f64;
        let rho_step = step / (cone.slope_plus() + cone.slope_minus());
        let first_row = (params.r_min.ln() / rho_step).ceil() as i64;
        let last_row = (params.r_max.ln() / rho_step).floor() as i64;
        let rows = (last_row - first_row + 1) as usize;
        let scale = (0..rows)
            .map(|row| ((row as i64 + first_row) as f64 * rho_step).exp())
            .collect();
        let k = params.max_offset as i64;
        let mut edges = Vec::new();
        for di in -k..=0 {
            for dj in 0..=k {
                if di == 0 && dj == 0 {
                    continue;
                }
                let (d_rho, d_psi) = cone.log_polar(di as f64 * step, dj as f64 * step);
                if let Some(unit) = inward_unit_cost(&cone, d_rho, d_psi) {
                    edges.push(Offset {
                        d_row: di - dj,
                        d_col: di,
                        unit_cost: unit,
                    });
                    edges.push(Offset {
                        d_row: dj - di,
                        d_col: -di,
                        unit_cost: q * (-d_rho).exp() * unit,
                    });
                }
            }
        }
        Lattice {
            cone,
            q,
            params: *params,
            step,
            first_row,
            rows,
            scale,
            edges,
        }
    }

    /// Number of nodes.
    pub fn nodes(&self) -> usize {
        self.rows * self.params.n_psi
    }

    /// Number of directed edges (implicit: the offsets of every node whose neighbour stays
    /// inside the radial range).
    pub fn edges(&self) -> usize {
        self.edges
            .iter()
            .map(|e| {
                (self.rows.saturating_sub(e.d_row.unsigned_abs() as usize)) * self.params.n_psi
            })
            .sum()
    }

    /// The radial step between rows (log-radius).
    pub fn rho_step(&self) -> f64 {
        self.step / (self.cone.slope_plus() + self.cone.slope_minus())
    }

    /// Runs Dijkstra from the start node (1, 0) and returns the cost of every node.
    pub fn solve(&self) -> LatticeCosts<'_> {
        let n = self.params.n_psi as i64;
        let mut cost = vec![f64::INFINITY; self.nodes()];
        let start = self.node(-self.first_row, 0);
        cost[start] = 0.0;
        let mut heap = BinaryHeap::new();
        heap.push(Reverse((0.0_f64.to_bits(), start as u32)));
        while let Some(Reverse((bits, node))) = heap.pop() {
            let here = f64::from_bits(bits);
            let node = node as usize;
            if here > cost[node] {
                continue;
            }
            let row = (node / self.params.n_psi) as i64;
            let col = (node % self.params.n_psi) as i64;
            let scale = self.scale[row as usize];
            for edge in &self.edges {
                let next_row = row + edge.d_row;
                if next_row < 0 || next_row >= self.rows as i64 {
                    continue;
                }
                let next = self.node(next_row, (col + edge.d_col).rem_euclid(n));
                let candidate = here + scale * edge.unit_cost;
                if candidate < cost[next] {
                    cost[next] = candidate;
                    heap.push(Reverse((candidate.to_bits(), next as u32)));
                }
            }
        }
        LatticeCosts {
            lattice: self,
            cost,
        }
    }

    /// Cost of the cheaper of the two paths made of two boundary spirals from the point with
    /// spiral coordinates `from` to the point `to` (unit frame): along S+ (a constant) to
    /// (a_from, b_to) then along S− (b constant), or along S− to (a_to, b_from) then along S+.
    /// Each leg is driven forward when it goes in and backward (×Q) when it goes out, so both
    /// are always feasible.
    fn two_spirals(&self, from: [f64; 2], to: [f64; 2]) -> f64 {
        let cone = &self.cone;
        let radius = |a: f64, b: f64| cone.log_polar(a, b).0.exp();
        let leg = |r_from: f64, r_to: f64, cos_phi: f64| {
            let length = (r_to - r_from).abs() / cos_phi;
            if r_to > r_from {
                self.q * length
            } else {
                length
            }
        };
        let (cos_plus, cos_minus) = (cone.phi_plus.cos(), cone.phi_minus.cos());
        let (r_from, r_to) = (radius(from[0], from[1]), radius(to[0], to[1]));
        let r_plus_first = radius(from[0], to[1]);
        let r_minus_first = radius(to[0], from[1]);
        let plus_first = leg(r_from, r_plus_first, cos_plus) + leg(r_plus_first, r_to, cos_minus);
        let minus_first =
            leg(r_from, r_minus_first, cos_minus) + leg(r_minus_first, r_to, cos_plus);
        plus_first.min(minus_first)
    }

    /// Storage index of the node in storage row `row` with i ≡ `col` (mod N).
    fn node(&self, row: i64, col: i64) -> usize {
        row as usize * self.params.n_psi + col as usize
    }
}

/// Dijkstra's costs on a [`Lattice`], from the start (1, 0).
#[derive(Clone, Debug)]
pub struct LatticeCosts<'a> {
    lattice: &'a Lattice,
    cost: Vec<f64>,
}

impl LatticeCosts<'_> {
    /// Upper bound on the optimal cost from (1, 0) to `goal` (unit frame, landmark at the
    /// origin): the cheapest lattice cost of a node plus an exact feasible final motion from
    /// it to the goal, either
    /// - one constant-bearing spiral or chord, from the nodes whose spiral coordinates are both
    ///   within K + 1 steps of the goal's, or
    /// - two boundary spirals (S+ then S−, or S− then S+, each forward or backward), from the
    ///   nodes within K + 1 steps of one of the goal's two spiral lines, at any depth.
    ///
    /// The second kind removes the lattice's first-order error where the optimum reaches the
    /// goal along a boundary spiral that is not a lattice line. `f64::INFINITY` when the goal
    /// is outside [r_min, r_max].
    pub fn cost_to(&self, goal: [f64; 2]) -> f64 {
        let lattice = self.lattice;
        let cone = &lattice.cone;
        let r = goal[0].hypot(goal[1]);
        if (goal[0] - 1.0).hypot(goal[1]) == 0.0 {
            return 0.0;
        }
        if !(lattice.params.r_min..=lattice.params.r_max).contains(&r) {
            return f64::INFINITY;
        }
        let rho = r.ln();
        let psi = goal[1].atan2(goal[0]);
        let a_goal = psi + cone.slope_plus() * rho;
        let b_goal = psi - cone.slope_minus() * rho;
        let centre_i = (a_goal / lattice.step).round() as i64;
        let centre_j = (b_goal / lattice.step).round() as i64;
        let reach = lattice.params.max_offset as i64 + 1;
        let n = lattice.params.n_psi as i64;
        let mut best = f64::INFINITY;
        for i in centre_i - reach..=centre_i + reach {
            for j in centre_j - reach..=centre_j + reach {
                let row = i - j - lattice.first_row;
                if row < 0 || row >= lattice.rows as i64 {
                    continue;
                }
                let at = self.cost[lattice.node(row, i.rem_euclid(n))];
                if !at.is_finite() {
                    continue;
                }
                let (node_rho, node_psi) =
                    cone.log_polar(i as f64 * lattice.step, j as f64 * lattice.step);
                let d_psi = wrap(psi - node_psi);
                let d_rho = rho - node_rho;
                let last = if d_rho < 0.0 {
                    inward_unit_cost(cone, d_rho, d_psi).map(|u| node_rho.exp() * u)
                } else if d_rho > 0.0 {
                    inward_unit_cost(cone, -d_rho, -d_psi).map(|u| lattice.q * r * u)
                } else {
                    None
                };
                if let Some(last) = last {
                    best = best.min(at + last);
                }
            }
        }
        let strip_node = |i: i64, j: i64| {
            let row = i - j - lattice.first_row;
            (0..lattice.rows as i64)
                .contains(&row)
                .then_some((i, j, row))
        };
        let rows = lattice.rows as i64;
        let along_plus = (centre_i - reach..=centre_i + reach).flat_map(|i| {
            (0..rows).filter_map(move |row| strip_node(i, i - lattice.first_row - row))
        });
        let along_minus = (centre_j - reach..=centre_j + reach).flat_map(|j| {
            (0..rows).filter_map(move |row| strip_node(j + lattice.first_row + row, j))
        });
        for (i, j, row) in along_plus.chain(along_minus) {
            let at = self.cost[lattice.node(row, i.rem_euclid(n))];
            if !at.is_finite() || at >= best {
                continue;
            }
            for turn in [-TAU, 0.0, TAU] {
                let node = [
                    i as f64 * lattice.step + turn,
                    j as f64 * lattice.step + turn,
                ];
                best = best.min(at + lattice.two_spirals(node, [a_goal, b_goal]));
            }
        }
        best
    }
}

/// Upper bounds on the optimal cost from (1, 0) to each goal (unit frame: landmark at the
/// origin, start at (1, 0); goal headings free) for the bearing limits `fov_min` < 0 <
/// `fov_max` (radians) and backward penalty `q` ≥ 1: one lattice build and one Dijkstra for
/// all goals (see [`LatticeCosts::cost_to`]).
///
/// # Panics
/// On invalid limits, q or parameters (see [`Lattice::new`]).
pub fn lattice_costs(
    fov_min: f64,
    fov_max: f64,
    q: f64,
    goals: &[[f64; 2]],
    params: &LatticeParams,
) -> Vec<f64> {
    let lattice = Lattice::new(fov_min, fov_max, q, params);
    let costs = lattice.solve();
    goals.iter().map(|goal| costs.cost_to(*goal)).collect()
}

/// Length of the cheapest exact forward motion from (1, 0) to the point at log-radius
/// `d_rho` < 0 and polar angle `d_psi` (|d_psi| < π): the constant-bearing spiral or the
/// straight chord, whichever is feasible and shorter; `None` when neither is.
fn inward_unit_cost(cone: &Cone, d_rho: f64, d_psi: f64) -> Option<f64> {
    let r = d_rho.exp();
    let tan_phi = d_psi / -d_rho;
    let slack = 1.0 + 1e-12;
    let spiral = (-cone.phi_minus.tan() * slack >= -tan_phi
        && tan_phi <= cone.slope_plus() * slack)
        .then(|| (1.0 - r) * tan_phi.hypot(1.0));
    let end = [r * d_psi.cos(), r * d_psi.sin()];
    let chord = [end[0] - 1.0, end[1]];
    let to_landmark = [-end[0], -end[1]];
    let phi_end = (chord[0] * to_landmark[1] - chord[1] * to_landmark[0])
        .atan2(chord[0] * to_landmark[0] + chord[1] * to_landmark[1]);
    let line = cone.admits(phi_end).then(|| chord[0].hypot(chord[1]));
    match (spiral, line) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    }
}

/// `angle` wrapped to (−π, π].
fn wrap(angle: f64) -> f64 {
    let wrapped = angle.rem_euclid(TAU);
    if wrapped > PI { wrapped - TAU } else { wrapped }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn coarse() -> LatticeParams {
        LatticeParams {
            n_psi: 180,
            r_min: 0.05,
            r_max: 3.0,
            max_offset: 6,
        }
    }

    #[test]
    fn the_start_costs_nothing() {
        let costs = lattice_costs(-0.5, 0.5, 1.0, &[[1.0, 0.0]], &coarse());
        assert_eq!(costs, vec![0.0]);
    }

    #[test]
    fn radial_goals_cost_the_radial_distance_times_q_outward() {
        let q = 2.5;
        let costs = lattice_costs(-0.5, 0.5, q, &[[0.3, 0.0], [2.0, 0.0]], &coarse());
        assert!((costs[0] - 0.7).abs() < 1e-12, "{}", costs[0]);
        assert!((costs[1] - q).abs() < 1e-12, "{}", costs[1]);
    }

    #[test]
    fn costs_never_beat_the_radial_lower_bound() {
        let q = 2.0;
        let goals: Vec<[f64; 2]> = (0..40)
            .map(|i| {
                let r = 0.1 + 0.07 * i as f64;
                let beta = 0.37 * i as f64;
                [r * beta.cos(), r * beta.sin()]
            })
            .collect();
        let costs = lattice_costs(-0.6, 0.4, q, &goals, &coarse());
        for (goal, cost) in goals.iter().zip(&costs) {
            let r = goal[0].hypot(goal[1]);
            let bound = (1.0 - r).max(0.0) + q * (r - 1.0).max(0.0);
            assert!(
                cost.is_finite() && *cost >= bound - 1e-12,
                "{goal:?}: {cost}"
            );
        }
    }

    #[test]
    fn goals_outside_the_radial_range_are_unreachable() {
        let costs = lattice_costs(-0.5, 0.5, 1.0, &[[0.01, 0.0], [5.0, 0.0]], &coarse());
        assert!(costs.iter().all(|c| c.is_infinite()));
    }

    #[test]
    fn edges_are_feasible_only_inside_the_cone() {
        let cone = Cone::new(-0.3, 0.6);
        let d_rho = -0.1;
        assert!(inward_unit_cost(&cone, d_rho, 0.1 * 0.6f64.tan() * 0.999).is_some());
        assert!(inward_unit_cost(&cone, d_rho, 0.1 * 0.6f64.tan() * 1.001).is_none());
        assert!(inward_unit_cost(&cone, d_rho, -0.1 * 0.3f64.tan() * 1.001).is_none());
    }
}
