//! [`GazeTask`]: an image-feature task on a camera, the interface the servo crate feeds — it
//! sets the interaction matrix and the feature error each control step, the stack turns them
//! into joint velocities through the camera's optical-frame Jacobian.

use super::tasks::copy_rows;
use super::{SotError, Task};
use crate::kinematics::camera_jacobian;
use crate::model::{Data, Frame, Model};
use nalgebra::{DMatrix, DMatrixView, DMatrixViewMut, DVector, DVectorViewMut, Matrix6xX};

/// A visual task of dimension k on camera `camera`: error `e = s − s*` (k features, in the
/// features' own unit, e.g. normalised image coordinates for points) and Jacobian
/// `J = L_s · J_c(q)`, where `L_s` (k×6) is the interaction matrix of the features with respect
/// to the camera velocity screw `(v, ω)` expressed in the OpenCV/ViSP optical frame (x right,
/// y down, z forward; v in m/s, ω in rad/s — ViSP's column order), and `J_c` is that screw per
/// unit joint velocity ([`camera_jacobian`]).
///
/// `L_s` and `e` are inputs: the caller (the servo crate, from its tracked features) sets them
/// with [`set_features`](GazeTask::set_features) before each
/// [`Stack::solve`](super::Stack::solve). Until the first call both are zero, so the task's rows
/// are inactive. No method allocates after [`GazeTask::new`].
pub struct GazeTask {
    name: String,
    camera: usize,
    interaction: DMatrix<f64>,
    error: DVector<f64>,
    camera_jac: Matrix6xX<f64>,
}

impl GazeTask {
    /// A `dim`-dimensional image-feature task (e.g. 2 per point feature) named `name` on
    /// camera `camera` of `model`. Rejects an unknown camera and a zero dimension.
    pub fn new(model: &Model, name: &str, camera: usize, dim: usize) -> Result<Self, SotError> {
        model
            .frame_body(Frame::Camera(camera))
            .map_err(|source| SotError::Model {
                task: name.to_string(),
                source,
            })?;
        if dim == 0 {
            return Err(SotError::Features {
                task: name.to_string(),
                field: "dim",
                reason: "a gaze task needs at least one feature row".to_string(),
            });
        }
        Ok(GazeTask {
            name: name.to_string(),
            camera,
            interaction: DMatrix::zeros(dim, 6),
            error: DVector::zeros(dim),
            camera_jac: Matrix6xX::zeros(model.nv),
        })
    }

    /// The camera this task looks through (index into the model's cameras).
    pub fn camera(&self) -> usize {
        self.camera
    }

    /// Sets this step's interaction matrix `interaction` (`L_s`, k×6, columns `(v, ω)` of the
    /// optical-frame screw) and feature error `error` (`s − s*`, length k). Rejects a wrong
    /// shape or a non-finite entry, naming the field; the task keeps its previous features then.
    pub fn set_features(
        &mut self,
        interaction: DMatrixView<'_, f64>,
        error: &[f64],
    ) -> Result<(), SotError> {
        let k = self.error.len();
        let reason = if interaction.shape() != (k, 6) {
            Some((
                "interaction",
                format!(
                    "expected a {k}×6 matrix, got {}×{}",
                    interaction.nrows(),
                    interaction.ncols()
                ),
            ))
        } else if !columns_finite(&interaction) {
            let (i, x) = interaction
                .iter()
                .enumerate()
                .find(|(_, x)| !x.is_finite())
                .expect("a non-finite entry");
            Some((
                "interaction",
                format!("entry ({}, {}) is {x}", i % k, i / k),
            ))
        } else if error.len() != k {
            Some((
                "error",
                format!("expected {k} entries, got {}", error.len()),
            ))
        } else if let Some((i, x)) = error.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            Some(("error", format!("entry {i} is {x}")))
        } else {
            None
        };
        if let Some((field, reason)) = reason {
            return Err(SotError::Features {
                task: self.name.clone(),
                field,
                reason,
            });
        }
        for (c, mut column) in self.interaction.column_iter_mut().enumerate() {
            column
                .as_mut_slice()
                .copy_from_slice(interaction.column(c).as_slice());
        }
        self.error.copy_from_slice(error);
        Ok(())
    }

    /// The interaction matrix `L_s` (k×6) of the last [`set_features`](GazeTask::set_features).
    pub fn interaction(&self) -> &DMatrix<f64> {
        &self.interaction
    }
}

impl Task for GazeTask {
    fn name(&self) -> &str {
        &self.name
    }

    fn dim(&self) -> usize {
        self.error.len()
    }

    fn error(
        &mut self,
        _: &Model,
        _: &Data,
        mut e: DVectorViewMut<'_, f64>,
    ) -> Result<(), SotError> {
        e.copy_from(&self.error);
        Ok(())
    }

    fn jacobian(
        &mut self,
        model: &Model,
        data: &Data,
        mut jac: DMatrixViewMut<'_, f64>,
    ) -> Result<(), SotError> {
        camera_jacobian(model, data, self.camera, &mut self.camera_jac).map_err(|source| {
            SotError::Model {
                task: self.name.clone(),
                source,
            }
        })?;
        // J = L_s · J_c (k×6 by 6×nv) straight into the stack's rows.
        super::dense::times_six(
            self.interaction.as_slice(),
            self.camera_jac.as_slice(),
            &mut jac,
        );
        Ok(())
    }

    fn camera_interaction(
        &self,
        _: &Model,
        _: &Data,
        mut interaction: DMatrixViewMut<'_, f64>,
    ) -> Option<usize> {
        let rows = self.interaction.nrows();
        copy_rows(&mut interaction, self.interaction.as_slice(), rows);
        Some(self.camera)
    }
}

/// Whether every entry of `m` is finite, column by column (each column of the view is
/// contiguous); the entry at fault is looked for only when one is not.
fn columns_finite(m: &DMatrixView<'_, f64>) -> bool {
    m.column_iter()
        .all(|c| c.as_slice().iter().all(|x| x.is_finite()))
}
