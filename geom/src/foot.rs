//! Feet, footprints and the sole: what the planner places and the pattern generator steps on.
//!
//! A footprint is a sole centre on the ground and the sole's heading (its x axis points
//! forward), world frame, metres and radians. JSON: `{"foot": "left"|"right", "x": …, "y": …,
//! "theta": …}`; a footprint list, a plan and a `vigil synth --json` path carry them in a
//! top-level `footprints` array, read by [`footprints_from_json`].

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::Pose2;
use crate::json::{self, Json, JsonError};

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

/// Largest |x|, |y| of a footprint read from JSON, metres: the scene files' coordinate range.
pub const MAX_COORDINATE: f64 = 10_000.0;

/// Why a document's footprints could not be read. The messages name the footprint by its
/// index in the array and the field, and show the value found ([`Json::describe`]).
#[derive(Clone, Debug, PartialEq)]
pub enum FootprintError {
    /// The text is not JSON.
    Json(JsonError),
    /// The document is not an object with a `footprints` member.
    NoFootprints,
    /// `footprints` is not an array.
    NotAnArray { found: String },
    /// An element of `footprints` is not an object.
    NotAnObject { index: usize, found: String },
    /// `foot` is missing or neither `"left"` nor `"right"`.
    Foot { index: usize, found: Option<String> },
    /// `x`, `y` or `theta` is missing or not a number.
    NotANumber {
        index: usize,
        field: &'static str,
        found: Option<String>,
    },
    /// `x`, `y` or `theta` is NaN or infinite.
    NotFinite {
        index: usize,
        field: &'static str,
        found: String,
    },
    /// |`x`| or |`y`| exceeds [`MAX_COORDINATE`].
    OutOfRange {
        index: usize,
        field: &'static str,
        found: String,
    },
}

impl fmt::Display for FootprintError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use FootprintError::*;
        match self {
            Json(e) => write!(
                f,
                "line {} column {}: malformed JSON: {}",
                e.line, e.column, e.reason
            ),
            NoFootprints => write!(
                f,
                "expected an object with a `footprints` array (a footprint list, a plan, or a \
                 path from `vigil synth --json`)"
            ),
            NotAnArray { found } => write!(f, "`footprints` must be an array, got {found}"),
            NotAnObject { index, found } => {
                write!(f, "footprint {index}: expected an object, got {found}")
            }
            Foot { index, found } => match found {
                None => write!(
                    f,
                    "footprint {index}: field `foot` is missing, expected \"left\" or \"right\""
                ),
                Some(v) => write!(
                    f,
                    "footprint {index}: field `foot` is {v}, expected \"left\" or \"right\""
                ),
            },
            NotANumber {
                index,
                field,
                found,
            } => match found {
                None => write!(
                    f,
                    "footprint {index}: field `{field}` is missing, expected a number"
                ),
                Some(v) => write!(
                    f,
                    "footprint {index}: field `{field}` must be a number, got {v}"
                ),
            },
            NotFinite {
                index,
                field,
                found,
            } => write!(
                f,
                "footprint {index}: field `{field}` must be a finite number, got {found}"
            ),
            OutOfRange {
                index,
                field,
                found,
            } => write!(
                f,
                "footprint {index}: field `{field}` must lie in [-{MAX_COORDINATE}, \
                 {MAX_COORDINATE}] m (the scene files' range), got {found}"
            ),
        }
    }
}

impl std::error::Error for FootprintError {}

impl From<JsonError> for FootprintError {
    fn from(e: JsonError) -> Self {
        FootprintError::Json(e)
    }
}

/// Reads the `footprints` array of a JSON document, `{"footprints": [{"foot": "left"|"right",
/// "x": …, "y": …, "theta": …}, …]}` (world frame, metres, radians): a footprint list, a plan
/// or a `vigil synth --json` path; other fields are ignored. Each footprint is checked: `foot`
/// `"left"` or `"right"`, finite numbers, |x|, |y| ≤ [`MAX_COORDINATE`]; the first problem is
/// returned, naming the footprint and the field (the pattern generator checks the steps
/// between footprints).
pub fn footprints_from_json(text: &str) -> Result<Vec<Footprint>, FootprintError> {
    footprints_of(&json::parse(text)?)
}

