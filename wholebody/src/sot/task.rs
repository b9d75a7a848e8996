//! The [`Task`] trait: what a stack level needs from a task — its dimension, its error and its
//! Jacobian, written into buffers the solver owns.

use super::SotError;
use crate::model::{Data, Model};
use nalgebra::{DMatrixViewMut, DVector, DVectorViewMut};

/// A task `e(q) = s(q) − s*` whose error the stack drives to zero at the rate `ė* = −λ e`.
/// Implementations read the kinematics of the last
/// [`forward_kinematics`](crate::kinematics::forward_kinematics) from `data` and must not
/// allocate in `error` or `jacobian` (allocate scratch space in the constructor).
pub trait Task: std::any::Any {
    /// A short name for error messages (`left foot`, `com`).
    fn name(&self) -> &str;

    /// Number of rows of the error and the Jacobian.
    fn dim(&self) -> usize;

    /// Writes the error `s(q) − s*` (length [`dim`](Task::dim)) into `e`.
    fn error(
        &mut self,
        model: &Model,
        data: &Data,
        e: DVectorViewMut<'_, f64>,
    ) -> Result<(), SotError>;

    /// Writes the Jacobian `∂e/∂v` ([`dim`](Task::dim) × nv, velocity layout of the model) into
    /// `jac`.
    fn jacobian(
        &mut self,
        model: &Model,
        data: &Data,
        jac: DMatrixViewMut<'_, f64>,
    ) -> Result<(), SotError>;

    /// For a task whose every Jacobian row is either zero or a unit row `e_jᵀ` (it selects one
    /// velocity coordinate, as a posture or joint-limit task does): writes into `columns`
    /// (length [`dim`](Task::dim)) the index `j` of each row's 1, or `None` for a zero row,
    /// and returns `true`. The rows must be those [`jacobian`](Task::jacobian) would write at
    /// the same kinematics. [`Stack::solve`](super::Stack::solve) then reads the projected
    /// rows off its projector instead of forming products with them. The default, for dense
    /// Jacobians, returns `false`.
    fn selection(&self, _model: &Model, _data: &Data, _columns: &mut [Option<usize>]) -> bool {
        false
    }

    /// For a task whose Jacobian is `L · J_c(q)`, with `J_c` the optical-frame velocity
    /// Jacobian of camera `c` ([`camera_jacobian`](crate::kinematics::camera_jacobian), 6×nv)
    /// and `L` (dim×6) not depending on the velocity (an image-feature task such as
    /// [`GazeTask`](super::GazeTask)): writes `L` into `interaction` and returns `Some(c)`.
    /// The product must be what [`jacobian`](Task::jacobian) would write at the same
    /// kinematics. [`Stack::solve`](super::Stack::solve) then solves a level whose tasks all
    /// look through one camera in that camera's 6-D velocity space, shared with the levels
    /// on the same camera right below it (`docs/sot.md`). The default returns `None`.
    fn camera_interaction(
        &self,
        _model: &Model,
        _data: &Data,
        _interaction: DMatrixViewMut<'_, f64>,
    ) -> Option<usize> {
        None
    }

    /// Whether the task has one-sided bounds ([`Task::enforce_bounds`]). The stack solves the
    /// levels above the first such task once per call, and only the rest again when rows are
    /// activated. The default, for an equality task, is `false`.
    fn has_bounds(&self) -> bool {
        false
    }

    /// For a task of one-sided bounds on the velocity (joint limits): deactivates every row.
    /// [`Stack::solve`](super::Stack::solve) calls it before its first pass, so that a bound
    /// row is active only where the solution of the same call needs it. The default, for an
    /// equality task, does nothing.
    fn reset_bounds(&mut self) {}

    /// For a task of one-sided bounds: given the velocity `qdot` the stack found with the rows
    /// active so far and the rate `gain` of the task's level, activates the inactive rows whose
    /// bound `qdot` violates (an active row asks for the bound itself: its error is set so that
    /// `−gain · e` is the bound) and returns how many it activated.
    /// [`Stack::solve`](super::Stack::solve) solves again while rows get activated (never
    /// deactivating one within a call, so it ends after at most as many passes as there are
    /// bound rows). The default, for an equality task, activates nothing.
    fn enforce_bounds(
        &mut self,
        _model: &Model,
        _data: &Data,
        _qdot: &DVector<f64>,
        _gain: f64,
    ) -> usize {
        0
    }
}
