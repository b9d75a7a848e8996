//! A 3-D orientation task on a body: keeps the pelvis and the chest upright and turned with the
//! feet while the legs walk.

use crate::kinematics::frame_jacobian;
use crate::model::{Data, Frame, Model};
use crate::sot::{SotError, Task};
use nalgebra::{DMatrixViewMut, DVectorViewMut, Matrix6xX, UnitQuaternion};

/// Drives a body's orientation to `target` (world frame). Error (3): the rotation vector of
/// `R·R*ᵀ` (rad, world); Jacobian: the angular rows of the body's world-aligned frame Jacobian.
pub struct AttitudeTask {
    /// Target orientation of the body in the world frame.
    pub target: UnitQuaternion<f64>,
    name: String,
    frame: Frame,
    jac: Matrix6xX<f64>,
}

impl AttitudeTask {
    /// An attitude task named `name` on body `body` of `model`, towards `target`.
    pub fn new(model: &Model, name: &str, body: usize, target: UnitQuaternion<f64>) -> Self {
        AttitudeTask {
            target,
            name: name.to_string(),
            frame: Frame::Body(body),
            jac: Matrix6xX::zeros(model.nv),
        }
    }
}

impl Task for AttitudeTask {
    fn name(&self) -> &str {
        &self.name
    }

    fn dim(&self) -> usize {
        3
    }

    fn error(
        &mut self,
        _: &Model,
        data: &Data,
        mut e: DVectorViewMut<'_, f64>,
    ) -> Result<(), SotError> {
        let rotation = data.frame_pose(self.frame).rotation * self.target.inverse();
        e.copy_from(&rotation.scaled_axis());
        Ok(())
    }

    fn jacobian(
        &mut self,
        model: &Model,
        data: &Data,
        mut jac: DMatrixViewMut<'_, f64>,
    ) -> Result<(), SotError> {
        frame_jacobian(model, data, self.frame, &mut self.jac).map_err(|source| {
            SotError::Model {
                task: self.name.clone(),
                source,
            }
        })?;
        jac.copy_from(&self.jac.fixed_rows::<3>(3));
        Ok(())
    }
}