/// The footprints of a parsed document, checked as [`footprints_from_json`] does.
pub fn footprints_of(doc: &Json) -> Result<Vec<Footprint>, FootprintError> {
    let Some(items) = doc.get("footprints") else {
        return Err(FootprintError::NoFootprints);
    };
    let Json::Array(items) = items else {
        return Err(FootprintError::NotAnArray {
            found: items.describe(),
        });
    };
    items
        .iter()
        .enumerate()
        .map(|(index, item)| footprint_of(index, item))
        .collect()
}

fn footprint_of(index: usize, item: &Json) -> Result<Footprint, FootprintError> {
    if !matches!(item, Json::Object(_)) {
        return Err(FootprintError::NotAnObject {
            index,
            found: item.describe(),
        });
    }
    let foot = match item.get("foot") {
        Some(Json::String(name)) => Foot::from_name(name),
        _ => None,
    }
    .ok_or_else(|| FootprintError::Foot {
        index,
        found: item.get("foot").map(Json::describe),
    })?;
    let number = |field: &'static str| match item.get(field) {
        Some(Json::Number { value, text }) => {
            let found = || text.clone();
            if !value.is_finite() {
                Err(FootprintError::NotFinite {
                    index,
                    field,
                    found: found(),
                })
            } else if field != "theta" && value.abs() > MAX_COORDINATE {
                Err(FootprintError::OutOfRange {
                    index,
                    field,
                    found: found(),
                })
            } else {
                Ok(*value)
            }
        }
        other => Err(FootprintError::NotANumber {
            index,
            field,
            found: other.map(Json::describe),
        }),
    };
    Ok(Footprint::new(
        foot,
        number("x")?,
        number("y")?,
        number("theta")?,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn footprint_json_round_trips() {
        let prints = vec![
            Footprint::new(Foot::Left, 0.0, 0.095, 0.0),
            Footprint::new(Foot::Right, 0.2, -0.095, -0.25),
            Footprint::new(Foot::Left, 1e-17, -MAX_COORDINATE, std::f64::consts::PI),
        ];
        let text = format!(
            r#"{{"footprints": {}}}"#,
            serde_json::to_string(&prints).unwrap()
        );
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

    /// The message of reading `doc` with footprint 1 replaced by `item`.
    fn second_footprint_error(item: &str) -> String {
        let doc = format!(
            r#"{{"footprints": [{{"foot": "left", "x": 0, "y": 0.095, "theta": 0}}, {item}]}}"#
        );
        footprints_from_json(&doc).unwrap_err().to_string()
    }

    #[test]
    fn every_error_names_the_footprint_the_field_and_the_value() {
        let cases = [
            (
                r#""step""#,
                r#"footprint 1: expected an object, got "step""#,
            ),
            (
                r#"{"x": 0, "y": 0, "theta": 0}"#,
                r#"footprint 1: field `foot` is missing, expected "left" or "right""#,
            ),
            (
                r#"{"foot": "Left", "x": 0, "y": 0, "theta": 0}"#,
                r#"footprint 1: field `foot` is "Left", expected "left" or "right""#,
            ),
            (
                r#"{"foot": 1, "x": 0, "y": 0, "theta": 0}"#,
                r#"footprint 1: field `foot` is 1, expected "left" or "right""#,
            ),
            (
                r#"{"foot": "right", "x": "a", "y": 0, "theta": 0}"#,
                r#"footprint 1: field `x` must be a number, got "a""#,
            ),
            (
                r#"{"foot": "right", "x": 0, "y": true, "theta": 0}"#,
                "footprint 1: field `y` must be a number, got true",
            ),
            (
                r#"{"foot": "right", "x": 0, "y": 0, "theta": null}"#,
                "footprint 1: field `theta` must be a number, got null",
            ),
            (
                r#"{"foot": "right", "x": 0, "y": 0}"#,
                "footprint 1: field `theta` is missing, expected a number",
            ),
            (
                r#"{"foot": "right", "x": NaN, "y": 0, "theta": 0}"#,
                "footprint 1: field `x` must be a finite number, got NaN",
            ),
            (
                r#"{"foot": "right", "x": 0, "y": 0, "theta": -Infinity}"#,
                "footprint 1: field `theta` must be a finite number, got -Infinity",
            ),
            (
                r#"{"foot": "right", "x": 0, "y": 1e400, "theta": 0}"#,
                "footprint 1: field `y` must be a finite number, got 1e400",
            ),
            (
                r#"{"foot": "right", "x": -10000.5, "y": 0, "theta": 0}"#,
                "footprint 1: field `x` must lie in [-10000, 10000] m (the scene files' range), \
                 got -10000.5",
            ),
        ];
        for (item, message) in cases {
            assert_eq!(second_footprint_error(item), message, "{item}");
        }
        // theta has no range; |x| = the limit is in it
        let doc = r#"{"footprints": [{"foot": "left", "x": 10000, "y": -1e4, "theta": 1e9}]}"#;
        assert_eq!(
            footprints_from_json(doc).unwrap(),
            [Footprint::new(Foot::Left, 1e4, -1e4, 1e9)]
        );
    }

    #[test]
    fn documents_without_a_footprint_array_are_named() {
        let no = "expected an object with a `footprints` array (a footprint list, a plan, or a \
                  path from `vigil synth --json`)";
        for doc in ["[]", r#"{"steps": []}"#, "3", r#""footprints""#] {
            assert_eq!(
                footprints_from_json(doc).unwrap_err().to_string(),
                no,
                "{doc}"
            );
        }
        assert_eq!(
            footprints_from_json(r#"{"footprints": {"foot": "left"}}"#)
                .unwrap_err()
                .to_string(),
            "`footprints` must be an array, got an object"
        );
        let e = footprints_from_json("{\"footprints\": [\n  {\"foot\": \"right\",, }\n]}");
        assert_eq!(
            e.unwrap_err().to_string(),
            "line 2 column 20: malformed JSON: expecting a property name in double quotes"
        );
        // duplicate keys: the last one counts, as in Python's json
        let twice = r#"{"footprints": 1, "footprints": []}"#;
        assert_eq!(footprints_from_json(twice).unwrap(), []);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(2000))]

        /// A valid document with bytes replaced, inserted or removed: read or refused, never a
        /// panic; what is read is checked.
        #[test]
        fn mutated_documents_never_panic(
            edits in proptest::collection::vec(
                (0usize..10_000, 0u8..3, proptest::sample::select(
                    b"{}[]\",:\"\\-+.0123456789eEINaflrstuxy \n\x00\xff".to_vec())),
                1..6,
            )
        ) {
            let mut bytes = br#"{"status": "ok", "footprints": [
 {"foot": "left", "x": 0.0, "y": 0.095, "theta": 0.0},
 {"foot": "right", "x": 0.21, "y": -0.095, "theta": -0.25},
 {"foot": "left", "x": 1e-3, "y": 9999.5, "theta": 3.14159}], "samples": [[0, 1, 2]]}"#
                .to_vec();
            for (at, kind, byte) in edits {
                let at = at % (bytes.len() + 1);
                match kind {
                    0 if at < bytes.len() => bytes[at] = byte,
                    1 => bytes.insert(at, byte),
                    _ if at < bytes.len() => {
                        bytes.remove(at);
                    }
                    _ => {}
                }
            }
            let text = String::from_utf8_lossy(&bytes);
            match footprints_from_json(&text) {
                Ok(prints) => {
                    for p in prints {
                        proptest::prop_assert!(p.x.is_finite() && p.y.is_finite());
                        proptest::prop_assert!(p.theta.is_finite());
                        proptest::prop_assert!(
                            p.x.abs() <= MAX_COORDINATE && p.y.abs() <= MAX_COORDINATE
                        );
                    }
                }
                Err(e) => proptest::prop_assert!(!e.to_string().is_empty()),
            }
        }

        /// What serde writes (the planner's plans), the reader reads back exactly.
        #[test]
        fn written_footprints_read_back(
            prints in proptest::collection::vec(
                (proptest::bool::ANY, -1e4f64..=1e4, -1e4f64..=1e4, -1e6f64..1e6),
                0..20,
            )
        ) {
            let prints: Vec<Footprint> = prints
                .into_iter()
                .map(|(left, x, y, t)| {
                    Footprint::new(if left { Foot::Left } else { Foot::Right }, x, y, t)
                })
                .collect();
            let text = serde_json::to_string_pretty(&serde_json::json!({ "footprints": prints }))
                .unwrap();
            proptest::prop_assert_eq!(footprints_from_json(&text).unwrap(), prints);
        }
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
