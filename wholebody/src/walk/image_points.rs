//! A gaze task of image points: world points seen by a camera, their normalised image
//! coordinates driven to desired values (the classical point-feature visual task, 2 rows per
//! point). It stands in for the servo crate's gaze task in the whole-body stack and benchmark.

use crate::kinematics::camera_jacobian;
use crate::model::{Data, Model};
use crate::sot::{SotError, Task};
use nalgebra::{DMatrixViewMut, DVectorViewMut, Matrix6xX, Point3, RowVector6};

/// Points `P_i` fixed in the world, projected by camera `camera` (its OpenCV/ViSP optical frame:
/// x right, y down, z forward) to normalised coordinates `(x, y) = (X/Z, Y/Z)`. Error (2n):
/// `(x_i − x_i*, y_i − y_i*)` per point; Jacobian: `L_i · J_c` with the point interaction
/// matrix `L_i = [[−1/Z, 0, x/Z, xy, −(1+x²), y], [0, −1/Z, y/Z, 1+y², −xy, −x]]` and `J_c` the
/// camera's optical-frame velocity Jacobian
/// ([`camera_jacobian`](crate::kinematics::camera_jacobian)).
pub struct ImagePointsTask {
    camera: usize,
    /// The points in the world frame, metres.
    pub points: Vec<Point3<f64>>,
    /// Their desired normalised image coordinates.
    pub desired: Vec<[f64; 2]>,
    jac: Matrix6xX<f64>,
}

impl ImagePointsTask {
    /// A task on camera `camera` of `model` for world `points` towards the normalised image
    /// coordinates `desired` (one per point; the shorter list sets the count).
    pub fn new(
        model: &Model,
        camera: usize,
        points: Vec<Point3<f64>>,
        desired: Vec<[f64; 2]>,
    ) -> Self {
        let n = points.len().min(desired.len());
        ImagePointsTask {
            camera,
            points: points[..n].to_vec(),
            desired: desired[..n].to_vec(),
            jac: Matrix6xX::zeros(model.nv),
        }
    }

    /// The point `i` in the camera's optical frame, metres.
    fn in_camera(&self, data: &Data, i: usize) -> Point3<f64> {
        data.camera_optical_pose(self.camera)
            .inverse_transform_point(&self.points[i])
    }
}

impl Task for ImagePointsTask {
    fn name(&self) -> &str {
        "image points"
    }

    fn dim(&self) -> usize {
        2 * self.points.len()
    }

    fn error(
        &mut self,
        _: &Model,
        data: &Data,
        mut e: DVectorViewMut<'_, f64>,
    ) -> Result<(), SotError> {
        for i in 0..self.points.len() {
            let p = self.in_camera(data, i);
            e[2 * i] = p.x / p.z - self.desired[i][0];
            e[2 * i + 1] = p.y / p.z - self.desired[i][1];
        }
        Ok(())
    }

    fn jacobian(
        &mut self,
        model: &Model,
        data: &Data,
        mut jac: DMatrixViewMut<'_, f64>,
    ) -> Result<(), SotError> {
        camera_jacobian(model, data, self.camera, &mut self.jac).map_err(|source| {
            SotError::Model {
                task: "image points".to_string(),
                source,
            }
        })?;
        for i in 0..self.points.len() {
            let p = self.in_camera(data, i);
            let (x, y, inv_z) = (p.x / p.z, p.y / p.z, 1.0 / p.z);
            let lx = RowVector6::new(-inv_z, 0.0, x * inv_z, x * y, -(1.0 + x * x), y);
            let ly = RowVector6::new(0.0, -inv_z, y * inv_z, 1.0 + y * y, -x * y, -x);
            for (c, column) in self.jac.column_iter().enumerate() {
                jac[(2 * i, c)] = lx.dot(&column.transpose());
                jac[(2 * i + 1, c)] = ly.dot(&column.transpose());
            }
        }
        Ok(())
    }
}
