//! The checker accepts exact samplings of feasible motions and names each kind of defect.

use super::*;

const LANDMARK: [f64; 2] = [0.5, -0.25];

fn bearing(x: f64, y: f64, theta: f64) -> f64 {
    wrap((LANDMARK[1] - y).atan2(LANDMARK[0] - x) - theta)
}

/// A constant-bearing spiral about [`LANDMARK`] driven forward from radius `r0` at polar angle
/// `psi0` down to radius `r1`, `n` + 1 samples.
fn spiral(r0: f64, psi0: f64, phi: f64, r1: f64, n: usize) -> Vec<[f64; 5]> {
    (0..=n)
        .map(|i| {
            let r = r0 + (r1 - r0) * i as f64 / n as f64;
            let psi = psi0 + phi.tan() * (r0 / r).ln();
            let (x, y) = (LANDMARK[0] + r * psi.cos(), LANDMARK[1] + r * psi.sin());
            let theta = wrap(psi + PI - phi);
            [x, y, theta, bearing(x, y, theta), 1.0]
        })
        .collect()
}

/// The heading that faces the landmark from (x, y).
fn toward(x: f64, y: f64) -> f64 {
    (LANDMARK[1] - y).atan2(LANDMARK[0] - x)
}

/// A straight segment from `from` along heading `theta`, driven in direction `dir`.
fn line(from: [f64; 2], theta: f64, dir: f64, length: f64, n: usize) -> Vec<[f64; 5]> {
    (0..=n)
        .map(|i| {
            let s = dir * length * i as f64 / n as f64;
            let (x, y) = (from[0] + s * theta.cos(), from[1] + s * theta.sin());
            [x, y, theta, bearing(x, y, theta), dir]
        })
        .collect()
}

fn expectation(samples: &[[f64; 5]], q: f64) -> Expectation {
    let (a, b) = (samples[0], samples[samples.len() - 1]);
    Expectation {
        start: [a[0], a[1], a[2]],
        goal: [b[0], b[1], b[2]],
        landmark: LANDMARK,
        fov_min: -0.6,
        fov_max: 0.6,
        q,
        r_min: Some(0.1),
        r_max: None,
        max_ds: 1e-3,
        max_dtheta: 1f64.to_radians(),
        tolerance: Tolerance::default(),
    }
}

#[test]
fn an_exact_spiral_passes_and_its_cost_is_its_length() {
    let phi = 0.6;
    let samples = spiral(1.0, 0.3, phi, 0.4, 800);
    let report = check(&samples, &expectation(&samples, 2.0));
    assert!(report.is_valid(), "{:?}", report.violations);
    let exact = 0.6 / phi.cos();
    assert!(
        (report.cost - exact).abs() < 1e-9 * exact,
        "{} vs {exact}",
        report.cost
    );
}

#[test]
fn a_backward_line_costs_q_times_its_length() {
    let samples = line([1.0, 0.2], toward(1.0, 0.2), -1.0, 0.5, 600);
    let report = check(&samples, &expectation(&samples, 2.5));
    assert!(report.is_valid(), "{:?}", report.violations);
    assert!((report.cost - 1.25).abs() < 1e-12 && (report.length - 0.5).abs() < 1e-12);
}

#[test]
fn a_rotation_in_place_between_motions_passes() {
    let phi = 0.6;
    let mut samples = spiral(1.0, 0.3, phi, 0.9, 200);
    let apex = samples[samples.len() - 1];
    let turn = 1.2;
    for i in 1..=80 {
        let theta = wrap(apex[2] + turn * i as f64 / 80.0);
        samples.push([
            apex[0],
            apex[1],
            theta,
            bearing(apex[0], apex[1], theta),
            0.0,
        ]);
    }
    let heading = samples[samples.len() - 1][2];
    samples.extend(
        line([apex[0], apex[1]], heading, -1.0, 0.05, 100)
            .into_iter()
            .skip(1),
    );
    let report = check(&samples, &expectation(&samples, 1.0));
    assert!(report.is_valid(), "{:?}", report.violations);
}

