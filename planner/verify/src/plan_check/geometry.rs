//! Plane geometry of the checker (its own, sharing nothing with the planner's).

use std::f64::consts::{PI, TAU};

/// `angle` wrapped to (−π, π].
pub fn wrap(angle: f64) -> f64 {
    let a = angle.rem_euclid(TAU);
    if a > PI { a - TAU } else { a }
}

/// Distance from `p` to the segment ab.
pub fn segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (ux, uy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = ux * ux + uy * uy;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * ux + (p[1] - a[1]) * uy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - t * ux).hypot(p[1] - a[1] - t * uy)
}

/// Distance from `p` to the boundary of `polygon`.
pub fn boundary_distance(p: [f64; 2], polygon: &[[f64; 2]]) -> f64 {
    (0..polygon.len())
        .map(|i| segment_distance(p, polygon[i], polygon[(i + 1) % polygon.len()]))
        .fold(f64::INFINITY, f64::min)
}

/// Whether `p` is inside `polygon` (even-odd rule; boundary points may go either way).
pub fn inside(p: [f64; 2], polygon: &[[f64; 2]]) -> bool {
    let mut inside = false;
    for i in 0..polygon.len() {
        let (a, b) = (polygon[i], polygon[(i + 1) % polygon.len()]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// Signed distance to the polygon: negative inside, positive outside.
pub fn signed_distance(p: [f64; 2], polygon: &[[f64; 2]]) -> f64 {
    let d = boundary_distance(p, polygon);
    if inside(p, polygon) { -d } else { d }
}

/// Whether the segment from `a` to `b` passes through the interior of `polygon` by more than
/// `depth` metres: the segment is cut at every crossing with the polygon's edges and each
/// piece's midpoint is tested (a sightline grazing a vertex or running along an edge is not
/// occluded).
pub fn segment_enters(a: [f64; 2], b: [f64; 2], polygon: &[[f64; 2]], depth: f64) -> bool {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let mut cuts = vec![0.0, 1.0];
    for i in 0..polygon.len() {
        let (c, d) = (polygon[i], polygon[(i + 1) % polygon.len()]);
        let (ex, ey) = (d[0] - c[0], d[1] - c[1]);
        let denom = dx * ey - dy * ex;
        if denom.abs() < 1e-300 {
            continue;
        }
        let t = ((c[0] - a[0]) * ey - (c[1] - a[1]) * ex) / denom;
        let u = ((c[0] - a[0]) * dy - (c[1] - a[1]) * dx) / denom;
        if (0.0..=1.0).contains(&t) && (-1e-12..=1.0 + 1e-12).contains(&u) {
            cuts.push(t);
        }
    }
    cuts.sort_by(f64::total_cmp);
    cuts.windows(2).any(|w| {
        let t = 0.5 * (w[0] + w[1]);
        let m = [a[0] + t * dx, a[1] + t * dy];
        inside(m, polygon) && boundary_distance(m, polygon) > depth
    })
}

/// Signed area of `polygon` (positive when counter-clockwise).
pub fn signed_area(polygon: &[[f64; 2]]) -> f64 {
    let n = polygon.len();
    0.5 * (0..n)
        .map(|i| {
            let (p, q) = (polygon[i], polygon[(i + 1) % n]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum::<f64>()
}
