//! The sole rectangle of a footprint and its overlap tests (with an obstacle polygon, with
//! another sole).

use super::Footprint;

/// A sole: a rectangle centred on the footprint, `length` along its heading, `width` across,
/// metres.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sole {
    /// Along the foot's heading, metres.
    pub length: f64,
    /// Across the foot's heading, metres.
    pub width: f64,
}

impl Default for Sole {
    /// 0.24 m × 0.14 m, the HRP-2-class model's sole (`datasets/robots/hrp2c/README.md`).
    fn default() -> Sole {
        Sole {
            length: 0.24,
            width: 0.14,
        }
    }
}

impl Sole {
    /// The four corners of the sole at `footprint` (world frame, metres), counter-clockwise.
    pub fn corners(&self, footprint: &Footprint) -> [[f64; 2]; 4] {
        let (s, c) = footprint.theta.sin_cos();
        let (hl, hw) = (0.5 * self.length, 0.5 * self.width);
        [(hl, -hw), (hl, hw), (-hl, hw), (-hl, -hw)]
            .map(|(u, v)| [footprint.x + c * u - s * v, footprint.y + s * u + c * v])
    }

    /// Radius of the disc about a path pose that holds the sole of a foot set
    /// `step_width`/2 beside it (metres): a robot disc at least this large clears obstacles
    /// for its soles too.
    pub fn reach(&self, step_width: f64) -> f64 {
        (0.5 * (step_width + self.width)).hypot(0.5 * self.length)
    }

    /// Whether the sole at `footprint` and the simple polygon `polygon` (vertices in order,
    /// either orientation) share interior points; touching is not overlapping.
    pub fn overlaps_polygon(&self, footprint: &Footprint, polygon: &[[f64; 2]]) -> bool {
        let rect = self.corners(footprint);
        overlaps(&rect, polygon)
    }

    /// Whether the soles at `a` and `b` share interior points.
    pub fn overlaps_sole(&self, a: &Footprint, b: &Footprint) -> bool {
        overlaps(&self.corners(a), &self.corners(b))
    }
}

/// Overlap areas below this (m²) count as touching.
const AREA_TOLERANCE: f64 = 1e-12;

/// Whether the convex polygon `convex` (counter-clockwise) and the simple polygon `polygon`
/// share interior points: the area of `polygon` clipped to `convex` (Sutherland–Hodgman, exact
/// for a convex clip region and any simple subject) exceeds [`AREA_TOLERANCE`].
fn overlaps(convex: &[[f64; 2]], polygon: &[[f64; 2]]) -> bool {
    let mut clipped: Vec<[f64; 2]> = polygon.to_vec();
    for i in 0..convex.len() {
        let (a, b) = (convex[i], convex[(i + 1) % convex.len()]);
        let input = std::mem::take(&mut clipped);
        for j in 0..input.len() {
            let (p, q) = (input[j], input[(j + 1) % input.len()]);
            let (sp, sq) = (orient(a, b, p), orient(a, b, q));
            if sp >= 0.0 {
                clipped.push(p);
            }
            if (sp >= 0.0) != (sq >= 0.0) {
                let t = sp / (sp - sq);
                clipped.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
            }
        }
        if clipped.is_empty() {
            return false;
        }
    }
    area(&clipped).abs() > AREA_TOLERANCE
}

/// Signed area of a polygon (positive counter-clockwise), m².
fn area(points: &[[f64; 2]]) -> f64 {
    let n = points.len();
    0.5 * (0..n)
        .map(|i| {
            let (p, q) = (points[i], points[(i + 1) % n]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum::<f64>()
}

fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}
