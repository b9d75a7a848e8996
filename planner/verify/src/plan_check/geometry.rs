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

/// Distance from `p` to the ray from `origin` through `through`.
pub fn ray_distance(p: [f64; 2], origin: [f64; 2], through: [f64; 2]) -> f64 {
    let (ux, uy) = (through[0] - origin[0], through[1] - origin[1]);
    let len2 = ux * ux + uy * uy;
    let t = (((p[0] - origin[0]) * ux + (p[1] - origin[1]) * uy) / len2).max(0.0);
    (p[0] - origin[0] - t * ux).hypot(p[1] - origin[1] - t * uy)
}

/// The point on the segment from `a` to `b` at distance `cut` before `b` (`a` when the segment
/// is shorter).
pub fn towards(a: [f64; 2], b: [f64; 2], cut: f64) -> [f64; 2] {
    let len = (b[0] - a[0]).hypot(b[1] - a[1]);
    let t = if len > cut { 1.0 - cut / len } else { 0.0 };
    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
}

fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Whether `v` lies inside the triangle `t` farther than `depth` from each of its sides
/// (false for a degenerate triangle).
pub fn strictly_inside_triangle(v: [f64; 2], t: [[f64; 2]; 3], depth: f64) -> bool {
    let area = orient(t[0], t[1], t[2]);
    if area.abs() < 1e-300 {
        return false;
    }
    (0..3).all(|i| {
        let (a, b) = (t[i], t[(i + 1) % 3]);
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        orient(a, b, v) * area.signum() / len > depth
    })
}

/// Distance between the segments ab and cd (0 when they cross or touch).
pub fn segments_distance(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> f64 {
    let (o1, o2) = (orient(a, b, c), orient(a, b, d));
    let (o3, o4) = (orient(c, d, a), orient(c, d, b));
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return 0.0;
    }
    segment_distance(a, c, d)
        .min(segment_distance(b, c, d))
        .min(segment_distance(c, a, b))
        .min(segment_distance(d, a, b))
}

/// Whether the segment `edge` enters, by more than `depth`, the set swept by the triangles
/// (c, S0, S1) for every c within `e` of `p`: the union over λ ∈ [λ0, 1] of the segments
/// λ p + (1 − λ) S dilated by λ e. h(λ) = dist(edge, λ p + (1 − λ) S) − λ e is convex, so its
/// minimum is found by golden-section search; the edge enters when it is below −depth.
pub fn sweep_meets(
    edge: [[f64; 2]; 2],
    p: [f64; 2],
    face: [[f64; 2]; 2],
    e: f64,
    lambda0: f64,
    depth: f64,
) -> bool {
    let at = |lambda: f64| {
        let mix = |s: [f64; 2]| {
            [
                lambda * p[0] + (1.0 - lambda) * s[0],
                lambda * p[1] + (1.0 - lambda) * s[1],
            ]
        };
        let (s0, s1) = (mix(face[0]), mix(face[1]));
        segments_distance(edge[0], edge[1], s0, s1) - lambda * e
    };
    // every swept segment lies in the triangle (p, S0, S1) and its disc's radius is at most e
    let tri = [p, face[0], face[1]];
    let near = (0..3)
        .map(|i| segments_distance(edge[0], edge[1], tri[i], tri[(i + 1) % 3]))
        .fold(f64::INFINITY, f64::min);
    let inside = strictly_inside_triangle(edge[0], tri, 0.0);
    if near > e + depth && !inside {
        return false;
    }
    let (mut lo, mut hi) = (lambda0.min(1.0), 1.0);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
    let (mut f1, mut f2) = (at(x1), at(x2));
    for _ in 0..90 {
        if f1.min(f2) < -depth {
            return true;
        }
        if f1 < f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - g * (hi - lo);
            f1 = at(x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + g * (hi - lo);
            f2 = at(x2);
        }
    }
    f1.min(f2).min(at(lo)).min(at(hi)) < -depth
}
