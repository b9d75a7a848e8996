//! Feet, footprints and the sole: what the planner places and the pattern generator steps on.
//!
//! A footprint is a sole centre on the ground and the sole's heading (its x axis points
//! forward), world frame, metres and radians. JSON: `{"foot": "left"|"right", "x": …, "y": …,
//! "theta": …}`; a footprint list, a plan and a `vigil synth --json` path carry them in a
//! top-level `footprints` array, read by [`footprints_from_json`].

use serde::{Deserialize, Serialize};

use crate::Pose2;

/// Which foot stands on a footprint.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Foot {
    /// The left foot (on the robot's +y side).
    Left,
    /// The right foot (on the robot's −y side).
    Right,
}

impl Foot {
    /// `"left"` or `"right"` (as in JSON).
    pub fn name(self) -> &'static str {
        match self {
            Foot::Left => "left",
            Foot::Right => "right",
        }
    }

    /// The foot named `"left"` or `"right"`.
    pub fn from_name(name: &str) -> Option<Foot> {
        match name {
            "left" => Some(Foot::Left),
            "right" => Some(Foot::Right),
            _ => None,
        }
    }

    /// The other foot.
    pub fn other(self) -> Foot {
        match self {
            Foot::Left => Foot::Right,
            Foot::Right => Foot::Left,
        }
    }

    /// +1 for the left foot, −1 for the right one: the sign of its offset along the robot's
    /// left (y) axis, and of its lateral offset from the other foot in that foot's frame.
    pub fn side(self) -> f64 {
        match self {
            Foot::Left => 1.0,
            Foot::Right => -1.0,
        }
    }
}

/// One footprint: the pose of a sole centre on the ground, world frame (z up, ground at z = 0).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Footprint {
    /// Which foot stands here (`"left"` | `"right"` in JSON).
    pub foot: Foot,
    /// Sole-centre x, world frame, metres.
    pub x: f64,
    /// Sole-centre y, world frame, metres.
    pub y: f64,
    /// Heading of the sole (its x axis points forward), radians counter-clockwise from world x.
    pub theta: f64,
}

impl Footprint {
    /// A footprint of `foot` at (`x`, `y`) m with heading `theta` rad, world frame.
    pub fn new(foot: Foot, x: f64, y: f64, theta: f64) -> Footprint {
        Footprint { foot, x, y, theta }
    }

    /// A footprint of `foot` at the planar pose `pose`.
    pub fn at(foot: Foot, pose: Pose2) -> Footprint {
        Footprint::new(foot, pose.x, pose.y, pose.theta)
    }

    /// The sole's pose on the ground.
    pub fn pose(&self) -> Pose2 {
        Pose2::new(self.x, self.y, self.theta)
    }

    /// This footprint's offset (forward, left, yaw) in the frame of `stance` (metres, radians;
    /// yaw wrapped to (−π, π]).
    pub fn relative_to(&self, stance: &Footprint) -> [f64; 3] {
        let r = self.pose().relative_to(&stance.pose());
        [r.x, r.y, r.theta]
    }

    /// The corners of `sole` at this footprint ([`Sole::corners`]).
    pub fn corners(&self, sole: &Sole) -> [[f64; 2]; 4] {
        sole.corners(self)
    }
}

/// A sole: a rectangle centred on the footprint, `length` along its heading, `width` across,
/// metres. Both feet have the same sole.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sole {
    /// Along the foot's heading (x axis), metres.
    pub length: f64,
    /// Across the foot's heading (y axis), metres.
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
    /// The four corners of the sole at `footprint` (world frame, metres), counter-clockwise,
    /// starting front right.
    pub fn corners(&self, footprint: &Footprint) -> [[f64; 2]; 4] {
        let pose = footprint.pose();
        let (hl, hw) = (0.5 * self.length, 0.5 * self.width);
        [(hl, -hw), (hl, hw), (-hl, hw), (-hl, -hw)].map(|(u, v)| pose.transform_point([u, v]))
    }

    /// Radius of the disc about a path pose that holds the sole of a foot set
    /// `step_width`/2 beside it (metres): a robot disc at least this large clears obstacles
    /// for its soles too.
    pub fn reach(&self, step_width: f64) -> f64 {
        (0.5 * (step_width + self.width)).hypot(0.5 * self.length)
    }

    /// How deep the soles at `a` and `b` overlap: `None` when they are disjoint (touching
    /// counts as disjoint), otherwise the smallest overlap along the four edge normals
    /// (separating-axis test), metres.
    pub fn overlap(&self, a: &Footprint, b: &Footprint) -> Option<f64> {
        penetration_depth(&self.corners(a), &self.corners(b))
    }

    /// Whether the soles at `a` and `b` share interior points ([`Sole::overlap`]).
    pub fn overlaps_sole(&self, a: &Footprint, b: &Footprint) -> bool {
        self.overlap(a, b).is_some()
    }

    /// Whether the sole at `footprint` and the simple polygon `polygon` (vertices in order,
    /// either orientation) share interior points; touching is not overlapping.
    pub fn overlaps_polygon(&self, footprint: &Footprint, polygon: &[[f64; 2]]) -> bool {
        overlaps(&self.corners(footprint), polygon)
    }
}

