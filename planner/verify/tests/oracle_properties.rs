//! Property tests (issue 3 item 3): every path returned by `synthesis::shortest` for a random
//! query (random landmark, start, goal, headings inside the field of view, symmetric or
//! asymmetric field of view, Q), sampled every 1 mm and 1°, passes the independent checker
//! (`vigil_planner_verify::check`): nonholonomic constraint, bearing inside [φ−, φ+] (1e-9),
//! continuity, range (r_min, the default or a random sensor minimum range, ≤ r; and for optimal
//! paths r ≤ the larger of the start's and goal's distances: they go in, then out), start and goal
//! reached (1e-9); and its reported cost equals the cost the checker recomputes from the
//! samples.

use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use vigil_planner::synthesis::{DEFAULT_R_MIN_FRACTION, Fov, Optimality, Pose, Query, shortest};
use vigil_planner_verify::check::{Expectation, Tolerance, check};

const MAX_DS: f64 = 1e-3;
const MAX_DTHETA: f64 = std::f64::consts::PI / 180.0;

/// Relative tolerance on the recomputed cost (the checker's arc estimate from chords and
/// turns is exact on lines and circles; on 1 mm spiral steps it errs by far less).
const COST_TOLERANCE: f64 = 1e-9;

/// A pose at `distance` from `landmark` in direction `around`, with the landmark at bearing
/// `phi` (radians) in the robot frame.
fn pose_seeing(landmark: [f64; 2], distance: f64, around: f64, phi: f64) -> Pose {
    let x = landmark[0] + distance * around.cos();
    let y = landmark[1] + distance * around.sin();
    let to_landmark = (landmark[1] - y).atan2(landmark[0] - x);
    Pose::new(x, y, to_landmark - phi)
}

/// Where the landmark sits in the field of view, as a fraction from φ− (0) to φ+ (1): on
/// a bound or the centre one time in five, anywhere otherwise.
fn fov_fraction() -> impl Strategy<Value = f64> {
    prop_oneof![4 => 0.0..1.0f64, 1 => prop_oneof![Just(0.0), Just(0.5), Just(1.0)]]
}

fn queries() -> impl Strategy<Value = Query> {
    (
        (-5.0..5.0f64, -5.0..5.0f64),
        (5.0..80.0f64, 5.0..80.0f64, any::<bool>()),
        (0.3..4.0f64, -3.2..3.2f64, fov_fraction()),
        (0.1..6.0f64, -3.2..3.2f64, fov_fraction()),
        prop_oneof![Just(1.0), 1.0..6.0f64],
        prop_oneof![Just(None), (0.02..0.9f64).prop_map(Some)],
    )
        .prop_map(|(landmark, fov, start, goal, q, r_min_fraction)| {
            let landmark = [landmark.0, landmark.1];
            let (a, b) = (fov.0.to_radians(), fov.1.to_radians());
            let (min, max) = if fov.2 { (-a, a) } else { (-a, b) };
            let fov = Fov::new(min, max).unwrap();
            let bearing = |u: f64| min + u * (max - min);
            let mut query = Query::new(
                pose_seeing(landmark, start.0, start.1, bearing(start.2)),
                pose_seeing(landmark, goal.0, goal.1, bearing(goal.2)),
                landmark,
                fov,
                q,
            );
            query.r_min = r_min_fraction.map(|f| f * start.0.min(goal.0));
            query
        })
}

/// What the checker expects of the path of `query`: the query's numbers, the sampling
/// density, r ≥ r_min and, for an `optimal` path (in, then out), r ≤ max(r_start, r_goal).
/// ε-optimal paths circle at r_min with small V cores that may poke out beyond both ends.
fn expectation(query: &Query, optimal: bool) -> Expectation {
    let distance = |p: Pose| (p.x - query.landmark[0]).hypot(p.y - query.landmark[1]);
    let (r_start, r_goal) = (distance(query.start), distance(query.goal));
    let r_min = query
        .r_min
        .unwrap_or(DEFAULT_R_MIN_FRACTION * r_start.min(r_goal));
    Expectation {
        start: [query.start.x, query.start.y, query.start.theta],
        goal: [query.goal.x, query.goal.y, query.goal.theta],
        landmark: query.landmark,
        fov_min: query.fov.min,
        fov_max: query.fov.max,
        q: query.q,
        r_min: Some(r_min),
        r_max: optimal.then_some(r_start.max(r_goal)),
        max_ds: MAX_DS,
        max_dtheta: MAX_DTHETA,
        tolerance: Tolerance::default(),
    }
}

