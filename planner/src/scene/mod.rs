//! The scene: where the robot may walk, what hides what, which landmarks it may look at, and
//! the query to plan.
//!
//! Scenes are TOML files (see `datasets/scenes/` for the paper's scenarios). Angles in the file
//! are in degrees (`fov_deg`, the third element of `start`/`goal`); everything in [`Scene`] is
//! SI: metres and radians, in the world frame (z up, headings counter-clockwise from world x).
//!
//! ```toml
//! [bounds]                      # the walkable rectangle, metres
//! min = [-5.0, -4.0]
//! max = [5.0, 4.0]
//!
//! [robot]                       # the reduced model (paper §4.1)
//! radius = 0.35                 # obstacles are dilated by it
//! fov_deg = [-30.0, 30.0]       # landmark bearing limits φ−, φ+ (or one number: ±half-angle)
//! range = [0.5, 8.0]            # sensor distance limits r_min, r_max (optional)
//! step_length = 0.2
//! step_width = 0.19             # distance between the feet centres
//!
//! [planner]                     # optional; these are the defaults
//! q_backward = 2.0              # backward motion cost factor Q ≥ 1 (paper eq. 4)
//! mu = 1.0                      # GVG edge weight (1 + min(μ, f))·l/(1 + γc)
//! gamma = 0.5
//! shortcut_iterations = 200
//! seed = 0
//!
//! [[landmark]]
//! name = "tag0"
//! position = [0.0, 3.0, 1.2]    # metres; z is the height of the landmark's centre
//! kind = "apriltag"             # or "model" with model = "file.cao" and init = "file.pos"
//! family = "tag36h11"
//! id = 0
//! size = 0.2                    # black-border side, metres
//! facing_deg = -90.0            # optional: outward normal; seen only from that side
//! max_incidence_deg = 60.0      # optional (default 90): largest viewing angle off the normal
//!
//! [[obstacle]]                  # a simple polygon, counter-clockwise or not
//! polygon = [[1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0]]
//! height = 1.0                  # metres (default 2.0): lower ones hide the floor, not a high landmark
//!
//! [query]                       # optional: x, y in metres, heading in degrees
//! start = [-4.0, -2.0, 45.0]
//! goal = [4.0, -2.0, 135.0]
//! ```

mod error;
pub mod ranges;
mod raw;
mod spans;
mod validate;

use std::path::{Path, PathBuf};

use serde::Serialize;

pub use error::{Diagnostic, SceneError};
use spans::SpanIndex;

/// A landmark closer than this (metres) to an obstacle's boundary is mounted on that face
/// ([`vigil_geom::mounting`]): it is seen from the face's front side only.
pub use vigil_geom::FACE_TOLERANCE;

/// Default obstacle height, metres, when the file gives none.
pub const DEFAULT_OBSTACLE_HEIGHT: f64 = 2.0;

/// A validated scene, SI units, world frame.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Scene {
    /// The file it was read from (or the name given to [`Scene::from_toml_str`]).
    pub source: PathBuf,
    pub bounds: Bounds,
    pub robot: ReducedRobot,
    pub planner: PlannerParams,
    pub landmarks: Vec<Landmark>,
    pub obstacles: Vec<Obstacle>,
    pub query: Option<Query>,
}

/// The axis-aligned walkable rectangle, metres.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Bounds {
    pub min: [f64; 2],
    pub max: [f64; 2],
}

impl Bounds {
    /// Whether `p` lies inside or on the rectangle.
    pub fn contains(&self, p: [f64; 2]) -> bool {
        (0..2).all(|i| self.min[i] <= p[i] && p[i] <= self.max[i])
    }
}

/// The reduced model: a disc-shaped differential-drive robot with a limited field of view.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ReducedRobot {
    /// Radius of the disc, metres; obstacles are dilated by it.
    pub radius: f64,
    /// Bearing limits (φ−, φ+) of the landmark in the robot frame, radians, counter-clockwise
    /// from the heading; φ− < 0 < φ+.
    pub fov: (f64, f64),
    /// Sensor distance limits (r_min, r_max), metres; (0, ∞) when the file gives none.
    pub range: (f64, f64),
    /// Step length, metres.
    pub step_length: f64,
    /// Distance between the feet centres, metres.
    pub step_width: f64,
    /// The camera as the visibility rules see it ([`Camera`]).
    pub camera: Camera,
}

