//! Shared walks and an independent support-polygon oracle for the pattern-generator tests.

#![allow(dead_code)]

use vigil_wholebody::pattern::{
    Foot, Footstep, Pattern, PatternGenerator, PatternParams, SoleRectangle, Support,
    walk_footsteps,
};

/// Lateral distance between the sole centres when standing, metres.
pub const WIDTH: f64 = 0.19;

pub fn generator() -> PatternGenerator {
    PatternGenerator::new(PatternParams::default()).expect("default parameters are valid")
}

/// `n` forward strides of `length` metres then one closing stride: `n + 1` steps.
fn straight(n: usize, length: f64) -> Vec<[f64; 2]> {
    let mut strides = vec![[length, 0.0]; n];
    strides.push([0.0, 0.0]);
    strides
}

/// A 20-step straight walk, 0.2 m strides, from the origin along +x.
pub fn straight_walk() -> Vec<Footstep> {
    walk_footsteps([0.0, 0.0, 0.0], WIDTH, Foot::Left, &straight(19, 0.2))
}

/// A 20-step walk curving left (0.2 m strides, 0.12 rad per stride), from an arbitrary pose.
pub fn turning_walk() -> Vec<Footstep> {
    let mut strides = vec![[0.2, 0.12]; 19];
    strides.push([0.0, 0.0]);
    walk_footsteps([1.5, -0.7, 0.4], WIDTH, Foot::Left, &strides)
}

/// 10 backward steps of 0.15 m.
pub fn backward_walk() -> Vec<Footstep> {
    walk_footsteps([0.0, 0.0, 0.0], WIDTH, Foot::Right, &straight(9, -0.15))
}

/// Walk 4 steps, turn 90° in place (a cusp), walk 4 steps along the new heading.
pub fn walk_with_in_place_turn() -> Vec<Footstep> {
    let quarter = std::f64::consts::FRAC_PI_2 / 5.0;
    let mut strides = vec![[0.2, 0.0]; 4];
    strides.push([0.0, 0.0]);
    strides.extend(std::iter::repeat_n([0.0, quarter], 5));
    strides.push([0.0, 0.0]);
    strides.extend(std::iter::repeat_n([0.2, 0.0], 4));
    strides.push([0.0, 0.0]);
    walk_footsteps([0.0, 0.0, 0.0], WIDTH, Foot::Left, &strides)
}

pub fn named_walks() -> Vec<(&'static str, Vec<Footstep>)> {
    vec![
        ("straight", straight_walk()),
        ("turning", turning_walk()),
        ("backward", backward_walk()),
        ("in-place turn", walk_with_in_place_turn()),
    ]
}

/// Corners of a sole, computed from the footprint independently of the library.
fn sole_corners(x: f64, y: f64, yaw: f64, sole: &SoleRectangle) -> Vec<[f64; 2]> {
    let mut corners = Vec::new();
    for (u, v) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
        let (lu, lv) = (0.5 * sole.length * u, 0.5 * sole.width * v);
        corners.push([
            x + lu * yaw.cos() - lv * yaw.sin(),
            y + lu * yaw.sin() + lv * yaw.cos(),
        ]);
    }
    corners
}

fn segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
    let t = (((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / (ex * ex + ey * ey)).clamp(0.0, 1.0);
    (p[0] - a[0] - t * ex).hypot(p[1] - a[1] - t * ey)
}

/// Signed distance (positive inside) from `p` to the convex hull of `points`, by brute force:
/// a hull edge is a pair of points with every other point on one side of its line; `p` is
/// inside when it lies on the inner side of every hull edge.
pub fn hull_signed_distance(points: &[[f64; 2]], p: [f64; 2]) -> f64 {
    let side = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
        (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    };
    let mut nearest = f64::INFINITY;
    let mut inside = true;
    for (i, &a) in points.iter().enumerate() {
        for (j, &b) in points.iter().enumerate() {
            if i == j || a == b {
                continue;
            }
            let all_left = points.iter().all(|&c| side(a, b, c) >= -1e-12);
            if all_left {
                nearest = nearest.min(segment_distance(p, a, b));
                if side(a, b, p) < 0.0 {
                    inside = false;
                }
            }
        }
    }
    if inside { nearest } else { -nearest }
}

/// The ZMP margin at sample `k` computed by the oracle from the pattern's foot states.
pub fn oracle_margin(pattern: &Pattern, k: usize, sole: &SoleRectangle) -> f64 {
    let corners = |state: &vigil_wholebody::pattern::FootState| {
        sole_corners(state.position[0], state.position[1], state.yaw, sole)
    };
    let points = match pattern.support[k] {
        Support::Double => {
            let mut both = corners(&pattern.left_foot[k]);
            both.extend(corners(&pattern.right_foot[k]));
            both
        }
        Support::Left => corners(&pattern.left_foot[k]),
        Support::Right => corners(&pattern.right_foot[k]),
    };
    hull_signed_distance(&points, pattern.zmp[k])
}
