//! The robot `Model`: an immutable kinematic tree with inertias, joint limits, sites and
//! cameras, loaded once from the JSON export of MuJoCo's compiled model. Its scratch space,
//! [`Data`], is separate (the MuJoCo/Pinocchio split): algorithms are functions of
//! `(&Model, &mut Data, …)`.
//!
//! Conventions (MuJoCo's): bodies are ordered so that a parent comes before its children, body 0
//! is the world; positions in metres, angles in radians; a body's `pos`/`quat` place it in its
//! parent's frame; quaternions are stored as nalgebra unit quaternions and read/written as
//! (w, x, y, z) in files. `q` has `nq` entries and velocities `nv`: a free joint takes 7 `q`
//! entries (position in the world frame, then the orientation quaternion w, x, y, z) and 6
//! velocity entries (linear velocity of the body origin in the world frame, then angular velocity
//! in the body frame).

mod data;
mod error;
mod file;
mod validate;

pub use data::Data;
pub use error::ModelError;
pub use file::{FORMAT, VERSION};

use nalgebra::{DVector, UnitQuaternion, Vector3};

/// The kind of a joint, with its number of `q` and velocity entries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Six-DoF joint of a body attached to the world (7 `q`, 6 velocity entries).
    Free,
    /// Rotation about `axis` through `pos` (1 `q`, 1 velocity entry), in radians.
    Hinge,
    /// Translation along `axis` (1 `q`, 1 velocity entry), in metres.
    Slide,
}

impl JointKind {
    /// Number of `q` entries of this joint.
    pub fn nq(self) -> usize {
        match self {
            JointKind::Free => 7,
            JointKind::Hinge | JointKind::Slide => 1,
        }
    }

    /// Number of velocity entries (degrees of freedom) of this joint.
    pub fn nv(self) -> usize {
        match self {
            JointKind::Free => 6,
            JointKind::Hinge | JointKind::Slide => 1,
        }
    }
}

/// A rigid body of the tree.
#[derive(Debug, Clone)]
pub struct Body {
    /// Name (unique, may be empty for anonymous bodies).
    pub name: String,
    /// Parent body index; `None` only for the world (body 0).
    pub parent: Option<usize>,
    /// Position of the body frame in the parent frame (m).
    pub pos: Vector3<f64>,
    /// Orientation of the body frame in the parent frame.
    pub quat: UnitQuaternion<f64>,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the body frame (m).
    pub com: Vector3<f64>,
    /// Orientation of the principal inertia frame in the body frame.
    pub inertia_quat: UnitQuaternion<f64>,
    /// Principal moments of inertia about the centre of mass (kg·m²).
    pub inertia: Vector3<f64>,
    /// Indices of this body's joints, in the order MuJoCo applies them.
    pub joints: std::ops::Range<usize>,
}

/// A joint between a body and its parent.
#[derive(Debug, Clone)]
pub struct Joint {
    /// Name (unique).
    pub name: String,
    /// Free, hinge or slide.
    pub kind: JointKind,
    /// The body this joint moves (relative to its parent).
    pub body: usize,
    /// Joint anchor in the body frame (m); unused for a free joint.
    pub pos: Vector3<f64>,
    /// Unit axis in the body frame; unused for a free joint.
    pub axis: Vector3<f64>,
    /// Position limits `[lower, upper]` (rad or m); `None` when unlimited.
    pub range: Option<[f64; 2]>,
    /// Index of the joint's first entry in `q`.
    pub qpos_adr: usize,
    /// Index of the joint's first degree of freedom (column of Jacobians).
    pub dof_adr: usize,
}

/// A named frame attached to a body (e.g. the sole centres `left_foot`, `right_foot`).
#[derive(Debug, Clone)]
pub struct Site {
    /// Name (unique).
    pub name: String,
    /// The body it is attached to.
    pub body: usize,
    /// Position in the body frame (m).
    pub pos: Vector3<f64>,
    /// Orientation in the body frame.
    pub quat: UnitQuaternion<f64>,
}

/// A fixed camera attached to a body. Its frame is MuJoCo's: the camera looks along its −z axis
/// with +y up and +x right; the OpenCV/ViSP optical frame (x right, y down, z forward) is this
/// frame rotated by 180° about x (see [`Camera::OPTICAL_FROM_MUJOCO`]).
#[derive(Debug, Clone)]
pub struct Camera {
    /// Name (unique).
    pub name: String,
    /// The body it is attached to.
    pub body: usize,
    /// Position in the body frame (m).
    pub pos: Vector3<f64>,
    /// Orientation (MuJoCo camera frame) in the body frame.
    pub quat: UnitQuaternion<f64>,
    /// Vertical field of view (rad).
    pub fovy: f64,
    /// Default image size `[width, height]` in pixels.
    pub resolution: [u32; 2],
}

impl Camera {
    /// Rotation from the OpenCV/ViSP optical frame to MuJoCo's camera frame (180° about x):
    /// `R_world_optical = R_world_camera · OPTICAL_FROM_MUJOCO`, as a (w, x, y, z) quaternion.
    pub const OPTICAL_FROM_MUJOCO: [f64; 4] = [0.0, 1.0, 0.0, 0.0];

    /// The pinhole this camera renders at `size` = `[width, height]` pixels (its default
    /// [`Camera::resolution`] when `None`), in vigil's pixel conventions: vigil-vision's
    /// [`vigil_vision::camera::Camera::from_fovy`], the one fovy → intrinsics conversion.
    pub fn intrinsics(
        &self,
        size: Option<[u32; 2]>,
    ) -> Result<vigil_vision::camera::Camera, vigil_vision::VisionError> {
        let [width, height] = size.unwrap_or(self.resolution);
        vigil_vision::camera::Camera::from_fovy(width, height, self.fovy)
    }
}

