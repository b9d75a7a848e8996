//! The centroid of a point set, the feature of the centering task.

use super::ImagePoint;

/// The centroid `(x̄, ȳ)` of `points` (normalised coordinates) and its 2×6 interaction matrix,
/// the mean of the points' matrices (the centroid's motion is the mean of their motions).
/// `points` must not be empty.
pub fn centroid(points: &[ImagePoint]) -> ([f64; 2], [[f64; 6]; 2]) {
    let w = 1.0 / points.len() as f64;
    let mut c = [0.0; 2];
    let mut l = [[0.0; 6]; 2];
    for p in points {
        c[0] += w * p.x;
        c[1] += w * p.y;
        for (row, prow) in l.iter_mut().zip(p.interaction()) {
            for (a, b) in row.iter_mut().zip(prow) {
                *a += w * b;
            }
        }
    }
    (c, l)
}
