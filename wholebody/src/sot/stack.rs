//! [`Level`]s of tasks and the [`Stack`] that solves them (see the module documentation).

use super::{SotError, Task};
use crate::model::{Data, Model};
use faer::diag::DiagMut;
use faer::dyn_stack::StackReq;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{cholesky_in_place, cholesky_in_place_scratch};
use faer::linalg::cholesky::llt::solve::{solve_in_place_scratch, solve_in_place_with_conj};
use faer::linalg::evd::{ComputeEigenvectors, self_adjoint_evd, self_adjoint_evd_scratch};
use faer::{Conj, MatMut, MatRef, Par};
use nalgebra::{DMatrix, DVector};
use std::any::Any;

/// Singular values of `J̃` below this fraction of the largest one count as zero (rank decision
/// for the projector and the inverse). They come from the eigenvalues of `J̃J̃ᵀ` (σ²), whose
/// rounding (≈ 1e-16 σ²_max) sets the floor.
const RANK_TOLERANCE: f64 = 1e-6;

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

/// Per-level buffers, sized once (m = level dimension, n = nv).
struct Workspace {
    jac: DMatrix<f64>,
    jac_t: DMatrix<f64>,
    projected_t: DMatrix<f64>,
    error: DVector<f64>,
    residual: DVector<f64>,
    gram: DMatrix<f64>,
    /// Singular values σ of J̃ (square roots of the eigenvalues of J̃J̃ᵀ).
    singular: DVector<f64>,
    /// Left singular vectors of J̃ᵀ = U Σ Vᵀ (n×m; zero columns where σ is below tolerance).
    left: DMatrix<f64>,
    /// Right singular vectors V (m×m): the eigenvectors of J̃J̃ᵀ.
    right: DMatrix<f64>,
    coefficients: DVector<f64>,
    memory: MemBuffer,
}

