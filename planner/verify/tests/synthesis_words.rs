//! The word families of the synthesis: each is produced somewhere, every returned path is
//! feasible, costs agree with the independent direct oracle, and the invariances of the
//! problem hold (`docs/synthesis.md` §1, §3, §4).

mod synthesis_support;

use std::collections::BTreeSet;
use std::f64::consts::PI;
use synthesis_support::{assert_feasible, core_signature, deg, unit_query};
use vigil_planner::synthesis::{Direction, Fov, Optimality, Pose, Query, shortest};
use vigil_planner_verify::oracle::direct_cost;

/// Goals on a log-polar grid: r ∈ [0.1, 10], β ∈ (−π, π].
fn grid() -> impl Iterator<Item = (f64, f64)> {
    (0..24).flat_map(|i| {
        let r = 10f64.powf(-1.0 + 2.0 * i as f64 / 23.0);
        (0..48).map(move |j| (r, -PI + 2.0 * PI * (j as f64 + 0.5) / 48.0))
    })
}

fn words_of(fov: Fov, q: f64) -> BTreeSet<String> {
    grid()
        .filter_map(|(r, beta)| {
            let path = shortest(&unit_query(fov, q, r, beta)).unwrap();
            (path.optimality() == Optimality::Optimal).then(|| core_signature(&path))
        })
        .collect()
}

#[test]
fn every_q1_family_and_its_mirror_image_is_optimal_somewhere() {
    let words = words_of(Fov::symmetric(deg(30.0)), 1.0);
    for w in [
        "L>", // W1
        "L<", // W2
        "L> S+>",
        "L> S->", // W3 and its mirror
        "S-< L<",
        "S+< L<", // W4
        "S+> R S-<",
        "S-> R S+<", // W5
        "L> S+> R S-<",
        "L> S-> R S+<", // W6
        "S+> R S-< L<",
        "S-> R S+< L<", // W7
        "L> S+> R S-< L<",
        "L> S-> R S+< L<", // W8
    ] {
        assert!(words.contains(w), "{w} never optimal; seen {words:?}");
    }
}

#[test]
fn large_q_replaces_the_backward_spiral_by_a_refracted_line() {
    // Φ = 60°, Q = 5 ≥ −1/cos 2Φ = 2: σ_b ≥ 1, no backward spiral is ever optimal.
    let words = words_of(Fov::symmetric(deg(60.0)), 5.0);
    for w in ["S+> R L<", "L> S+> R L<", "S-> R L<", "L> S-> R L<"] {
        assert!(words.contains(w), "{w} never optimal; seen {words:?}");
    }
    assert!(
        words
            .iter()
            .all(|w| !w.contains("S+<") && !w.contains("S-<")),
        "{words:?}"
    );
}

#[test]
fn asymmetric_fov_produces_the_same_families() {
    let words = words_of(Fov::new(deg(-20.0), deg(35.0)).unwrap(), 2.3);
    for w in [
        "L>",
        "L> S+>",
        "S+> R S-<",
        "L> S+> R S-< L<",
        "S-> R S+< L<",
    ] {
        assert!(words.contains(w), "{w} never optimal; seen {words:?}");
    }
}

#[test]
fn every_returned_path_is_feasible_when_sampled_every_millimetre() {
    for (fov, q) in [
        (Fov::symmetric(deg(30.0)), 1.0),
        (Fov::symmetric(deg(60.0)), 5.0),
        (Fov::new(deg(-20.0), deg(35.0)).unwrap(), 2.3),
    ] {
        for (r, beta) in grid().step_by(7) {
            let query = unit_query(fov, q, r, beta);
            let path = shortest(&query).unwrap();
            let r_min = 0.01 * r.min(1.0);
            assert_feasible(
                &path,
                &Query {
                    r_min: Some(r_min),
                    ..query
                },
                1e-3,
            );
        }
    }
}

#[test]
fn optimal_costs_agree_with_the_direct_oracle() {
    let settings = [
        (deg(-30.0), deg(30.0), 1.0),
        (deg(-45.0), deg(45.0), 2.3),
        (deg(-60.0), deg(60.0), 5.0),
        (deg(-20.0), deg(35.0), 2.3),
        (deg(-5.0), deg(85.0), 3.0),
    ];
    for (min, max, q) in settings {
        let fov = Fov::new(min, max).unwrap();
        for (r, beta) in grid().step_by(37) {
            let path = shortest(&unit_query(fov, q, r, beta)).unwrap();
            let oracle = direct_cost(min, max, q, [r * beta.cos(), r * beta.sin()]);
            if path.optimality() == Optimality::Optimal {
                let gap = (path.cost() - oracle) / oracle;
                assert!(
                    gap < 1e-12,
                    "synthesis above the oracle by {gap:e} at r = {r}, β = {beta}"
                );
                assert!(
                    gap > -1e-7,
                    "oracle above the synthesis by {:e} at r = {r}, β = {beta}",
                    -gap
                );
            } else {
                assert!(
                    path.cost() >= oracle * (1.0 - 1e-12),
                    "ε-optimal path below the infimum"
                );
            }
        }
    }
}

