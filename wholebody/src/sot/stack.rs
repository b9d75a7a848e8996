//! [`Level`]s of tasks and the [`Stack`] that solves them (see the module documentation).

use super::{SotError, Task};
use crate::model::{Data, Model};
use faer::diag::DiagMut;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::svd::{ComputeSvdVectors, svd, svd_scratch};
use faer::{MatMut, MatRef, Par};
use nalgebra::{DMatrix, DVector};
use std::any::Any;

/// Singular values of `J̃` below this fraction of the largest one count as zero (rank decision
/// for the projector and for an undamped inverse).
const RANK_TOLERANCE: f64 = 1e-9;

/// Tasks of equal priority, stacked, with the rate `λ` (1/s) at which their error decays and
/// the damping `k` of their inverse (same unit as the Jacobian's singular values; 0 = exact).
pub struct Level {
    /// The tasks, stacked in this order.
    pub tasks: Vec<Box<dyn Task>>,
    /// Error decay rate λ (1/s): the level asks for `ė = −λ e`.
    pub gain: f64,
    /// Damping factor k of `J̃ᵀ(J̃J̃ᵀ + k²I)⁻¹`.
    pub damping: f64,
}

impl Level {
    /// A level of `tasks` with decay rate `gain` (1/s) and damping `damping`.
    pub fn new(tasks: Vec<Box<dyn Task>>, gain: f64, damping: f64) -> Level {
        Level {
            tasks,
            gain,
            damping,
        }
    }

    fn dim(&self) -> usize {
        self.tasks.iter().map(|t| t.dim()).sum()
    }
}

/// Per-level buffers, sized once (m = level dimension, n = nv, r = min(m, n)).
struct Workspace {
    jac: DMatrix<f64>,
    jac_t: DMatrix<f64>,
    projected_t: DMatrix<f64>,
    error: DVector<f64>,
    residual: DVector<f64>,
    singular: DVector<f64>,
    left: DMatrix<f64>,
    right: DMatrix<f64>,
    coefficients: DVector<f64>,
    memory: MemBuffer,
}

impl Workspace {
    fn new(m: usize, n: usize) -> Workspace {
        let r = m.min(n);
        let scratch = svd_scratch::<f64>(
            n,
            m,
            ComputeSvdVectors::Thin,
            ComputeSvdVectors::Thin,
            Par::Seq,
            Default::default(),
        );
        Workspace {
            jac: DMatrix::zeros(m, n),
            jac_t: DMatrix::zeros(n, m),
            projected_t: DMatrix::zeros(n, m),
            error: DVector::zeros(m),
            residual: DVector::zeros(m),
            singular: DVector::zeros(r),
            left: DMatrix::zeros(n, r),
            right: DMatrix::zeros(m, r),
            coefficients: DVector::zeros(r),
            memory: MemBuffer::new(scratch),
        }
    }
}

/// A strict-priority stack: level 0 has the highest priority.
pub struct Stack {
    levels: Vec<Level>,
    workspaces: Vec<Workspace>,
    projector: DMatrix<f64>,
    step: DVector<f64>,
}

impl Stack {
    /// A stack of `levels` for `model` (buffers allocated here, none in [`Stack::solve`]).
    /// Rejects empty levels and negative or non-finite gains and dampings.
    pub fn new(model: &Model, levels: Vec<Level>) -> Result<Stack, SotError> {
        for (i, level) in levels.iter().enumerate() {
            let reason = if level.dim() == 0 {
                Some("has no task rows".to_string())
            } else if !(level.gain.is_finite() && level.gain >= 0.0) {
                Some(format!(
                    "gain {} is not a finite non-negative rate",
                    level.gain
                ))
            } else if !(level.damping.is_finite() && level.damping >= 0.0) {
                Some(format!(
                    "damping {} is not finite and non-negative",
                    level.damping
                ))
            } else {
                None
            };
            if let Some(reason) = reason {
                return Err(SotError::Level { level: i, reason });
            }
        }
        let mut workspaces: Vec<Workspace> = levels
            .iter()
            .map(|l| Workspace::new(l.dim(), model.nv))
            .collect();
        // faer sets up its global state (≈500 small allocations) on its first SVD: do it here
        // so that `solve` never allocates, even the first time.
        for (level, w) in workspaces.iter_mut().enumerate() {
            decompose(w).map_err(|()| SotError::Decomposition { level })?;
        }
        Ok(Stack {
            levels,
            workspaces,
            projector: DMatrix::identity(model.nv, model.nv),
            step: DVector::zeros(model.nv),
        })
    }

    /// The levels, highest priority first.
    pub fn levels(&self) -> &[Level] {
        &self.levels
    }