impl Workspace {
    fn new(m: usize, n: usize) -> Workspace {
        let scratch = StackReq::any_of(&[
            self_adjoint_evd_scratch::<f64>(
                m,
                ComputeEigenvectors::Yes,
                Par::Seq,
                Default::default(),
            ),
            cholesky_in_place_scratch::<f64>(m, Par::Seq, Default::default()),
            solve_in_place_scratch::<f64>(m, 1, Par::Seq),
        ]);
        Workspace {
            jac: DMatrix::zeros(m, n),
            jac_t: DMatrix::zeros(n, m),
            projected_t: DMatrix::zeros(n, m),
            error: DVector::zeros(m),
            residual: DVector::zeros(m),
            gram: DMatrix::zeros(m, m),
            singular: DVector::zeros(m),
            left: DMatrix::zeros(n, m),
            right: DMatrix::zeros(m, m),
            coefficients: DVector::zeros(m),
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
        // faer sets up its global state (≈500 small allocations) on its first decomposition: do it here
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
            // residual = −λ e − J q̇ ;  J̃ᵀ = P Jᵀ = U Σ Vᵀ (from the EVD of J̃J̃ᵀ = V Σ² Vᵀ)
            w.residual.copy_from(&w.error);
            w.residual.gemv(-1.0, &w.jac, qdot, -level.gain);
            w.jac.transpose_to(&mut w.jac_t);
            project_rows(&self.projector, &w.jac_t, &mut w.projected_t);
            let k2 = level.damping * level.damping;
            fill_gram(w);
            if i == last && k2 > 0.0 {
                // No projector needed: (J̃J̃ᵀ + k²I) y = residual by Cholesky, q̇ += P J̃ᵀ y.
                damped_solve(w, k2).map_err(|()| SotError::Decomposition { level: i })?;
                self.step.gemv(1.0, &w.projected_t, &w.coefficients, 0.0);
                qdot.gemv(1.0, &self.projector, &self.step, 1.0);
                break;
            }
            decompose(w).map_err(|()| SotError::Decomposition { level: i })?;
            let largest = w.singular.max().max(0.0);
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

/// `out = P · Jᵀ`, column by column, skipping the zero entries of `Jᵀ` (task Jacobians are
/// sparse: a foot's touches its leg and the free joint, a posture row a single joint).
/// Hand-written because nalgebra's dynamic gemm allocates a packing buffer.
fn project_rows(projector: &DMatrix<f64>, jac_t: &DMatrix<f64>, out: &mut DMatrix<f64>) {
    let n = projector.nrows();
    let p = projector.as_slice();
    for (column, target) in jac_t
        .as_slice()
        .chunks_exact(n)
        .zip(out.as_mut_slice().chunks_exact_mut(n))
    {
        target.fill(0.0);
        for (j, &x) in column.iter().enumerate() {
            if x != 0.0 {
                for (t, &pj) in target.iter_mut().zip(&p[j * n..(j + 1) * n]) {
                    *t += x * pj;
                }
            }
        }
    }
}

/// The Gram matrix `J̃J̃ᵀ` (m×m), column dot products (nalgebra's dynamic gemm allocates a
/// packing buffer; dots and gemv do not).
fn fill_gram(w: &mut Workspace) {
    let m = w.gram.nrows();
    for i in 0..m {
        for j in 0..=i {
            let g = w.projected_t.column(i).dot(&w.projected_t.column(j));
            w.gram[(i, j)] = g;
            w.gram[(j, i)] = g;
        }
    }
}

/// `coefficients = (J̃J̃ᵀ + k²I)⁻¹ residual` by an in-place Cholesky factorisation (faer) of
/// the Gram matrix plus `k2` on its diagonal.
fn damped_solve(w: &mut Workspace, k2: f64) -> Result<(), ()> {
    let m = w.gram.nrows();
    for d in 0..m {
        w.gram[(d, d)] += k2;
    }
    let factor = MatMut::from_column_major_slice_mut(w.gram.as_mut_slice(), m, m);
    let stack = MemStack::new(&mut w.memory);
    cholesky_in_place(
        factor,
        Default::default(),
        Par::Seq,
        stack,
        Default::default(),
    )
    .map_err(|_| ())?;
    w.coefficients.copy_from(&w.residual);
    let factor = MatRef::from_column_major_slice(w.gram.as_slice(), m, m);
    let rhs = MatMut::from_column_major_slice_mut(w.coefficients.as_mut_slice(), m, 1);
    let stack = MemStack::new(&mut w.memory);
    solve_in_place_with_conj(factor, Conj::No, rhs, Par::Seq, stack);
    Ok(())
}

/// `J̃ᵀ = U Σ Vᵀ` from the eigendecomposition `J̃J̃ᵀ = V Σ² Vᵀ` (faer's self-adjoint EVD of
/// the Gram matrix filled by [`fill_gram`]), with `U = J̃ᵀ V Σ⁻¹` over the singular values
/// above tolerance.
fn decompose(w: &mut Workspace) -> Result<(), ()> {
    let m = w.gram.nrows();
    let gram = MatRef::from_column_major_slice(w.gram.as_slice(), m, m);
    let vectors = MatMut::from_column_major_slice_mut(w.right.as_mut_slice(), m, m);
    let values = DiagMut::from_slice_mut(w.singular.as_mut_slice());
    let stack = MemStack::new(&mut w.memory);
    self_adjoint_evd(
        gram,
        values,
        Some(vectors),
        Par::Seq,
        stack,
        Default::default(),
    )
    .map_err(|_| ())?;
    for s in w.singular.iter_mut() {
        *s = s.max(0.0).sqrt();
    }
    let largest = w.singular.max();
    for j in 0..m {
        let s = w.singular[j];
        let mut column = w.left.column_mut(j);
        if s > RANK_TOLERANCE * largest {
            column.gemv(1.0 / s, &w.projected_t, &w.right.column(j), 0.0);
        } else {
            column.fill(0.0);
        }
    }
    Ok(())
}
