//! Degenerate and invalid queries: each gives a valid path or an error naming the field.

mod synthesis_support;

use std::f64::consts::PI;
use synthesis_support::{assert_feasible, core_signature, deg, unit_query};
use vigil_planner::synthesis::{Fov, Optimality, Pose, Query, SynthesisError, shortest};
use vigil_planner_verify::oracle::direct_cost;

fn fov30() -> Fov {
    Fov::symmetric(deg(30.0))
}

fn error_of(query: &Query) -> String {
    shortest(query).unwrap_err().to_string()
}

#[test]
fn start_equal_to_goal_is_an_empty_path() {
    let query = unit_query(fov30(), 2.0, 1.0, 0.0);
    let path = shortest(&query).unwrap();
    assert_eq!(path.word(), "");
    assert_eq!(path.cost(), 0.0);
    assert_eq!(
        path.sample(0.01, 0.01).len(),
        1,
        "the single pose is still a sample"
    );
}

#[test]
fn same_place_with_another_heading_is_one_rotation() {
    let mut query = unit_query(fov30(), 2.0, 1.0, 0.0);
    query.goal.theta = PI + deg(20.0);
    let path = shortest(&query).unwrap();
    assert_eq!(path.word(), "R");
    assert_eq!(path.cost(), 0.0);
    assert_feasible(&path, &query, 1e-3);
}

#[test]
fn points_at_the_landmark_are_refused_by_name() {
    let mut query = unit_query(fov30(), 1.0, 1.0, 1.0);
    query.goal = Pose::new(0.0, 0.0, 0.0);
    assert_eq!(
        shortest(&query).unwrap_err(),
        SynthesisError::AtLandmark { field: "goal" }
    );
    assert!(error_of(&query).starts_with("goal: the point coincides with the landmark"));
    let mut query = unit_query(fov30(), 1.0, 1.0, 1.0);
    query.landmark = [1.0, 0.0];
    assert!(error_of(&query).starts_with("start: "));
}

#[test]
fn non_finite_numbers_are_refused_by_field() {
    let base = unit_query(fov30(), 1.0, 2.0, 1.0);
    type Spoil = Box<dyn Fn(&mut Query)>;
    let cases: [(&str, Spoil); 5] = [
        ("start.x", Box::new(|q| q.start.x = f64::NAN)),
        ("goal.theta", Box::new(|q| q.goal.theta = f64::INFINITY)),
        ("landmark.y", Box::new(|q| q.landmark[1] = f64::NAN)),
        ("q", Box::new(|q| q.q = f64::NAN)),
        ("r_min", Box::new(|q| q.r_min = Some(f64::NAN))),
    ];
    for (field, spoil) in cases {
        let mut query = base;
        spoil(&mut query);
        let message = error_of(&query);
        assert!(message.starts_with(&format!("{field}: ")), "{message}");
        assert!(message.contains("not a finite number"), "{message}");
    }
}

#[test]
fn invalid_fov_and_q_are_refused() {
    assert!(
        Fov::new(deg(10.0), deg(30.0))
            .unwrap_err()
            .to_string()
            .starts_with("fov: ")
    );
    assert!(Fov::new(deg(-30.0), deg(95.0)).is_err());
    let mut query = unit_query(fov30(), 1.0, 2.0, 1.0);
    query.fov = Fov::symmetric(deg(90.0));
    assert!(error_of(&query).starts_with("fov: the bounds must satisfy"));
    let query = unit_query(fov30(), 0.5, 2.0, 1.0);
    assert_eq!(
        error_of(&query),
        "q: the backward penalty must be at least 1, got 0.5"
    );
}

