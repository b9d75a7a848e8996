//! The synthesis against its independent oracle (`vigil_planner_verify::oracle`, issue 3 item 3):
//! for ≥ 60 random goals per (Φ, Q), the synthesis never costs more than the lattice's upper
//! bound (+1e-6), the median relative gap to the lattice is below 0.05 %, and the direct family
//! optimiser agrees with the synthesis to 1e-9 (relative). Where the synthesis reports an
//! ε-optimal path (behind the landmark, W9 of `docs/synthesis.md` §3) the direct optimiser's value is the
//! infimum, and the synthesis must lie within its own `excess_bound` above it.
//!
//! Run with `--nocapture` to print one table row per (Φ, Q) (the table in docs/oracle.md).

use std::f64::consts::PI;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vigil_planner::synthesis::{Fov, Optimality, Pose, Query, shortest};
use vigil_planner_verify::oracle::{LatticeParams, direct, lattice_costs};

/// Goals of the unit frame (landmark at the origin, start at (1, 0)): r log-uniform in
/// [0.15, 3], polar angle uniform.
fn random_goals(seed: u64, count: usize) -> Vec<[f64; 2]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..count)
        .map(|_| {
            let r = rng.random_range(0.15f64.ln()..3.0f64.ln()).exp();
            let beta = rng.random_range(-PI..PI);
            [r * beta.cos(), r * beta.sin()]
        })
        .collect()
}

/// The synthesis query from (1, 0) to `goal`, both headings facing the landmark (φ = 0).
fn query(goal: [f64; 2], fov: Fov, q: f64) -> Query {
    Query::new(
        Pose::new(1.0, 0.0, PI),
        Pose::new(goal[0], goal[1], (-goal[1]).atan2(-goal[0])),
        [0.0, 0.0],
        fov,
        q,
    )
}

fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

/// Compares the synthesis with both oracles on `count` random goals (see [`compare_goals`]).
fn compare(fov_deg: (f64, f64), q: f64, seed: u64, count: usize) {
    compare_goals(fov_deg, q, &random_goals(seed, count));
}

/// Compares the synthesis with both oracles on `goals`; prints the table row and panics with
/// every disagreement found.
fn compare_goals(fov_deg: (f64, f64), q: f64, goals: &[[f64; 2]]) {
    let count = goals.len();
    let fov = Fov::new(fov_deg.0.to_radians(), fov_deg.1.to_radians()).unwrap();
    let lattice = lattice_costs(fov.min, fov.max, q, goals, &LatticeParams::default());
    let mut failures = Vec::new();
    let mut gaps = Vec::new();
    let mut optimal_gaps = Vec::new();
    let mut worst_direct = 0.0_f64;
    let mut epsilon_optimal = 0;
    for (goal, bound) in goals.iter().zip(&lattice) {
        let path = match shortest(&query(*goal, fov, q)) {
            Ok(path) => path,
            Err(error) => {
                failures.push(format!("goal {goal:?}: synthesis error {error}"));
                continue;
            }
        };
        let cost = path.cost();
        let oracle = direct(fov.min, fov.max, q, *goal);
        let describe = || {
            format!(
                "goal {goal:?} (r {:.4}, β {:.3}°): synthesis {} {cost:.15} ({:?}), direct {:.15} ({:?}, apex {:?}), lattice {bound:.15}",
                goal[0].hypot(goal[1]),
                goal[1].atan2(goal[0]).to_degrees(),
                path.word(),
                path.optimality(),
                oracle.cost,
                oracle.family,
                oracle.apex,
            )
        };
        if cost > bound + 1e-6 {
            failures.push(format!("above the lattice: {}", describe()));
        }
        gaps.push((bound - cost) / cost);
        match path.optimality() {
            Optimality::Optimal => {
                optimal_gaps.push((bound - cost) / cost);
                let relative = (cost - oracle.cost).abs() / oracle.cost;
                worst_direct = worst_direct.max(relative);
                if relative > 1e-9 {
                    failures.push(format!("direct disagrees ({relative:.2e}): {}", describe()));
                }
            }
            Optimality::EpsilonOptimal { excess_bound, .. } => {
                epsilon_optimal += 1;
                let above = cost - oracle.cost;
                if above < -1e-9 * cost || above > excess_bound + 1e-9 * cost {
                    failures.push(format!(
                        "ε-optimal outside [infimum, infimum + {excess_bound:.3e}]: {}",
                        describe()
                    ));
                }
            }
        }
    }
    let max_of = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let min_gap = gaps.iter().copied().fold(f64::INFINITY, f64::min);
    let (max_gap, max_optimal_gap) = (max_of(&gaps), max_of(&optimal_gaps));
    let median_gap = median(&mut gaps);
    println!(
        "| ({:.0}°, {:.0}°) | {q} | {count} | {:.1e} % | {:.4} % | {:.3} % | {:.3} % | {worst_direct:.1e} | {epsilon_optimal} |",
        fov_deg.0,
        fov_deg.1,
        100.0 * min_gap,
        100.0 * median_gap,
        100.0 * max_optimal_gap,
        100.0 * max_gap,
    );
    if median_gap >= 5e-4 && count >= 60 {
        failures.push(format!(
            "median gap to the lattice {median_gap:.3e} ≥ 0.05 %"
        ));
    }
    assert!(
        failures.is_empty(),
        "fov {fov_deg:?}, q {q}: {} finding(s):\n{}",
        failures.len(),
        failures.join("\n")
    );
}