#[test]
fn a_sideways_step_violates_the_nonholonomic_constraint() {
    let mut samples = line([1.0, 0.2], toward(1.0, 0.2), 1.0, 0.1, 200);
    samples[100][1] += 1e-5;
    samples[100][3] = bearing(samples[100][0], samples[100][1], samples[100][2]);
    let report = check(&samples, &expectation(&samples, 1.0));
    assert!(matches!(
        report.violations[0],
        Violation::Sideways { index: 99, .. }
    ));
}

#[test]
fn a_bearing_outside_the_fov_is_reported_with_its_index() {
    let samples = spiral(1.0, 0.3, 0.7, 0.8, 300);
    let report = check(&samples, &expectation(&samples, 1.0));
    assert!(matches!(
        report.violations[0],
        Violation::BearingOutsideFov { index: 0, .. }
    ));
    assert_eq!(report.violations.len(), samples.len());
}

#[test]
fn a_misreported_bearing_is_reported() {
    let mut samples = line([1.0, 0.2], toward(1.0, 0.2), 1.0, 0.1, 200);
    samples[7][3] += 1e-6;
    let report = check(&samples, &expectation(&samples, 1.0));
    assert!(matches!(
        report.violations[..],
        [Violation::BearingMismatch { index: 7, .. }]
    ));
}

#[test]
fn a_gap_between_samples_is_a_jump() {
    let mut samples = line([1.0, 0.2], toward(1.0, 0.2), 1.0, 0.1, 200);
    samples.remove(50);
    samples.remove(50);
    let report = check(&samples, &expectation(&samples, 1.0));
    assert!(matches!(
        report.violations[..],
        [Violation::PositionJump { index: 49, .. }]
    ));
}

#[test]
fn a_motion_labelled_with_the_wrong_direction_is_reported() {
    let mut samples = line([1.0, 0.2], toward(1.0, 0.2), 1.0, 0.1, 200);
    for sample in &mut samples[20..30] {
        sample[4] = -1.0;
    }
    let report = check(&samples, &expectation(&samples, 1.0));
    assert_eq!(report.violations.len(), 9);
    assert!(matches!(
        report.violations[0],
        Violation::WrongDirection {
            index: 20,
            motion: 1,
            ..
        }
    ));
}

#[test]
fn a_path_that_stops_short_misses_the_goal() {
    let samples = line([1.0, 0.2], toward(1.0, 0.2), 1.0, 0.1, 200);
    let mut expected = expectation(&samples, 1.0);
    expected.goal[0] -= 1e-6;
    let report = check(&samples, &expected);
    assert!(matches!(
        report.violations[..],
        [Violation::GoalMissed { .. }]
    ));
}

#[test]
fn coming_closer_than_r_min_is_out_of_range() {
    let samples = line([1.0, 0.2], toward(1.0, 0.2), 1.0, 0.6, 600);
    let mut expected = expectation(&samples, 1.0);
    expected.r_min = Some(0.1);
    expected.max_ds = 1.0;
    let distance = (LANDMARK[0] - 1.0).hypot(LANDMARK[1] - 0.2);
    let report = check(&samples, &expected);
    let closer = samples
        .iter()
        .filter(|s| (LANDMARK[0] - s[0]).hypot(LANDMARK[1] - s[1]) < 0.1 - 1e-9)
        .count();
    assert!(distance - 0.6 < 0.1 && closer > 0);
    assert_eq!(report.violations.len(), closer);
    assert!(
        report
            .violations
            .iter()
            .all(|v| matches!(v, Violation::OutOfRange { .. }))
    );
}

#[test]
fn no_samples_is_an_empty_path() {
    let expected = expectation(&[[0.0; 5]], 1.0);
    assert_eq!(check(&[], &expected).violations, vec![Violation::Empty]);
}
