//! The oracle's two halves agree with each other: the direct family optimiser never exceeds
//! the lattice's upper bound, and the lattice stays within its resolution of it.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vigil_planner_verify::oracle::{LatticeParams, direct_cost, lattice_costs};

/// `count` goals of the unit frame, log-uniform in r ∈ [0.15, 3], uniform in polar angle.
fn random_goals(seed: u64, count: usize) -> Vec<[f64; 2]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..count)
        .map(|_| {
            let r = rng.random_range(0.15f64.ln()..3.0f64.ln()).exp();
            let beta = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
            [r * beta.cos(), r * beta.sin()]
        })
        .collect()
}

fn check_agreement(fov_deg: (f64, f64), q: f64, seed: u64) {
    let (lo, hi) = (fov_deg.0.to_radians(), fov_deg.1.to_radians());
    let goals = random_goals(seed, 60);
    let lattice = lattice_costs(lo, hi, q, &goals, &LatticeParams::default());
    let mut gaps = Vec::new();
    for (goal, bound) in goals.iter().zip(&lattice) {
        let direct = direct_cost(lo, hi, q, *goal);
        assert!(
            direct <= bound + 1e-9,
            "fov {fov_deg:?}, q {q}, goal {goal:?}: direct {direct} above lattice {bound}"
        );
        gaps.push((bound - direct) / direct);
    }
    gaps.sort_by(f64::total_cmp);
    let median = gaps[gaps.len() / 2];
    assert!(median < 1e-4, "fov {fov_deg:?}, q {q}: median gap {median}");
}

#[test]
fn direct_is_below_the_lattice_and_close_to_it_symmetric_q1() {
    check_agreement((-30.0, 30.0), 1.0, 1);
}

#[test]
fn direct_is_below_the_lattice_and_close_to_it_large_q_wide_fov() {
    check_agreement((-60.0, 60.0), 5.0, 2);
}

#[test]
fn direct_is_below_the_lattice_and_close_to_it_asymmetric() {
    check_agreement((-20.0, 35.0), 2.3, 3);
}