fn compare_all_q(half_angle_deg: f64, seed: u64) {
    for (k, q) in [1.0, 2.3, 5.0].into_iter().enumerate() {
        compare((-half_angle_deg, half_angle_deg), q, seed + k as u64, 60);
    }
}

#[test]
fn synthesis_matches_the_oracle_at_20_degrees() {
    compare_all_q(20.0, 20);
}

#[test]
fn synthesis_matches_the_oracle_at_30_degrees() {
    compare_all_q(30.0, 30);
}

#[test]
fn synthesis_matches_the_oracle_at_45_degrees() {
    compare_all_q(45.0, 45);
}

#[test]
fn synthesis_matches_the_oracle_at_60_degrees() {
    compare_all_q(60.0, 60);
}

#[test]
fn synthesis_matches_the_oracle_for_asymmetric_fields_of_view() {
    compare((-20.0, 35.0), 1.0, 70, 60);
    compare((-20.0, 35.0), 2.3, 71, 60);
    compare((-40.0, 25.0), 1.0, 72, 60);
    compare((-40.0, 25.0), 5.0, 73, 60);
}

/// Goals on and around the region boundaries of `docs/synthesis.md` §3 (Φ = 30°, Q = 1): either side of
/// the W8 | W9 line β_max = 2Φ + 4k ln(1/s), on the start's two spirals, radial, and close to
/// the start.
#[test]
fn synthesis_matches_the_oracle_near_region_boundaries() {
    let phi = 30f64.to_radians();
    let (s, k) = (phi.sin(), phi.tan());
    let beta_max = 2.0 * phi + 4.0 * k * (1.0 / s).ln();
    let mut goals = Vec::new();
    let polar = |r: f64, beta: f64| [r * beta.cos(), r * beta.sin()];
    for r in [0.3, 0.8, 1.5, 2.5] {
        for offset in [-0.5f64, -0.01, 0.01, 0.5] {
            goals.push(polar(r, beta_max + offset.to_radians()));
        }
    }
    for rho in [-0.05f64, -0.5, -1.2] {
        goals.push(polar(rho.exp(), -k * rho));
        goals.push(polar(rho.exp(), k * rho));
        goals.push(polar((-rho).exp(), 0.0));
    }
    for (dr, dbeta) in [(0.01, 0.0), (-0.01, 0.01), (0.005, -0.02), (-0.02, -0.005)] {
        goals.push(polar(1.0 + dr, dbeta));
    }
    compare_goals((-30.0, 30.0), 1.0, &goals);
}

