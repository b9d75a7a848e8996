//! # vigil-wholebody — the second stage of vigil's pipeline
//!
//! From the planner's footprints to joint motion of a humanoid: a robot [`Model`] (kinematic
//! tree, inertias, limits) with its [`Data`] workspace, a ZMP preview-control pattern generator
//! (Kajita et al. 2003, cart-table model) producing the CoM trajectory, and a strict-priority
//! stack of tasks (paper eq. 5–7) turning it into joint velocities.
//!
//! The model is MuJoCo's compiled model exported to JSON (`python -m vigil.robot export MJCF`);
//! [`kinematics`] reproduces `mj_kinematics`, `mj_jacSite` and `mj_jacSubtreeCom` (checked to
//! 1e-9 in `tests/test_kinematics_vs_mujoco.py`); [`sot`] is the stack of tasks of eq. (7).
//! Units: metres, radians, kilograms; frames: world z up, quaternions (w, x, y, z) in files and
//! in `q`.
//!
//! ```
//! use vigil_wholebody::{kinematics, Data, Frame, Model};
//! use nalgebra::Matrix6xX;
//!
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../datasets/robots/hrp2c/hrp2c.model.json");
//! let model = Model::from_json_file(path)?;
//! let mut data = Data::new(&model);
//! let home = model.keyframe("home")?.clone();
//! kinematics::forward_kinematics(&model, &mut data, home.as_slice())?;
//! let foot = model.site_id("left_foot")?;
//! assert!(data.site_pose(foot).translation.z.abs() < 1e-3); // the sole touches the floor
//! let mut jac = Matrix6xX::zeros(model.nv);
//! kinematics::frame_jacobian(&model, &data, Frame::Site(foot), &mut jac)?;
//! # Ok::<(), vigil_wholebody::ModelError>(())
//! ```
//!
//! Python bindings: `vigil._core.wholebody`.

pub mod kinematics;
pub mod model;
pub mod pattern;
pub mod sot;
pub mod walk;

pub use model::{Data, Frame, Model, ModelError};
/// The linear-algebra crate of this API (poses, Jacobians), re-exported for bindings.
pub use nalgebra;
