//! Shared helpers of the synthesis tests: unit-frame queries and an independent, sample-based
//! feasibility check (written for these tests; shares nothing with the synthesis code).

#![allow(dead_code)]

use std::f64::consts::PI;
use vigil_planner::synthesis::{Direction, Fov, Path, Pose, Query, Sample};

/// Start (1, 0) facing the landmark at the origin; goal at polar (r, β) facing it too.
pub fn unit_query(fov: Fov, q: f64, r: f64, beta: f64) -> Query {
    let goal = Pose::new(r * beta.cos(), r * beta.sin(), beta + PI);
    Query::new(Pose::new(1.0, 0.0, PI), goal, [0.0, 0.0], fov, q)
}

pub fn deg(d: f64) -> f64 {
    d.to_radians()
}

fn wrap(a: f64) -> f64 {
    let a = a.rem_euclid(2.0 * PI);
    if a > PI { a - 2.0 * PI } else { a }
}

/// The word with directions: `>` forward, `<` backward (rotations bare), e.g. `L> S+> R S-<`.
pub fn signature(path: &Path) -> String {
    let parts: Vec<String> = path
        .segments()
        .iter()
        .map(|s| match s.direction {
            Direction::Forward => format!("{}>", s.symbol()),
            Direction::Backward => format!("{}<", s.symbol()),
            Direction::InPlace => s.symbol().to_string(),
        })
        .collect();
    parts.join(" ")
}

/// The signature without leading and trailing rotations (those only fix the end headings).
pub fn core_signature(path: &Path) -> String {
    let s = signature(path);
    let s = s.strip_prefix("R ").unwrap_or(&s).to_string();
    s.strip_suffix(" R").unwrap_or(&s).to_string()
}

/// Asserts that the path, sampled every `ds` metres and 0.1°, is a feasible motion of the
/// query: starts and ends at its poses, never jumps, respects the nonholonomic constraint
/// and the direction of each sample, keeps the bearing inside the FOV and r ≥ r_min, and
/// that its length and cost agree with the samples.
pub fn assert_feasible(path: &Path, query: &Query, ds: f64) {
    let samples = path.sample(ds, deg(0.1));
    let scale = (query.start.x - query.landmark[0]).hypot(query.start.y - query.landmark[1]);
    let tol = 1e-9 * scale.max(1.0);
    let first = samples[0];
    let last = *samples.last().unwrap();
    let close = |s: Sample, p: Pose| {
        (s.x - p.x).hypot(s.y - p.y) <= tol && wrap(s.theta - p.theta).abs() <= 1e-9
    };
    assert!(
        close(first, query.start),
        "path does not start at the start pose: {first:?}"
    );
    assert!(
        close(last, query.goal),
        "path does not end at the goal pose: {last:?} vs {:?}",
        query.goal
    );
    let r_min = query.r_min.unwrap_or(0.0);
    let (mut length, mut cost) = (0.0, 0.0);
    for (i, s) in samples.iter().enumerate() {
        assert!(
            s.phi >= query.fov.min - 1e-9 && s.phi <= query.fov.max + 1e-9,
            "bearing {}° outside the FOV at sample {i}",
            s.phi.to_degrees()
        );
        let r = (s.x - query.landmark[0]).hypot(s.y - query.landmark[1]);
        assert!(
            r >= r_min * (1.0 - 1e-9),
            "r = {r} below r_min = {r_min} at sample {i}"
        );
        if i == 0 {
            continue;
        }
        let a = samples[i - 1];
        let (dx, dy) = (s.x - a.x, s.y - a.y);
        let step = dx.hypot(dy);
        let turn = wrap(s.theta - a.theta);
        assert!(
            step <= ds * (1.0 + 1e-6) + tol,
            "jump of {step} m at sample {i}"
        );
        assert!(
            turn.abs() <= deg(0.1) + 1e-9,
            "heading jump of {turn} rad at sample {i}"
        );
        if s.dir == 0 {
            assert!(
                step <= tol,
                "a rotation in place moved by {step} m at sample {i}"
            );
            continue;
        }
        let mid = a.theta + 0.5 * turn;
        let lateral = dx * mid.sin() - dy * mid.cos();
        let along = dx * mid.cos() + dy * mid.sin();
        assert!(
            lateral.abs() <= 1e-6 * step + tol,
            "sideways motion {lateral} at sample {i}"
        );
        assert!(
            along * f64::from(s.dir) > -tol,
            "sample {i} moves against its direction"
        );
        length += step;
        cost += step * if s.dir < 0 { query.q } else { 1.0 };
    }
    assert!(
        (length - path.length()).abs() <= 1e-5 * path.length() + tol,
        "sampled length {length} vs {}",
        path.length()
    );
    assert!(
        (cost - path.cost()).abs() <= 1e-5 * path.cost() + tol,
        "sampled cost {cost} vs {}",
        path.cost()
    );
}