/// Where the camera rides and what the detector needs (`docs/planner.md`, "Where the camera
/// is"). The default, a camera at the disc's centre with no size rule, is the paper's model.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Camera {
    /// Largest horizontal distance of the camera's optical centre from the disc's centre
    /// while the robot walks, metres, in [0, radius]: every visibility rule must hold from
    /// every point of the disc of this radius about the reduced model's centre.
    pub offset: f64,
    /// The detector's size rule, when given.
    pub detection: Option<Detection>,
}

/// A landmark is detectable when its projection is at least `min_px` pixels across.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Detection {
    /// Focal length of the camera, pixels.
    pub focal_px: f64,
    /// Smallest side, pixels, of a landmark's projection that the detector needs.
    pub min_px: f64,
}

impl Detection {
    /// The diameter D = w f / min_px of the disc, tangent to the landmark's face at its centre,
    /// from inside which a landmark `width` metres across is at least `min_px` pixels wide
    /// (its projection is w f cos α / d, and d ≤ D cos α is that disc in polar coordinates).
    pub fn diameter(&self, width: f64) -> f64 {
        width * self.focal_px / self.min_px
    }
}

/// Parameters of the planner among obstacles.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PlannerParams {
    /// Cost factor Q ≥ 1 of backward motion (paper eq. 4).
    pub q_backward: f64,
    /// μ > 0 in the GVG edge weight (1 + min(μ, f))·l/(1 + γc) (paper eq. 8, see `docs/planner.md`).
    pub mu: f64,
    /// γ ≥ 0 in the same weight: how much clearance is preferred.
    pub gamma: f64,
    /// Failed random shortcuts before shortening stops.
    pub shortcut_iterations: u32,
    /// Seed of the planner's random generator.
    pub seed: u64,
}

impl Default for PlannerParams {
    fn default() -> Self {
        PlannerParams {
            q_backward: 2.0,
            mu: 1.0,
            gamma: 0.5,
            shortcut_iterations: 200,
            seed: 0,
        }
    }
}

/// A landmark the robot may keep in view.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Landmark {
    /// Unique name, used by plans to say which landmark guides each part of the path.
    pub name: String,
    /// Centre of the landmark, world frame, metres.
    pub position: [f64; 3],
    pub kind: LandmarkKind,
    /// World heading of the landmark's outward normal (the side it is seen from), radians in
    /// (−π, π]; `None` for a free-standing point landmark seen from every side. Resolved by
    /// validation: a landmark within [`FACE_TOLERANCE`] of an obstacle's boundary and without
    /// `facing_deg` gets that face's outward normal.
    pub facing: Option<f64>,
    /// Largest angle between `facing` and the direction landmark → robot at which the landmark
    /// still counts as seen, radians in (0, π]; π/2 (the front half-plane) by default. Unused
    /// when `facing` is `None`.
    pub max_incidence: f64,
    /// Horizontal extent across the face, metres: an AprilTag's `size`, a model's `width`
    /// (0, a point, when the file gives none). The whole of it must be unoccluded to count as
    /// seen, and it sets the landmark's apparent size for [`Detection`].
    pub width: f64,
    /// For a tag column (an AprilTag landmark with four `ids`), the half side of its square,
    /// metres: the column stands at `position`, its faces look east, north, west and south
    /// (the order of `ids`), and each face is a landmark of its own with `facing` its normal
    /// and `max_incidence` this landmark's ([`Landmark::column_faces`]).
    pub column: Option<f64>,
}

impl Landmark {
    /// The faces of a tag column as faced landmarks (centre on the column's side, normal
    /// east, north, west, south); empty for any other landmark.
    pub fn column_faces(&self) -> Vec<Landmark> {
        let Some(half) = self.column else {
            return Vec::new();
        };
        (0..4)
            .map(|j| {
                let n = f64::from(j) * std::f64::consts::FRAC_PI_2;
                let (s, c) = n.sin_cos();
                Landmark {
                    name: self.name.clone(),
                    position: [
                        self.position[0] + half * c,
                        self.position[1] + half * s,
                        self.position[2],
                    ],
                    kind: self.kind.clone(),
                    facing: Some(if j == 3 {
                        -std::f64::consts::FRAC_PI_2
                    } else {
                        n
                    }),
                    max_incidence: self.max_incidence,
                    width: self.width,
                    column: None,
                }
            })
            .collect()
    }

