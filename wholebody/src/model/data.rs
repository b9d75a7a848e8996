//! [`Data`]: the mutable workspace of a [`Model`](super::Model) — world poses of bodies, sites
//! and cameras, joint axes, centres of mass — filled by
//! [`forward_kinematics`](crate::kinematics::forward_kinematics) and read by the Jacobians.
//! Allocated once by [`Data::new`]; no kinematics call allocates.

use super::{Frame, Model, ModelError};
use nalgebra::{Isometry3, Matrix3, Quaternion, Translation3, UnitQuaternion, Vector3};

/// Kinematic state of one configuration of a model (all quantities in the world frame, metres).
#[derive(Debug, Clone)]
pub struct Data {
    pub(crate) body_pose: Vec<Isometry3<f64>>,
    pub(crate) body_rot: Vec<Matrix3<f64>>,
    pub(crate) body_com: Vec<Vector3<f64>>,
    pub(crate) dof_axis: Vec<Vector3<f64>>,
    pub(crate) dof_anchor: Vec<Vector3<f64>>,
    pub(crate) site_pose: Vec<Isometry3<f64>>,
    pub(crate) camera_pose: Vec<Isometry3<f64>>,
    pub(crate) subtree_com: Vec<Vector3<f64>>,
    pub(crate) q: Vec<f64>,
}

impl Data {
    /// A workspace sized for `model`, every pose at the identity until the first
    /// [`forward_kinematics`](crate::kinematics::forward_kinematics).
    pub fn new(model: &Model) -> Data {
        let nbody = model.bodies.len();
        Data {
            body_pose: vec![Isometry3::identity(); nbody],
            body_rot: vec![Matrix3::identity(); nbody],
            body_com: vec![Vector3::zeros(); nbody],
            dof_axis: vec![Vector3::zeros(); model.nv],
            dof_anchor: vec![Vector3::zeros(); model.nv],
            site_pose: vec![Isometry3::identity(); model.sites.len()],
            camera_pose: vec![Isometry3::identity(); model.cameras.len()],
            subtree_com: vec![Vector3::zeros(); nbody],
            q: model.qpos0.as_slice().to_vec(),
        }
    }

    /// Whether this workspace has the sizes of `model` (it was made by `Data::new(model)`).
    pub(crate) fn check(&self, model: &Model) -> Result<(), ModelError> {
        let sizes = [
            ("data bodies", model.bodies.len(), self.body_pose.len()),
            ("data dofs", model.nv, self.dof_axis.len()),
            ("data sites", model.sites.len(), self.site_pose.len()),
            ("data cameras", model.cameras.len(), self.camera_pose.len()),
        ];
        for (what, expected, got) in sizes {
            if expected != got {
                return Err(ModelError::Dimension {
                    what,
                    expected,
                    got,
                });
            }
        }
        Ok(())
    }

    /// The configuration of the last forward kinematics (length nq; `qpos0` before the first).
    pub fn configuration(&self) -> &[f64] {
        &self.q
    }

    /// World pose of body `i` (MuJoCo's `xpos`, `xquat`).
    pub fn body_pose(&self, i: usize) -> &Isometry3<f64> {
        &self.body_pose[i]
    }

    /// World rotation matrix of body `i` (MuJoCo's `xmat`); columns are the body axes.
    pub fn body_rotation(&self, i: usize) -> &Matrix3<f64> {
        &self.body_rot[i]
    }

    /// World position of body `i`'s centre of mass (MuJoCo's `xipos`).
    pub fn body_com(&self, i: usize) -> &Vector3<f64> {
        &self.body_com[i]
    }

    /// World pose of site `i` (MuJoCo's `site_xpos`, `site_xmat`).
    pub fn site_pose(&self, i: usize) -> &Isometry3<f64> {
        &self.site_pose[i]
    }

    /// World pose of camera `i` in MuJoCo's camera frame (looks along −z, y up; `cam_xpos`,
    /// `cam_xmat`).
    pub fn camera_pose(&self, i: usize) -> &Isometry3<f64> {
        &self.camera_pose[i]
    }

    /// World pose of camera `i`'s OpenCV/ViSP optical frame (x right, y down, z forward): the
    /// MuJoCo camera frame rotated by 180° about its x axis.
    pub fn camera_optical_pose(&self, i: usize) -> Isometry3<f64> {
        let [w, x, y, z] = super::Camera::OPTICAL_FROM_MUJOCO;
        let flip = UnitQuaternion::new_unchecked(Quaternion::new(w, x, y, z));
        self.camera_pose[i] * Isometry3::from_parts(Translation3::identity(), flip)
    }

    /// World pose of any frame.
    pub fn frame_pose(&self, frame: Frame) -> &Isometry3<f64> {
        match frame {
            Frame::Body(i) => &self.body_pose[i],
            Frame::Site(i) => &self.site_pose[i],
            Frame::Camera(i) => &self.camera_pose[i],
        }
    }

    /// Centre of mass of body `i`'s subtree, world frame (MuJoCo's `subtree_com`).
    pub fn subtree_com(&self, i: usize) -> &Vector3<f64> {
        &self.subtree_com[i]
    }
}
