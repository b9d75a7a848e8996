//! A 3-D orientation task on the root body (the pelvis): keeps the waist upright and turned
//! with the feet while the legs walk.

use crate::kinematics::frame_jacobian;
use crate::model::{Data, Frame, Model};
use crate::sot::{SotError, Task};
use nalgebra::{DMatrixViewMut, DVectorViewMut, Matrix6xX, UnitQuaternion};

/// Drives the root body's orientation to `target` (world frame). Error (3): the rotation
/// vector of `R·R*ᵀ` (rad, world); Jacobian: the angular rows of the root body's
/// world-aligned frame Jacobian.
pub struct RootAttitudeTask {
    /// Target orientation of the root body in the world frame.
    pub target: UnitQuaternion<f64>,
    frame: Frame,
    jac: Matrix6xX<f64>,
}

impl RootAttitudeTask {
    /// An attitude task on `model`'s root body towards `target`.
    pub fn new(model: &Model, target: UnitQuaternion<f64>) -> Self {
        RootAttitudeTask {
            target,
            frame: Frame::Body(model.root_body),
            jac: Matrix6xX::zeros(model.nv),
        }
    }
}

impl Task for RootAttitudeTask {
    fn name(&self) -> &str {
        "root attitude"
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
                task: "root attitude".to_string(),
                source,
            }
        })?;
        jac.copy_from(&self.jac.fixed_rows::<3>(3));
        Ok(())
    }
}