/// World-frame queries (random landmark, distances, directions and headings inside the FOV,
/// symmetric and asymmetric FOVs, Q): the synthesis's cost equals the direct optimiser's
/// unit-frame cost of the rotated and scaled goal times the start's distance to the landmark
/// (1e-9 relative), headings playing no part since rotations in place are free. This checks
/// the synthesis's normalisation (rotation, scale, mirror) against an oracle that has none.
#[test]
fn world_queries_cost_the_unit_frame_optimum_times_the_scale() {
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let mut failures = Vec::new();
    let mut compared = 0;
    for _ in 0..150 {
        let landmark = [rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0)];
        let a: f64 = rng.random_range(10.0f64..70.0).to_radians();
        let b: f64 = rng.random_range(10.0f64..70.0).to_radians();
        let fov = if rng.random_bool(0.5) {
            Fov::symmetric(a)
        } else {
            Fov::new(-a, b).unwrap()
        };
        let q = [1.0, 2.3, 5.0][rng.random_range(0..3)];
        let scale = rng.random_range(0.3..4.0);
        let goal_distance = scale * rng.random_range(0.2f64.ln()..3.0f64.ln()).exp();
        let mut pose = |distance: f64| {
            let around: f64 = rng.random_range(-PI..PI);
            let phi = rng.random_range(fov.min..fov.max);
            let (x, y) = (
                landmark[0] + distance * around.cos(),
                landmark[1] + distance * around.sin(),
            );
            Pose::new(x, y, (landmark[1] - y).atan2(landmark[0] - x) - phi)
        };
        let start = pose(scale);
        let goal = pose(goal_distance);
        let path = shortest(&Query::new(start, goal, landmark, fov, q)).unwrap();
        if path.optimality() != Optimality::Optimal {
            continue;
        }
        compared += 1;
        let psi = (start.y - landmark[1]).atan2(start.x - landmark[0]);
        let (dx, dy) = (goal.x - landmark[0], goal.y - landmark[1]);
        let (c, s) = (psi.cos() / scale, psi.sin() / scale);
        let unit_goal = [c * dx + s * dy, c * dy - s * dx];
        let expected = scale * direct(fov.min, fov.max, q, unit_goal).cost;
        let relative = (path.cost() - expected).abs() / expected;
        if relative > 1e-9 {
            failures.push(format!(
                "{start:?} -> {goal:?}, landmark {landmark:?}, {fov:?}, q {q}: synthesis {} {} vs direct {expected} ({relative:.1e})",
                path.word(),
                path.cost()
            ));
        }
    }
    assert!(compared >= 100, "only {compared} optimal queries");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Extreme unit-frame queries, against the direct optimiser only (the lattice covers
/// r ∈ [0.02, 4] at moderate FOVs): FOV half-angles 1°–88° (symmetric or not), Q from 1 to 1000,
/// goals from r = e⁻⁷ to e⁵, close to the start, or just off the start's ray. The first case
/// is one where the direct optimiser once missed a narrow V basin (φ− = −85.6°) and reported
/// the W9 infimum instead, which the synthesis beat.
#[test]
fn synthesis_matches_the_direct_optimiser_on_extreme_queries() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let mut cases = vec![(
        (-85.649f64.to_radians(), 29.591f64.to_radians()),
        1.0,
        0.9999337410138373,
        2.9558043760410273,
    )];
    for _ in 0..300 {
        let a = rng.random_range(1.0f64..88.0).to_radians();
        let b = rng.random_range(1.0f64..88.0).to_radians();
        let fov = if rng.random_bool(0.5) {
            (-a, a)
        } else {
            (-a, b)
        };
        let q = [1.0, 1.0001, 3.0, 50.0, 1000.0][rng.random_range(0..5)];
        let r = match rng.random_range(0..3) {
            0 => rng.random_range(-7.0f64..5.0).exp(),
            1 => 1.0 + rng.random_range(-1e-3..1e-3),
            _ => rng.random_range(0.2..3.0),
        };
        let beta = if rng.random_bool(0.3) {
            rng.random_range(-1e-3..1e-3)
        } else {
            rng.random_range(-PI..PI)
        };
        cases.push((fov, q, r, beta));
    }
    let mut failures = Vec::new();
    for ((lo, hi), q, r, beta) in cases {
        let goal = [r * beta.cos(), r * beta.sin()];
        let fov = Fov::new(lo, hi).unwrap();
        let path = shortest(&query(goal, fov, q)).unwrap();
        let (cost, oracle) = (path.cost(), direct(lo, hi, q, goal));
        let relative = (cost - oracle.cost) / oracle.cost;
        let agrees = match path.optimality() {
            Optimality::Optimal => relative.abs() <= 1e-9,
            Optimality::EpsilonOptimal { excess_bound, .. } => {
                relative >= -1e-9 && cost - oracle.cost <= excess_bound + 1e-9 * cost
            }
        };
        if !agrees {
            failures.push(format!(
                "fov ({:.3}°, {:.3}°), q {q}, r {r}, β {beta}: synthesis {} {cost} ({:?}), direct {} ({:?}, apex {:?})",
                lo.to_degrees(),
                hi.to_degrees(),
                path.word(),
                path.optimality(),
                oracle.cost,
                oracle.family,
                oracle.apex
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
