//! Property tests (issue 3 item 3): every path returned by `synthesis::shortest` for a random
//! query (random landmark, start, goal, headings inside the field of view, symmetric or
//! asymmetric field of view, Q), sampled every 1 mm and 1°, passes the independent checker
//! (`vigil_planner::check`): nonholonomic constraint, bearing inside [φ−, φ+] (1e-9),
//! continuity, range r ≥ r_min, start and goal reached (1e-9); and its reported cost equals
//! the cost the checker recomputes from the samples.

use proptest::prelude::*;
use vigil_planner::check::{Expectation, Tolerance, check};
use vigil_planner::synthesis::{DEFAULT_R_MIN_FRACTION, Fov, Pose, Query, shortest};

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

fn queries() -> impl Strategy<Value = Query> {
    (
        (-5.0..5.0f64, -5.0..5.0f64),
        (5.0..80.0f64, 5.0..80.0f64, any::<bool>()),
        (0.3..4.0f64, -3.2..3.2f64, 0.0..1.0f64),
        (0.1..6.0f64, -3.2..3.2f64, 0.0..1.0f64),
        prop_oneof![Just(1.0), 1.0..6.0f64],
    )
        .prop_map(|(landmark, fov, start, goal, q)| {
            let landmark = [landmark.0, landmark.1];
            let (a, b) = (fov.0.to_radians(), fov.1.to_radians());
            let (min, max) = if fov.2 { (-a, a) } else { (-a, b) };
            let fov = Fov::new(min, max).unwrap();
            let bearing = |u: f64| min + u * (max - min);
            Query::new(
                pose_seeing(landmark, start.0, start.1, bearing(start.2)),
                pose_seeing(landmark, goal.0, goal.1, bearing(goal.2)),
                landmark,
                fov,
                q,
            )
        })
}

fn expectation(query: &Query) -> Expectation {
    let distance = |p: Pose| (p.x - query.landmark[0]).hypot(p.y - query.landmark[1]);
    let r_min = DEFAULT_R_MIN_FRACTION * distance(query.start).min(distance(query.goal));
    Expectation {
        start: [query.start.x, query.start.y, query.start.theta],
        goal: [query.goal.x, query.goal.y, query.goal.theta],
        landmark: query.landmark,
        fov_min: query.fov.min,
        fov_max: query.fov.max,
        q: query.q,
        r_min: Some(r_min),
        r_max: None,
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
    let report = check(&rows_of(&path), &expectation(&query));
    assert!(
        report.is_valid(),
        "{}: {:?}",
        path.word(),
        &report.violations[..report.violations.len().min(3)]
    );
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: cases(),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn every_synthesised_path_passes_the_independent_checker(query in queries()) {
        let path = shortest(&query).map_err(|e| TestCaseError::fail(format!("{e}")))?;
        let rows = rows_of(&path);
        let report = check(&rows, &expectation(&query));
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
