//! Support polygons (convex hull of the soles on the ground) and the signed distance of a point
//! to their boundary.

use super::footstep::{Footstep, SoleRectangle};

/// The convex hull (counter-clockwise, world frame, metres) of the soles of `feet`.
pub fn support_polygon(feet: &[Footstep], sole: &SoleRectangle) -> Vec<[f64; 2]> {
    let points: Vec<[f64; 2]> = feet.iter().flat_map(|f| f.corners(sole)).collect();
    convex_hull(points)
}

fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// Andrew's monotone chain; collinear points are dropped.
fn convex_hull(mut points: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    points.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    points.dedup();
    if points.len() < 3 {
        return points;
    }
    let mut hull = half_hull(points.iter());
    hull.extend(half_hull(points.iter().rev()));
    hull
}

/// One chain of the monotone-chain hull, without its last point (the next chain's first).
fn half_hull<'a>(points: impl Iterator<Item = &'a [f64; 2]>) -> Vec<[f64; 2]> {
    let mut chain: Vec<[f64; 2]> = Vec::new();
    for &p in points {
        while chain.len() >= 2 && cross(chain[chain.len() - 2], chain[chain.len() - 1], p) <= 0.0 {
            chain.pop();
        }
        chain.push(p);
    }
    chain.pop();
    chain
}

/// Signed distance (metres) from `point` to the boundary of the convex counter-clockwise
/// `polygon`: positive inside, negative outside, the Euclidean distance to the nearest edge.
pub fn signed_distance(polygon: &[[f64; 2]], point: [f64; 2]) -> f64 {
    let n = polygon.len();
    let mut nearest = f64::INFINITY;
    let mut inside = true;
    for i in 0..n {
        let (a, b) = (polygon[i], polygon[(i + 1) % n]);
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        let (px, py) = (point[0] - a[0], point[1] - a[1]);
        if ex * py - ey * px < 0.0 {
            inside = false;
        }
        let t = ((px * ex + py * ey) / (ex * ex + ey * ey)).clamp(0.0, 1.0);
        nearest = nearest.min((px - t * ex).hypot(py - t * ey));
    }
    if inside { nearest } else { -nearest }
}