#[test]
fn headings_that_lose_the_landmark_are_refused() {
    let mut query = unit_query(fov30(), 1.0, 2.0, 1.0);
    query.start.theta = 0.0; // facing away from the landmark: φ = 180°
    let message = error_of(&query);
    assert!(
        message.starts_with("start.theta: at this heading the landmark's bearing is"),
        "{message}"
    );
    let mut query = unit_query(fov30(), 1.0, 2.0, 1.0);
    query.goal.theta += deg(31.0);
    assert!(error_of(&query).starts_with("goal.theta: "));
    // On the FOV bound itself the heading is accepted.
    let mut query = unit_query(fov30(), 1.0, 2.0, 1.0);
    query.goal.theta -= deg(30.0);
    assert!(shortest(&query).is_ok());
}

#[test]
fn range_limits_are_checked() {
    let mut query = unit_query(fov30(), 1.0, 2.0, 1.0);
    query.r_max = Some(1.5);
    let message = error_of(&query);
    assert!(
        message.starts_with("goal: its distance 2 m to the landmark is outside the sensor range"),
        "{message}"
    );
    query.r_max = Some(0.01);
    query.r_min = Some(0.1);
    assert!(error_of(&query).starts_with("r_max: "));
    query.r_min = Some(-1.0);
    query.r_max = None;
    assert!(error_of(&query).starts_with("r_min: the minimum range must be positive"));
    query.r_min = Some(1.5);
    assert!(error_of(&query).starts_with("start: "));
}

#[test]
fn goals_on_region_boundaries_give_feasible_paths() {
    let phi = deg(30.0);
    let (s, k) = (phi.sin(), phi.tan());
    let boundaries = [
        (0.4f64.sin() / s * (phi - 0.2).sin() / 0.4f64.sin(), 0.2), // lens W1 | W3
        ((-0.5 / k).exp(), 0.5),                                    // P's S+ spiral, W3 | W5
        (0.5, k * (0.5f64.ln() + 4.0 * (1.0 / s).ln())),            // W5 | W6
        (2.0, k * (4.0 * (1.0 / s).ln() - 2f64.ln())),              // W5 | W7
        (1.3, 2.0 * phi + 4.0 * k * (1.0 / s).ln()),                // W8 | W9
        (1.0, PI),                                                  // straight behind
        (0.5, 0.0),                                                 // radial, inward
        (3.0, 0.0),                                                 // radial, outward
        (1.0, 1e-9),                                                // almost the start
    ];
    for (r, beta) in boundaries {
        let query = Query {
            r_min: Some(0.01 * r.min(1.0)),
            ..unit_query(Fov::symmetric(phi), 1.0, r, beta)
        };
        let path = shortest(&query).unwrap();
        assert_feasible(&path, &query, 1e-3);
        let oracle = direct_cost(-phi, phi, 1.0, [r * beta.cos(), r * beta.sin()]);
        assert!(
            path.cost() >= oracle * (1.0 - 1e-7) - 1e-15,
            "r = {r}, β = {beta}"
        );
        if path.optimality() == Optimality::Optimal {
            let (cost, word) = (path.cost(), path.word());
            assert!(
                cost <= oracle * (1.0 + 1e-12) + 1e-15,
                "r = {r}, β = {beta}: {cost} ({word}) vs {oracle}"
            );
        }
    }
}

#[test]
fn behind_the_landmark_the_path_is_epsilon_optimal_and_says_so() {
    let phi = deg(30.0);
    let (r, beta) = (1.5, deg(175.0));
    let infimum = 1.0 + 2.3 * r;
    let mut excess = Vec::new();
    for r_min in [0.001, 0.01, 0.05] {
        let query = Query {
            r_min: Some(r_min),
            ..unit_query(Fov::symmetric(phi), 2.3, r, beta)
        };
        let path = shortest(&query).unwrap();
        let Optimality::EpsilonOptimal {
            r_min: used,
            excess_bound,
        } = path.optimality()
        else {
            panic!("the W9 wedge has no optimum");
        };
        assert_eq!(used, r_min);
        assert!(
            (path.cost() - infimum - excess_bound).abs() < 1e-12,
            "the bound is the cost minus the infimum"
        );
        assert!(
            excess_bound > 0.0 && excess_bound < 10.0 * r_min,
            "excess {excess_bound} for r_min {r_min}"
        );
        assert_feasible(&path, &query, 1e-4);
        excess.push(excess_bound);
    }
    assert!(
        excess.windows(2).all(|w| w[0] < w[1]),
        "a smaller r_min gets closer: {excess:?}"
    );
}

