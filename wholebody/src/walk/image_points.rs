//! A gaze task of image points: world points seen by a camera, their normalised image
//! coordinates driven to desired values (the classical point-feature visual task, 2 rows per
//! point). It stands in for the servo crate's gaze task in the whole-body stack and benchmark:
//! it computes the point features itself and feeds them to a [`GazeTask`].

use crate::model::{Data, Model};
use crate::sot::{GazeTask, SotError, Task};
use nalgebra::{DMatrix, DMatrixViewMut, DVectorViewMut, Isometry3, Point3};

/// The task's name in error messages.
const NAME: &str = "image points";

/// Points `P_i` fixed in the world, projected by camera `camera` (its OpenCV/ViSP optical frame:
/// x right, y down, z forward) to normalised coordinates `(x, y) = (X/Z, Y/Z)`. Error (2n):
/// `(x_i − x_i*, y_i − y_i*)` per point; Jacobian: `L_i · J_c` with the point interaction
/// matrix `L_i = [[−1/Z, 0, x/Z, xy, −(1+x²), y], [0, −1/Z, y/Z, 1+y², −xy, −x]]` (Z in m,
/// columns `(v, ω)` in ViSP's order) and `J_c` the camera's optical-frame velocity Jacobian,
/// both formed by the inner [`GazeTask`].
///
/// Both [`error`](Task::error) and [`jacobian`](Task::jacobian) project the points at the
/// kinematics of `data`, so either may be called first. A point that is not finite in the
/// optical frame or not in front of the camera (Z ≤ 0) is an error naming its index. No method
/// allocates after [`ImagePointsTask::new`] except to build an error.
pub struct ImagePointsTask {
    points: Vec<Point3<f64>>,
    desired: Vec<[f64; 2]>,
    gaze: GazeTask,
    interaction: DMatrix<f64>,
    error: Vec<f64>,
    /// The optical-frame pose the features were last computed at (`None` after the points or
    /// their targets change): `error` and `jacobian` at the same kinematics project once.
    computed_at: Option<Isometry3<f64>>,
}

impl ImagePointsTask {
    /// A task on camera `camera` of `model` for world `points` (m) towards the normalised image
    /// coordinates `desired` (one per point; the shorter list sets the count). Rejects an
    /// unknown camera and an empty list.
    pub fn new(
        model: &Model,
        camera: usize,
        points: Vec<Point3<f64>>,
        desired: Vec<[f64; 2]>,
    ) -> Result<Self, SotError> {
        let n = points.len().min(desired.len());
        Ok(ImagePointsTask {
            points: points[..n].to_vec(),
            desired: desired[..n].to_vec(),
            gaze: GazeTask::new(model, NAME, camera, 2 * n)?,
            interaction: DMatrix::zeros(2 * n, 6),
            error: vec![0.0; 2 * n],
            computed_at: None,
        })
    }

    /// The points in the world frame, metres.
    pub fn points(&self) -> &[Point3<f64>] {
        &self.points
    }

    /// The points in the world frame (m), to move them; their number is fixed.
    pub fn points_mut(&mut self) -> &mut [Point3<f64>] {
        self.computed_at = None;
        &mut self.points
    }

    /// Their desired normalised image coordinates `(x*, y*)`.
    pub fn desired(&self) -> &[[f64; 2]] {
        &self.desired
    }

    /// Their desired normalised image coordinates, to move them; their number is fixed.
    pub fn desired_mut(&mut self) -> &mut [[f64; 2]] {
        self.computed_at = None;
        &mut self.desired
    }

    /// The camera the points are seen by (index into the model's cameras).
    pub fn camera(&self) -> usize {
        self.gaze.camera()
    }

    /// Projects the points at `data` into the optical frame and sets the inner gaze task's
    /// error and interaction matrix.
    fn update(&mut self, data: &Data) -> Result<(), SotError> {
        let pose = data.camera_optical_pose(self.gaze.camera());
        if self.computed_at == Some(pose) {
            return Ok(());
        }
        self.computed_at = None;
        for (i, (point, desired)) in self.points.iter().zip(&self.desired).enumerate() {
            let p = pose.inverse_transform_point(point);
            let reason = if !p.coords.iter().all(|c| c.is_finite()) {
                Some(format!(
                    "point {i} is not finite in the optical frame: ({}, {}, {}) m",
                    p.x, p.y, p.z
                ))
            } else if p.z <= 0.0 {
                Some(format!(
                    "point {i} is not in front of the camera: Z = {} m ≤ 0 in the optical frame",
                    p.z
                ))
            } else {
                None
            };
            if let Some(reason) = reason {
                return Err(SotError::Features {
                    task: NAME.to_string(),
                    field: "points",
                    reason,
                });
            }
            let (x, y, inv_z) = (p.x / p.z, p.y / p.z, 1.0 / p.z);
            self.error[2 * i] = x - desired[0];
            self.error[2 * i + 1] = y - desired[1];
            let rows = [
                [-inv_z, 0.0, x * inv_z, x * y, -(1.0 + x * x), y],
                [0.0, -inv_z, y * inv_z, 1.0 + y * y, -x * y, -x],
            ];
            for (k, row) in rows.iter().enumerate() {
                for (c, &value) in row.iter().enumerate() {
                    self.interaction[(2 * i + k, c)] = value;
                }
            }
        }
        self.gaze
            .set_features(self.interaction.as_view(), &self.error)?;
        self.computed_at = Some(pose);
        Ok(())
    }
}

impl Task for ImagePointsTask {
    fn name(&self) -> &str {
        self.gaze.name()
    }

    fn dim(&self) -> usize {
        self.gaze.dim()
    }

    fn error(
        &mut self,
        model: &Model,
        data: &Data,
        e: DVectorViewMut<'_, f64>,
    ) -> Result<(), SotError> {
        self.update(data)?;
        self.gaze.error(model, data, e)
    }

    fn jacobian(
        &mut self,
        model: &Model,
        data: &Data,
        jac: DMatrixViewMut<'_, f64>,
    ) -> Result<(), SotError> {
        self.update(data)?;
        self.gaze.jacobian(model, data, jac)
    }
}