/// Separating-axis test for two convex quadrilaterals: `None` if they are disjoint (touching
/// counts as disjoint), otherwise the smallest overlap along the four edge normals, metres.
fn penetration_depth(a: &[[f64; 2]; 4], b: &[[f64; 2]; 4]) -> Option<f64> {
    let mut depth = f64::INFINITY;
    for polygon in [a, b] {
        for i in 0..4 {
            let (p, q) = (polygon[i], polygon[(i + 1) % 4]);
            let (nx, ny) = (q[1] - p[1], p[0] - q[0]);
            let norm = nx.hypot(ny);
            let project = |quad: &[[f64; 2]; 4]| {
                quad.iter()
                    .map(|c| (c[0] * nx + c[1] * ny) / norm)
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                        (lo.min(v), hi.max(v))
                    })
            };
            let ((alo, ahi), (blo, bhi)) = (project(a), project(b));
            let overlap = ahi.min(bhi) - alo.max(blo);
            if overlap <= 0.0 {
                return None;
            }
            depth = depth.min(overlap);
        }
    }
    Some(depth)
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

/// A document holding footprints: a footprint list, a plan or a `vigil synth --json` path
/// (other top-level fields are ignored when reading).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FootprintDocument {
    /// The footprints, in the order they are stepped on.
    pub footprints: Vec<Footprint>,
}

/// Reads the `footprints` array of a JSON document, `{"footprints": [{"foot": "left"|"right",
/// "x": …, "y": …, "theta": …}, …]}` (world frame, metres, radians); other top-level fields (as
/// in a plan) are ignored. The list is not otherwise checked (the pattern generator validates
/// what it steps on).
pub fn footprints_from_json(text: &str) -> Result<Vec<Footprint>, serde_json::Error> {
    serde_json::from_str::<FootprintDocument>(text).map(|doc| doc.footprints)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn footprint_json_round_trips() {
        let prints = vec![
            Footprint::new(Foot::Left, 0.0, 0.095, 0.0),
            Footprint::new(Foot::Right, 0.2, -0.095, -0.25),
            Footprint::new(Foot::Left, 1e-17, 1e300, std::f64::consts::PI),
        ];
        let text = serde_json::to_string(&FootprintDocument {
            footprints: prints.clone(),
        })
        .unwrap();
        assert!(text.contains(r#"{"foot":"left","x":0.0,"y":0.095,"theta":0.0}"#));
        assert_eq!(footprints_from_json(&text).unwrap(), prints);
    }

    #[test]
    fn reader_ignores_other_fields_and_names_bad_ones() {
        let plan = r#"{"status": "ok", "samples": [], "footprints": [
            {"foot": "right", "x": 1, "y": 2, "theta": 0.5}]}"#;
        assert_eq!(
            footprints_from_json(plan).unwrap(),
            [Footprint::new(Foot::Right, 1.0, 2.0, 0.5)]
        );
        let bad = r#"{"footprints": [{"foot": "middle", "x": 1, "y": 2, "theta": 0}]}"#;
        assert!(
            footprints_from_json(bad)
                .unwrap_err()
                .to_string()
                .contains("middle")
        );
        assert!(footprints_from_json(r#"{"steps": []}"#).is_err());
    }

    #[test]
    fn foot_names() {
        for foot in [Foot::Left, Foot::Right] {
            assert_eq!(Foot::from_name(foot.name()), Some(foot));
            assert_eq!(foot.other().other(), foot);
            assert_eq!(foot.side(), -foot.other().side());
        }
        assert_eq!(Foot::from_name("Left"), None);
    }

    #[test]
    fn relative_offset_is_in_the_stance_frame() {
        let stance = Footprint::new(Foot::Left, 1.0, 1.0, std::f64::consts::FRAC_PI_2);
        let step = Footprint::new(Foot::Right, 1.19, 1.3, 1.0);
        let [dx, dy, dt] = step.relative_to(&stance);
        assert!((dx - 0.3).abs() < 1e-12 && (dy + 0.19).abs() < 1e-12);
        assert!((dt - (1.0 - std::f64::consts::FRAC_PI_2)).abs() < 1e-12);
    }

    #[test]
    fn sole_corners_and_overlaps() {
        let sole = Sole::default();
        let at = |x, y, t| Footprint::new(Foot::Left, x, y, t);
        let c = sole.corners(&at(0.0, 0.0, 0.0));
        assert_eq!(
            c,
            [[0.12, -0.07], [0.12, 0.07], [-0.12, 0.07], [-0.12, -0.07]]
        );
        assert!(!sole.overlaps_sole(&at(0.0, 0.0, 0.0), &at(0.0, 0.14, 0.0))); // touching
        let depth = sole
            .overlap(&at(0.0, 0.0, 0.0), &at(0.0, 0.13, 0.0))
            .unwrap();
        assert!((depth - 0.01).abs() < 1e-12);
        let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert!(sole.overlaps_polygon(&at(0.5, 0.5, 0.3), &square));
        assert!(sole.overlaps_polygon(&at(1.05, 0.5, 0.0), &square));
        assert!(!sole.overlaps_polygon(&at(1.12, 0.5, 0.0), &square));
    }
}