    /// Task `index` of level `level` as its concrete type (e.g. to move a target), or `None`
    /// if out of range or of another type.
    pub fn task_mut<T: Task>(&mut self, level: usize, index: usize) -> Option<&mut T> {
        let task: &mut dyn Any = self.levels.get_mut(level)?.tasks.get_mut(index)?.as_mut();
        task.downcast_mut::<T>()
    }

    /// The stacked Jacobian of level `level` at the last [`solve`](Stack::solve).
    pub fn jacobian(&self, level: usize) -> &DMatrix<f64> {
        &self.workspaces[level].jac
    }

    /// The stacked error of level `level` at the last [`solve`](Stack::solve).
    pub fn error(&self, level: usize) -> &DVector<f64> {
        &self.workspaces[level].error
    }

    /// Writes into `qdot` (length nv, the model's velocity layout) the joint velocity of eq. (7)
    /// at the kinematics in `data` (call
    /// [`forward_kinematics`](crate::kinematics::forward_kinematics) first).
    pub fn solve(
        &mut self,
        model: &Model,
        data: &Data,
        qdot: &mut DVector<f64>,
    ) -> Result<(), SotError> {
        if qdot.len() != model.nv {
            return Err(SotError::Dimension {
                expected: model.nv,
                got: qdot.len(),
            });
        }
        qdot.fill(0.0);
        self.projector.fill_with_identity();
        let last = self.levels.len().saturating_sub(1);
        for (i, (level, w)) in self.levels.iter_mut().zip(&mut self.workspaces).enumerate() {
            let mut row = 0;
            for task in &mut level.tasks {
                let m = task.dim();
                task.error(model, data, w.error.rows_mut(row, m))?;
                task.jacobian(model, data, w.jac.rows_mut(row, m))?;
                row += m;
            }
            // residual = −λ e − J q̇ ;  J̃ᵀ = P Jᵀ = U Σ Vᵀ (thin SVD)
            w.residual.copy_from(&w.error);
            w.residual.gemv(-1.0, &w.jac, qdot, -level.gain);
            w.jac.transpose_to(&mut w.jac_t);
            // Column by column: nalgebra's dynamic gemm allocates a packing buffer, gemv does not.
            for j in 0..w.jac_t.ncols() {
                w.projected_t
                    .column_mut(j)
                    .gemv(1.0, &self.projector, &w.jac_t.column(j), 0.0);
            }
            decompose(w).map_err(|()| SotError::Decomposition { level: i })?;
            let largest = w.singular.max().max(0.0);
            let k2 = level.damping * level.damping;
            // q̇ += J̃ᵀ(J̃J̃ᵀ + k²I)⁻¹ residual = U diag(σ/(σ² + k²)) Vᵀ residual
            w.coefficients.gemv_tr(1.0, &w.right, &w.residual, 0.0);
            for (c, &s) in w.coefficients.iter_mut().zip(w.singular.iter()) {
                *c = if k2 > 0.0 {
                    *c * s / (s * s + k2)
                } else if s > RANK_TOLERANCE * largest {
                    *c / s
                } else {
                    0.0
                };
            }
            // The update lies in the range of P up to rounding; projecting it once more keeps
            // rounding in near-null directions of J̃ out of the higher levels' velocities.
            self.step.gemv(1.0, &w.left, &w.coefficients, 0.0);
            qdot.gemv(1.0, &self.projector, &self.step, 1.0);
            if i == last {
                break;
            }
            // P −= J̃⁺J̃ = Σ_{σⱼ > tol} uⱼ uⱼᵀ
            for (j, &s) in w.singular.iter().enumerate() {
                if s > RANK_TOLERANCE * largest {
                    let column = w.left.column(j);
                    self.projector.ger(-1.0, &column, &column, 1.0);
                }
            }
        }
        Ok(())
    }
}

/// Thin SVD of the workspace's projected Jacobian transpose `J̃ᵀ = U Σ Vᵀ`.
fn decompose(w: &mut Workspace) -> Result<(), ()> {
    let (n, m) = w.projected_t.shape();
    let r = w.singular.len();
    let matrix = MatRef::from_column_major_slice(w.projected_t.as_slice(), n, m);
    let left = MatMut::from_column_major_slice_mut(w.left.as_mut_slice(), n, r);
    let right = MatMut::from_column_major_slice_mut(w.right.as_mut_slice(), m, r);
    let singular = DiagMut::from_slice_mut(w.singular.as_mut_slice());
    let stack = MemStack::new(&mut w.memory);
    svd(
        matrix,
        singular,
        Some(left),
        Some(right),
        Par::Seq,
        stack,
        Default::default(),
    )
    .map_err(|_| ())
}