    /// Whether the robot centre `p` (world x, y, metres) lies where the landmark's facing rule
    /// lets it be seen: always for a point landmark, otherwise when the angle between the
    /// outward normal and p − L is at most `max_incidence`. Occlusion, range and the field of
    /// view are separate rules.
    pub fn faces(&self, p: [f64; 2]) -> bool {
        let Some(n) = self.facing else { return true };
        let (dx, dy) = (p[0] - self.position[0], p[1] - self.position[1]);
        if dx == 0.0 && dy == 0.0 {
            return false;
        }
        let along = dx * n.cos() + dy * n.sin();
        let across = dy * n.cos() - dx * n.sin();
        across.atan2(along).abs() <= self.max_incidence
    }
}

/// How a landmark is seen.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum LandmarkKind {
    /// AprilTags of `family` whose black border has side `size` metres: one board (one id)
    /// or a column of four (ids of its east, north, west and south faces).
    Apriltag {
        family: String,
        ids: Vec<u32>,
        size: f64,
    },
    /// A CAD model tracked by ViSP: `.cao` file, optional initial pose file and optional image
    /// its box shows in a rendered world (a screen's picture), as absolute paths (the file
    /// gives them relative to the scene file).
    Model {
        model: PathBuf,
        init: Option<PathBuf>,
        texture: Option<PathBuf>,
        /// Whether ViSP's tracker adds KLT points to the moving edges (`tracker =
        /// "edges+klt"`, the default); `tracker = "edges"` for a face without texture (a
        /// screen showing one colour), where KLT would find no points.
        klt: bool,
    },
}

/// A prism standing on the floor.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Obstacle {
    /// Vertices of a simple polygon, metres, counter-clockwise (reordered if given clockwise).
    pub polygon: Vec<[f64; 2]>,
    /// Height, metres.
    pub height: f64,
}

/// A start and a goal configuration (x, y in metres, θ in radians).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Query {
    pub start: [f64; 3],
    pub goal: [f64; 3],
}

impl Scene {
    /// The obstacle face a landmark at `p` (world x, y, metres) is mounted on: the nearest
    /// boundary edge within [`FACE_TOLERANCE`] ([`vigil_geom::mounting`]); `None` for a
    /// free-standing landmark. This is how validation resolves a landmark's `facing`.
    pub fn mounting(&self, p: [f64; 2]) -> Option<vigil_geom::Mounting> {
        vigil_geom::mounting(p, self.obstacles.iter().map(|o| o.polygon.as_slice()))
    }

    /// Reads and validates a scene file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Scene, SceneError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        Scene::from_toml_str(&text, path)
    }

    /// Parses and validates scene text; `source` names it in errors, and relative model
    /// paths are resolved against its folder.
    pub fn from_toml_str(text: &str, source: impl AsRef<Path>) -> Result<Scene, SceneError> {
        let source = source.as_ref();
        let spans = SpanIndex::new(text);
        let raw: raw::RawScene = toml::from_str(text).map_err(|err| {
            let offset = err.span().map_or(0, |s| s.start);
            let field = spans.path_at(offset).unwrap_or("").to_string();
            let (line, column) = spans.line_col(offset);
            let reason = err.message().trim().replace('\n', " ");
            SceneError::Invalid {
                file: source.to_path_buf(),
                diagnostics: vec![Diagnostic {
                    line,
                    column,
                    field,
                    reason,
                }],
            }
        })?;
        validate::build(raw, source, &spans)
    }

    /// Why `pose` = [x, y, θ] (metres, radians) may not be a start or a goal of this scene, by
    /// the rules `[query]` is checked with (inside the bounds, outside every obstacle dilated by
    /// the robot radius, some landmark inside the field of view at that heading); empty when it
    /// may.
    pub fn pose_problems(&self, pose: [f64; 3]) -> Vec<String> {
        validate::pose_problems(
            [pose[0], pose[1], pose[2].to_degrees()],
            self.bounds,
            &self.robot,
            &self.obstacles,
            &self.landmarks,
        )
    }

    /// The landmark called `name`.
    pub fn landmark(&self, name: &str) -> Option<&Landmark> {
        self.landmarks.iter().find(|l| l.name == name)
    }
}