/// Number of proptest cases: `ORACLE_PROPTEST_CASES` if set, else 1024.
fn cases() -> u32 {
    std::env::var("ORACLE_PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1024)
}

/// Samples `path` every 1 mm / 1° as checker rows.
fn rows_of(path: &vigil_planner::synthesis::Path) -> Vec<[f64; 5]> {
    path.sample(MAX_DS, MAX_DTHETA)
        .iter()
        .map(|s| [s.x, s.y, s.theta, s.phi, f64::from(s.dir)])
        .collect()
}

/// Regression of a finding of the proptest below (fixed in the synthesis since): on spirals
/// whose curvature sin Φ / r varies a lot along the segment, `Path::sample` spaced samples
/// uniformly in arc length with a count set by the segment's *total* turn, so near the inner
/// end successive samples turned by more than the requested `max_dtheta` (1.41° for 1° on
/// this optimal L S− R S+ L path).
#[test]
fn samples_of_a_w8_path_turn_at_most_max_dtheta() {
    let query = Query::new(
        Pose::new(-1.2888498889748032, 0.8878204691627773, 2.0462898798720475),
        Pose::new(-6.606721794182188, 1.4550029557413218, -0.1909621820763453),
        [-1.9140823907486393, 1.2275063168536526],
        Fov::new(-0.442377204582877, 0.841960932952217).unwrap(),
        1.2207986474573254,
    );
    let path = shortest(&query).unwrap();
    let report = check(&rows_of(&path), &expectation(&query, true));
    assert!(
        report.is_valid(),
        "{}: {:?}",
        path.word(),
        &report.violations[..report.violations.len().min(3)]
    );
}

/// Regression of a finding of the proptest below (fixed in the synthesis since): an ε-optimal path whose goal heading puts the landmark
/// exactly on a FOV bound ends with "R L R": a rotation by 3.03 rad to the heading of a
/// backward line of length 4e-16 m (a rounding residual between the last spiral's end and the
/// goal, whose direction is noise), that line, and a rotation back. The first rotation swept
/// the bearing from φ− = −6.4° through −180°: the landmark left the field of view. Seen in 13
/// of 20 000 random queries (goal bearing on a bound, sensor r_min set), always in this form.
#[test]
fn an_epsilon_optimal_path_keeps_the_landmark_in_view_at_the_goal() {
    let mut query = Query::new(
        Pose::new(-2.781920987100853, -2.42485664666825, 0.8289369952117132),
        Pose::new(1.1916608021352397, 0.0, 3.2536011239438922),
        [0.0, 0.0],
        Fov::new(-0.112008470354099, 0.08726646259971647).unwrap(),
        1.0,
    );
    query.r_min = Some(0.023833216042704795);
    let path = shortest(&query).unwrap();
    let report = check(&rows_of(&path), &expectation(&query, false));
    assert!(
        report.is_valid(),
        "{} ({} violations): {:?}",
        path.word(),
        report.violations.len(),
        &report.violations[..report.violations.len().min(3)]
    );
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: cases(),
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(2026),
        ..ProptestConfig::default()
    })]

    #[test]
    fn every_synthesised_path_passes_the_independent_checker(query in queries()) {
        let path = shortest(&query).map_err(|e| TestCaseError::fail(format!("{e}")))?;
        let rows = rows_of(&path);
        let optimal = path.optimality() == Optimality::Optimal;
        let report = check(&rows, &expectation(&query, optimal));
        prop_assert!(
            report.is_valid(),
            "{} ({} samples): {:?}",
            path.word(),
            rows.len(),
            &report.violations[..report.violations.len().min(5)]
        );
        let relative = (report.cost - path.cost()).abs() / path.cost().max(1e-12);
        prop_assert!(
            relative <= COST_TOLERANCE,
            "{}: reported cost {} vs recomputed {} ({relative:.2e})",
            path.word(),
            path.cost(),
            report.cost
        );
    }
}
