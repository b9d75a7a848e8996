//! Kinematics of a [`Model`](crate::Model) as free functions of `(&Model, &mut Data, …)`, with
//! MuJoCo's conventions so that results match `mj_kinematics`, `mj_jacSite` and
//! `mj_jacSubtreeCom`:
//!
//! - [`forward_kinematics`]: world poses of bodies, sites and cameras, dof axes, centres of mass;
//! - [`frame_jacobian`] / [`point_jacobian`]: 6×nv Jacobians, rows 0–2 the world-frame linear
//!   velocity of a point, rows 3–5 the world-frame angular velocity of its body;
//! - [`camera_jacobian`]: the head camera's velocity screw in its OpenCV/ViSP optical frame
//!   (what image-based visual servoing multiplies by the interaction matrix);
//! - [`com`] and [`com_jacobian`]: the robot's centre of mass (the root body's subtree) and its
//!   3×nv Jacobian;
//! - [`integrate`]: a configuration moved along a velocity (`mj_integratePos`).
//!
//! Jacobian columns follow the velocity layout: a free joint's columns are the world-frame
//! linear velocity of the body origin, then the angular velocity expressed in the body frame.

mod com;
mod forward;
mod integrate;
mod jacobian;

pub use com::{com, com_jacobian};
pub use forward::forward_kinematics;
pub use integrate::integrate;
pub use jacobian::{camera_jacobian, frame_jacobian, point_jacobian};
