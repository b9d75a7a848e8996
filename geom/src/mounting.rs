//! The obstacle face a landmark is mounted on.

use serde::{Deserialize, Serialize};

/// A landmark closer than this (metres) to an obstacle's boundary is mounted on that face.
pub const FACE_TOLERANCE: f64 = 1e-3;

/// The face a landmark is mounted on.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Mounting {
    /// Index of the obstacle in the list searched.
    pub obstacle: usize,
    /// Index of the face in the obstacle's polygon: the edge from vertex `edge` to `edge + 1`
    /// (cyclically).
    pub edge: usize,
    /// Distance from the landmark to that edge, metres (at most [`FACE_TOLERANCE`]).
    pub distance: f64,
    /// Heading of the face's outward normal (the side the landmark is seen from), radians in
    /// (−π, π], for a counter-clockwise polygon: the edge direction turned clockwise. The
    /// inward normal is its opposite.
    pub normal: f64,
}

/// Distance from `p` to the segment `a`–`b`, metres.
pub fn point_segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (ux, uy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = ux * ux + uy * uy;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * ux + (p[1] - a[1]) * uy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - t * ux).hypot(p[1] - a[1] - t * uy)
}

/// The face of the one polygon `polygon` (counter-clockwise) that `p` (x, y, metres) is
/// mounted on: the nearest edge within [`FACE_TOLERANCE`] (the first of equally near ones);
/// `obstacle` is set to `index`.
pub fn face_of(p: [f64; 2], index: usize, polygon: &[[f64; 2]]) -> Option<Mounting> {
    let n = polygon.len();
    let mut best: Option<Mounting> = None;
    for j in 0..n {
        let (a, b) = (polygon[j], polygon[(j + 1) % n]);
        let d = point_segment_distance(p, a, b);
        if d <= FACE_TOLERANCE && best.is_none_or(|m| d < m.distance) {
            best = Some(Mounting {
                obstacle: index,
                edge: j,
                distance: d,
                normal: (-(b[0] - a[0])).atan2(b[1] - a[1]),
            });
        }
    }
    best
}

/// The face a landmark at `p` (x, y, metres) is mounted on among the counter-clockwise
/// `polygons` (obstacle footprints): the nearest edge within [`FACE_TOLERANCE`], the first of
/// equally near ones; `None` for a free-standing landmark.
pub fn mounting<'a>(
    p: [f64; 2],
    polygons: impl IntoIterator<Item = &'a [[f64; 2]]>,
) -> Option<Mounting> {
    let mut best: Option<Mounting> = None;
    for (k, polygon) in polygons.into_iter().enumerate() {
        if let Some(m) = face_of(p, k, polygon)
            && best.is_none_or(|b| m.distance < b.distance)
        {
            best = Some(m);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_face_within_tolerance() {
        let square: &[[f64; 2]] = &[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let far: &[[f64; 2]] = &[[3.0, 0.0], [4.0, 0.0], [4.0, 1.0], [3.0, 1.0]];
        let m = mounting([1.0005, 0.5], [far, square]).unwrap();
        assert_eq!((m.obstacle, m.edge), (1, 1));
        assert!(m.normal.abs() < 1e-15 && (m.distance - 5e-4).abs() < 1e-12);
        let m = mounting([0.5, 1.0], [square]).unwrap();
        assert_eq!(m.edge, 2);
        assert!((m.normal - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        let m = mounting([0.5, -1e-3], [square]).unwrap();
        assert!((m.normal + std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert_eq!(mounting([0.5, -1.1e-3], [square]), None);
        assert_eq!(mounting([0.5, 0.5], [square]), None);
    }
}