fn mirrored(q: &Query) -> Query {
    let m = |p: Pose| Pose::new(p.x, -p.y, -p.theta);
    Query {
        start: m(q.start),
        goal: m(q.goal),
        landmark: [q.landmark[0], -q.landmark[1]],
        fov: Fov::new(-q.fov.max, -q.fov.min).unwrap(),
        ..*q
    }
}

#[test]
fn mirroring_the_plane_swaps_the_spiral_signs_and_keeps_the_cost() {
    let fov = Fov::new(deg(-25.0), deg(40.0)).unwrap();
    for (r, beta) in grid().step_by(11) {
        let query = unit_query(fov, 2.3, r, beta);
        let (a, b) = (
            shortest(&query).unwrap(),
            shortest(&mirrored(&query)).unwrap(),
        );
        assert!(
            (a.cost() - b.cost()).abs() <= 1e-12 * a.cost(),
            "r = {r}, β = {beta}"
        );
        let swapped = a
            .word()
            .replace("S+", "S?")
            .replace("S-", "S+")
            .replace("S?", "S-");
        if a.optimality() == Optimality::Optimal {
            assert_eq!(swapped, b.word(), "r = {r}, β = {beta}");
        }
    }
}

#[test]
fn rotating_translating_and_scaling_the_query_scales_the_cost() {
    let fov = Fov::symmetric(deg(45.0));
    let (angle, shift, scale) = (2.1f64, [3.0, -7.5], 4.5);
    let transform = |p: Pose| {
        let (s, c) = angle.sin_cos();
        Pose::new(
            shift[0] + scale * (c * p.x - s * p.y),
            shift[1] + scale * (s * p.x + c * p.y),
            p.theta + angle,
        )
    };
    for (r, beta) in grid().step_by(13) {
        let query = unit_query(fov, 1.7, r, beta);
        let moved = Query {
            start: transform(query.start),
            goal: transform(query.goal),
            landmark: shift,
            ..query
        };
        let (a, b) = (shortest(&query).unwrap(), shortest(&moved).unwrap());
        assert!(
            (scale * a.cost() - b.cost()).abs() <= 1e-11 * b.cost(),
            "r = {r}, β = {beta}"
        );
        assert_eq!(a.word(), b.word());
    }
}

#[test]
fn with_q_equal_to_one_reversing_the_query_keeps_the_cost() {
    let fov = Fov::new(deg(-30.0), deg(20.0)).unwrap();
    for (r, beta) in grid().step_by(17) {
        let query = unit_query(fov, 1.0, r, beta);
        let reversed = Query {
            start: query.goal,
            goal: query.start,
            ..query
        };
        let (a, b) = (shortest(&query).unwrap(), shortest(&reversed).unwrap());
        if a.optimality() == Optimality::Optimal && b.optimality() == Optimality::Optimal {
            assert!(
                (b.cost() - a.cost()).abs() <= 1e-11 * a.cost().max(b.cost()),
                "r = {r}, β = {beta}"
            );
        }
    }
}

#[test]
fn a_larger_backward_penalty_never_lengthens_the_backward_part() {
    // For exact optima F₁ + Q₁B₁ ≤ F₂ + Q₁B₂ and F₂ + Q₂B₂ ≤ F₁ + Q₂B₁ give (Q₂ − Q₁)(B₂ − B₁) ≤ 0.
    let fov = Fov::symmetric(deg(50.0));
    let backward = |r: f64, beta: f64, q: f64| {
        let path = shortest(&unit_query(fov, q, r, beta)).unwrap();
        let b: f64 = path
            .segments()
            .iter()
            .filter(|s| s.direction == Direction::Backward)
            .map(|s| s.length)
            .sum();
        (b, path.optimality() == Optimality::Optimal)
    };
    for (r, beta) in grid().step_by(5) {
        let mut previous = f64::INFINITY;
        for q in [1.0, 1.5, 2.3, 3.5, 5.0, 10.0] {
            let (b, optimal) = backward(r, beta, q);
            if !optimal {
                previous = f64::INFINITY;
                continue;
            }
            assert!(
                b <= previous * (1.0 + 1e-9) + 1e-12,
                "r = {r}, β = {beta}, Q = {q}: {b} > {previous}"
            );
            previous = b;
        }
    }
}

#[test]
fn no_path_beats_the_radial_lower_bound() {
    // Forward motion lowers r by at most its length and backward motion raises it by at most
    // its length: cost ≥ (1 − r)⁺ + Q (r − 1)⁺, and cost ≥ |PG| since Q ≥ 1.
    let fov = Fov::new(deg(-40.0), deg(15.0)).unwrap();
    for (r, beta) in grid() {
        let q = 3.0;
        let cost = shortest(&unit_query(fov, q, r, beta)).unwrap().cost();
        let radial = (1.0 - r).max(0.0) + q * (r - 1.0).max(0.0);
        let chord = (1.0 + r * r - 2.0 * r * beta.cos()).sqrt();
        assert!(cost >= radial * (1.0 - 1e-12) && cost >= chord * (1.0 - 1e-12));
    }
}
