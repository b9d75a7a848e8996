//! The scene file as written: TOML, degrees for angles, every table closed to unknown keys.
//! [`super::Scene`] is built from it after validation.

use serde::Deserialize;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawScene {
    pub bounds: RawBounds,
    pub robot: RawRobot,
    #[serde(default)]
    pub planner: RawPlanner,
    #[serde(default)]
    pub landmark: Vec<RawLandmark>,
    #[serde(default)]
    pub obstacle: Vec<RawObstacle>,
    pub query: Option<RawQuery>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBounds {
    pub min: [f64; 2],
    pub max: [f64; 2],
}

/// `fov_deg = 30` (symmetric half-angle) or `fov_deg = [-20, 35]` (bearing limits).
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub enum RawFov {
    HalfAngle(f64),
    Limits([f64; 2]),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRobot {
    pub radius: f64,
    pub fov_deg: RawFov,
    pub range: Option<[f64; 2]>,
    pub step_length: f64,
    pub step_width: f64,
    pub camera_offset: Option<f64>,
    pub camera_focal_px: Option<f64>,
    pub min_landmark_px: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawPlanner {
    pub q_backward: f64,
    pub mu: f64,
    pub gamma: f64,
    pub shortcut_iterations: u32,
    pub seed: u64,
}

impl Default for RawPlanner {
    fn default() -> Self {
        let p = super::PlannerParams::default();
        RawPlanner {
            q_backward: p.q_backward,
            mu: p.mu,
            gamma: p.gamma,
            shortcut_iterations: p.shortcut_iterations,
            seed: p.seed,
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLandmark {
    pub name: String,
    pub position: [f64; 3],
    pub kind: RawLandmarkKind,
    pub family: Option<String>,
    pub id: Option<u32>,
    pub ids: Option<Vec<u32>>,
    pub size: Option<f64>,
    pub model: Option<String>,
    pub init: Option<String>,
    pub texture: Option<String>,
    pub tracker: Option<String>,
    pub width: Option<f64>,
    pub facing_deg: Option<f64>,
    pub max_incidence_deg: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RawLandmarkKind {
    Apriltag,
    Model,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawObstacle {
    pub polygon: Vec<[f64; 2]>,
    pub height: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawQuery {
    pub start: [f64; 3],
    pub goal: [f64; 3],
}
