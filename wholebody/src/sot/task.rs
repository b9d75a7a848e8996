//! The [`Task`] trait: what a stack level needs from a task — its dimension, its error and its
//! Jacobian, written into buffers the solver owns.

use super::SotError;
use crate::model::{Data, Model};
use nalgebra::{DMatrixViewMut, DVectorViewMut};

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
}
