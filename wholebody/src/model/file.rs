//! The on-disk form of a robot model: the versioned JSON written by `vigil.robot.export` from
//! MuJoCo's compiled model (`python -m vigil.robot export MJCF`). Field names and meanings are
//! MuJoCo's (`body_pos`, `jnt_qposadr`, ...); see `tools/python/vigil/robot.py`.

use serde::Deserialize;
use std::collections::BTreeMap;

/// The `format` field every robot model file carries.
pub const FORMAT: &str = "vigil.robot-model";
/// The file version this crate reads.
pub const VERSION: u32 = 1;

/// A robot model file, as parsed (not yet validated).
#[derive(Debug, Deserialize)]
pub struct ModelFile {
    pub format: String,
    pub version: u32,
    pub name: String,
    pub root_body: usize,
    pub sole: Option<[f64; 2]>,
    pub nq: usize,
    pub nv: usize,
    pub qpos0: Vec<f64>,
    pub bodies: Vec<BodyFile>,
    pub joints: Vec<JointFile>,
    pub sites: Vec<SiteFile>,
    pub cameras: Vec<CameraFile>,
    #[serde(default)]
    pub keyframes: BTreeMap<String, Vec<f64>>,
}

/// One body: frame in its parent's frame, mass and inertia.
#[derive(Debug, Deserialize)]
pub struct BodyFile {
    pub name: String,
    pub parent: Option<usize>,
    pub pos: [f64; 3],
    pub quat: [f64; 4],
    pub mass: f64,
    pub inertia: InertiaFile,
}

/// A body's inertia: centre of mass and principal frame in the body frame, principal moments.
#[derive(Debug, Deserialize)]
pub struct InertiaFile {
    pub com: [f64; 3],
    pub quat: [f64; 4],
    pub diagonal: [f64; 3],
}

/// One joint, in its body's frame.
#[derive(Debug, Deserialize)]
pub struct JointFile {
    pub name: String,
    #[serde(rename = "type")]
    pub kind: String,
    pub body: usize,
    pub pos: [f64; 3],
    pub axis: [f64; 3],
    pub range: Option<[f64; 2]>,
    pub qposadr: usize,
    pub dofadr: usize,
}

/// One site, in its body's frame.
#[derive(Debug, Deserialize)]
pub struct SiteFile {
    pub name: String,
    pub body: usize,
    pub pos: [f64; 3],
    pub quat: [f64; 4],
}

/// One fixed camera, in its body's frame (MuJoCo convention: looks along −z, y up).
#[derive(Debug, Deserialize)]
pub struct CameraFile {
    pub name: String,
    pub body: usize,
    pub pos: [f64; 3],
    pub quat: [f64; 4],
    pub fovy_deg: f64,
    pub resolution: [u32; 2],
}