#[test]
fn an_optimum_passing_below_r_min_is_replaced_by_a_pinned_path() {
    // Just inside the W8 region the apex is very deep; with a large r_min the path keeps
    // r ≥ r_min and reports its excess over the unconstrained optimum.
    let phi = deg(30.0);
    let (s, k) = (phi.sin(), phi.tan());
    let beta = 2.0 * phi + 4.0 * k * (1.0 / s).ln() - 0.01;
    let free = Query {
        r_min: Some(1e-9),
        ..unit_query(Fov::symmetric(phi), 1.0, 1.0, beta)
    };
    let free = shortest(&free).unwrap();
    assert_eq!(core_signature(&free), "L> S+> R S-< L<");
    let query = Query {
        r_min: Some(0.05),
        ..unit_query(Fov::symmetric(phi), 1.0, 1.0, beta)
    };
    let pinned = shortest(&query).unwrap();
    let Optimality::EpsilonOptimal { excess_bound, .. } = pinned.optimality() else {
        panic!("expected an ε-optimal path");
    };
    assert!((pinned.cost() - free.cost() - excess_bound).abs() < 1e-12);
    assert_feasible(&pinned, &query, 1e-4);
}

#[test]
fn world_coordinates_far_from_the_origin_work() {
    let query = Query::new(
        Pose::new(1000.0, 2000.0, PI),
        Pose::new(996.0, 2003.0, 0.3),
        [998.0, 2000.5],
        Fov::new(deg(-25.0), deg(40.0)).unwrap(),
        2.0,
    );
    let facing = |p: Pose| Pose {
        theta: (query.landmark[1] - p.y).atan2(query.landmark[0] - p.x),
        ..p
    };
    let query = Query {
        start: facing(query.start),
        goal: facing(query.goal),
        ..query
    };
    if let Ok(path) = shortest(&query) {
        assert_feasible(&path, &query, 1e-3);
    } else {
        panic!("{}", error_of(&query));
    }
}

#[test]
fn rounding_residuals_never_become_motions() {
    // Regression (found by the oracle helper's proptest): the last chatter spiral of this
    // ε-optimal path ends 4e-16 m from the goal; that residual used to become a backward line
    // of random direction, reached by a rotation that swept the landmark out of view.
    let mut query = Query::new(
        Pose::new(-2.781920987100853, -2.42485664666825, 0.8289369952117132),
        Pose::new(1.1916608021352397, 0.0, 3.2536011239438922),
        [0.0, 0.0],
        Fov::new(-0.112008470354099, 0.08726646259971647).unwrap(),
        1.0,
    );
    query.r_min = Some(0.023833216042704795);
    let path = shortest(&query).unwrap();
    assert!(
        path.segments()
            .iter()
            .all(|s| s.kind == vigil_planner::synthesis::Kind::Rotate || s.length > 1e-9)
    );
    assert_feasible(&path, &query, 1e-3);
}

#[test]
fn a_goal_next_to_the_landmark_samples_in_logarithmically_many_steps() {
    // The spiral into r = 1e-6 turns by k ln(1e6) ≈ 8 rad over ~1.2 m: uniform steps small
    // enough for the innermost turn rate would need ~10⁹ samples.
    let query = Query {
        r_min: Some(1e-7),
        ..unit_query(fov30(), 1.0, 1e-6, 1.0)
    };
    let path = shortest(&query).unwrap();
    assert!(
        path.word().contains("S+") || path.word().contains("S-"),
        "{}",
        path.word()
    );
    let samples = path.sample(1e-2, deg(1.0));
    assert!(samples.len() < 2_000, "{} samples", samples.len());
    assert_feasible(&path, &query, 1e-3);
}