/// What a degree of freedom does to its body, in the frames the kinematics needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum DofMotion {
    /// Translation along a world axis (the free joint's first three dofs).
    WorldLinear(usize),
    /// Rotation about a body axis through the body origin (the free joint's last three).
    BodyAngular(usize),
    /// The hinge joint `joint`.
    Hinge(usize),
    /// The slide joint `joint`.
    Slide(usize),
}

/// An immutable robot model (see the module documentation for conventions).
#[derive(Debug, Clone)]
pub struct Model {
    /// Model name (MJCF `<mujoco model=…>`).
    pub name: String,
    /// Number of generalised position entries (length of `q`).
    pub nq: usize,
    /// Number of degrees of freedom (columns of Jacobians, length of velocities).
    pub nv: usize,
    /// The reference configuration (MuJoCo's `qpos0`): hinge and slide angles are measured from it.
    pub qpos0: DVector<f64>,
    /// Bodies, parents first; body 0 is the world.
    pub bodies: Vec<Body>,
    /// Joints, grouped by body in body order.
    pub joints: Vec<Joint>,
    /// Sites.
    pub sites: Vec<Site>,
    /// Fixed cameras.
    pub cameras: Vec<Camera>,
    /// The robot's root body (the floating pelvis): the whole-robot CoM is its subtree's.
    pub root_body: usize,
    /// Sole rectangle `[length along x, width along y]` (m) of the foot sites, when recorded.
    pub sole: Option<[f64; 2]>,
    /// Named configurations (`home`: the half-sitting pose), each of length `nq`.
    pub keyframes: Vec<(String, DVector<f64>)>,
    pub(crate) dof_motion: Vec<DofMotion>,
    pub(crate) dof_body: Vec<usize>,
    /// Previous dof on the path to the world (MuJoCo's `dof_parentid`).
    pub(crate) dof_parent: Vec<Option<usize>>,
    /// Last dof of the body or of its nearest ancestor that has one.
    pub(crate) body_last_dof: Vec<Option<usize>>,
    /// Mass of each body's subtree (kg).
    pub(crate) subtree_mass: Vec<f64>,
    /// For each dof, the body whose subtree CoM moves with it, restricted to the root's subtree.
    pub(crate) dof_com_body: Vec<Option<usize>>,
    /// For each dof, that body's subtree mass over the robot's (0 where there is none).
    pub(crate) dof_com_share: Vec<f64>,
}

/// A frame whose pose and Jacobian the kinematics can compute.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Frame {
    /// A body frame, by index.
    Body(usize),
    /// A site, by index.
    Site(usize),
    /// A camera (MuJoCo camera frame), by index.
    Camera(usize),
}

impl Model {
    /// Loads a robot model JSON file (as written by `python -m vigil.robot export`).
    pub fn from_json_file(path: impl AsRef<std::path::Path>) -> Result<Model, ModelError> {
        let path = path.as_ref();
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ModelError::Io {
            path: origin.clone(),
            source,
        })?;
        Model::from_json_str(&text, &origin)
    }

    /// Parses and validates a robot model JSON text; `origin` names it in error messages.
    pub fn from_json_str(text: &str, origin: &str) -> Result<Model, ModelError> {
        let file: file::ModelFile =
            serde_json::from_str(text).map_err(|source| ModelError::Json {
                origin: origin.to_string(),
                source,
            })?;
        validate::build(file, origin)
    }

    /// Total mass of the robot: the root body's subtree (kg).
    pub fn mass(&self) -> f64 {
        self.subtree_mass[self.root_body]
    }

    /// Index of the body named `name`.
    pub fn body_id(&self, name: &str) -> Result<usize, ModelError> {
        find(self.bodies.iter().map(|b| b.name.as_str()), name, "body")
    }

    /// Index of the joint named `name`.
    pub fn joint_id(&self, name: &str) -> Result<usize, ModelError> {
        find(self.joints.iter().map(|j| j.name.as_str()), name, "joint")
    }

    /// Index of the site named `name`.
    pub fn site_id(&self, name: &str) -> Result<usize, ModelError> {
        find(self.sites.iter().map(|s| s.name.as_str()), name, "site")
    }

    /// Index of the camera named `name`.
    pub fn camera_id(&self, name: &str) -> Result<usize, ModelError> {
        find(self.cameras.iter().map(|c| c.name.as_str()), name, "camera")
    }

    /// The keyframe named `name` (a configuration of length `nq`).
    pub fn keyframe(&self, name: &str) -> Result<&DVector<f64>, ModelError> {
        self.keyframes
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, q)| q)
            .ok_or_else(|| ModelError::UnknownName {
                kind: "keyframe",
                name: name.to_string(),
            })
    }

    /// The body a frame is attached to, after checking its index.
    pub fn frame_body(&self, frame: Frame) -> Result<usize, ModelError> {
        let (kind, index, count) = match frame {
            Frame::Body(i) => ("body", i, self.bodies.len()),
            Frame::Site(i) => ("site", i, self.sites.len()),
            Frame::Camera(i) => ("camera", i, self.cameras.len()),
        };
        if index >= count {
            return Err(ModelError::UnknownIndex { kind, index, count });
        }
        Ok(match frame {
            Frame::Body(i) => i,
            Frame::Site(i) => self.sites[i].body,
            Frame::Camera(i) => self.cameras[i].body,
        })
    }
}

fn find<'a>(
    mut names: impl Iterator<Item = &'a str>,
    name: &str,
    kind: &'static str,
) -> Result<usize, ModelError> {
    names
        .position(|n| n == name)
        .ok_or_else(|| ModelError::UnknownName {
            kind,
            name: name.to_string(),
        })
}
