//! [`Level`]s of tasks and the [`Stack`] that solves them (see the module documentation).

use super::camera_space::{self, CameraSpace};
use super::dense;
use super::factor::PivotedCholesky;
use super::projector::Projector;
use super::{SotError, Task};
use crate::model::{Data, Model};
use faer::diag::DiagMut;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{ComputeEigenvectors, self_adjoint_evd, self_adjoint_evd_scratch};
use faer::{MatMut, MatRef, Par};
use nalgebra::{DMatrix, DMatrixView, DVector, DVectorView, DVectorViewMut, Matrix6xX};
use std::any::Any;

/// Singular values of `J̃` below this fraction of the largest one count as zero (rank decision
/// for the projector and the inverse). They come from the eigenvalues of `J̃J̃ᵀ` (σ²), whose
/// rounding (≈ 1e-16 σ²_max) sets the floor.
const RANK_TOLERANCE: f64 = 1e-6;

/// The same threshold on the eigenvalues σ² of `J̃J̃ᵀ`.
const TAU: f64 = RANK_TOLERANCE * RANK_TOLERANCE;

/// A rank-deficient level is solved from its pivot rows only when the other rows lie within
/// this fraction of σ_max of their span (rounding-level dependence, as for a gaze task's 10 rows
/// of rank 6): the rank-r model then matches the truncated SVD to this order.
const MODEL_TOLERANCE: f64 = 1e-10;

/// A level whose projected rows are all this small relative to its own rows (`σ_max(J̃) ≤
/// SPAN_TOLERANCE · max_k ‖J_k‖`) lies in the span of the levels above it, to rounding: its
/// projected Jacobian is the rounding of the projection (≈ 1e-16 ‖J‖), which relative rank
/// thresholds would read as a full-rank level. It is skipped (rank 0, no step, nothing added to
/// the projector). At 1e-8 the rounding noise stays below `RANK_TOLERANCE` relative to any level
/// that is kept.
const SPAN_TOLERANCE: f64 = 1e-8;

/// How [`Stack::solve`] factors each level's `J̃J̃ᵀ` (both give eq. (7) with the same rank
/// decisions; see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SolveMode {
    /// Pivoted Cholesky with a certified rank decision, falling back to the
    /// eigendecomposition when the certificate fails (a singular value near the threshold).
    #[default]
    Fast,
    /// faer's self-adjoint eigendecomposition on every level (the reference path).
    Reference,
}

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

/// Per-level buffers, sized once for the level's m rows and n = nv. The numerical work runs on
/// the level's *active* rows only (rows of J with a non-zero entry; a zero row cannot be
/// influenced and contributes nothing), packed at the front of the flat column-major buffers.
struct Workspace {
    jac: DMatrix<f64>,
    error: DVector<f64>,
    /// Per row of a selection level (every task's rows select one velocity coordinate, see
    /// [`Task::selection`]), the coordinate selected, or `None` for a zero row.
    columns: Vec<Option<usize>>,
    /// Whether the last solve treated the level as a selection (`jac` is then not filled).
    selected: bool,
    /// The interaction matrix L (m×6) of a level whose tasks all look through one camera
    /// ([`Task::camera_interaction`]).
    interaction: DMatrix<f64>,
    /// The camera whose velocity space the last solve solved the level in (`jac` is then not
    /// filled; J = L·F with F in `camera_jac`), if any.
    camera: Option<usize>,
    camera_jac: Matrix6xX<f64>,
    /// The level's basis lifted from the camera space (n×r).
    lifted: Vec<f64>,
    /// The coordinates selected by the active rows of a selection level.
    selected_columns: Vec<usize>,
    /// Indices of the active rows of `jac`.
    active: Vec<usize>,
    /// `max_k ‖J_k‖²` over the active rows (1 for a selection level): the scale the projected
    /// rows are compared with ([`SPAN_TOLERANCE`]).
    scale: f64,
    residual: Vec<f64>,
    /// Jᵀ of the active rows (n×a).
    jac_t: Vec<f64>,
    /// J̃ᵀ = P Jᵀ (n×a).
    projected_t: Vec<f64>,
    /// J̃J̃ᵀ (a×a), then its Cholesky factor.
    gram: Vec<f64>,
    /// Singular values σ of J̃ (square roots of the eigenvalues of J̃J̃ᵀ).
    singular: Vec<f64>,
    /// Left singular vectors U of J̃ᵀ = U Σ Vᵀ (n×a; zero columns where σ is below tolerance).
    left: Vec<f64>,
    /// Right singular vectors V (a×a): the eigenvectors of J̃J̃ᵀ.
    right: Vec<f64>,
    coefficients: Vec<f64>,
    /// Number of columns of `left` that span the level's row space.
    rank: usize,
    pivoted: PivotedCholesky,
    memory: MemBuffer,
}

impl Workspace {
    fn new(m: usize, n: usize) -> Workspace {
        let scratch = self_adjoint_evd_scratch::<f64>(
            m,
            ComputeEigenvectors::Yes,
            Par::Seq,
            Default::default(),
        );
        Workspace {
            jac: DMatrix::zeros(m, n),
            error: DVector::zeros(m),
            columns: vec![None; m],
            selected: false,
            interaction: DMatrix::zeros(m, camera_space::DIM),
            camera: None,
            camera_jac: Matrix6xX::zeros(n),
            lifted: vec![0.0; n * m],
            selected_columns: Vec::with_capacity(m),
            active: Vec::with_capacity(m),
            scale: 0.0,
            residual: vec![0.0; m],
            jac_t: vec![0.0; n * m],
            projected_t: vec![0.0; n * m],
            gram: vec![0.0; m * m],
            singular: vec![0.0; m],
            left: vec![0.0; n * m],
            right: vec![0.0; m * m],
            coefficients: vec![0.0; m],
            rank: 0,
            pivoted: PivotedCholesky::new(m, n),
            memory: MemBuffer::new(scratch),
        }
    }
}

/// A strict-priority stack: level 0 has the highest priority.
pub struct Stack {
    levels: Vec<Level>,
    workspaces: Vec<Workspace>,
    projector: Projector,
    step: DVector<f64>,
    /// The step of a level solved in a camera space, before it is lifted.
    camera_step: [f64; camera_space::DIM],
    space: CameraSpace,
    complement: Complement,
    mode: SolveMode,
    /// The first level holding a task with one-sided bounds, if any: a pass after the first
    /// restarts there, from the velocity and projector the levels above it left.
    bound_level: Option<usize>,
    resume_qdot: DVector<f64>,
    resume_rank: usize,
}

/// Scratch space of [`damped_selection`] (sized for nv).
struct Complement {
    /// Per velocity coordinate, whether the level selects it.
    selected: Vec<bool>,
    /// The coordinates it does not select.
    rows: Vec<usize>,
    /// Two n-vectors.
    full: Vec<f64>,
    projected: Vec<f64>,
    /// `N_bb` (b×b) and the b-vector solved with it.
    block: Vec<f64>,
    small: Vec<f64>,
}

impl Complement {
    fn new(n: usize) -> Complement {
        Complement {
            selected: vec![false; n],
            rows: Vec::with_capacity(n),
            full: vec![0.0; n],
            projected: vec![0.0; n],
            block: vec![0.0; n * n],
            small: vec![0.0; n],
        }
    }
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
            let m = w.error.len();
            decompose(w, model.nv, m).map_err(|()| SotError::Decomposition { level })?;
        }
        // Each level adds at most its row count of basis columns (zero ones included).
        let capacity = levels.iter().map(|l| l.dim()).sum();
        let width = levels.iter().map(|l| l.dim()).max().unwrap_or(0);
        let bound_level = levels
            .iter()
            .position(|l| l.tasks.iter().any(|t| t.has_bounds()));
        Ok(Stack {
            levels,
            workspaces,
            projector: Projector::new(model.nv, capacity, width),
            step: DVector::zeros(model.nv),
            camera_step: [0.0; camera_space::DIM],
            space: CameraSpace::new(model.nv),
            complement: Complement::new(model.nv),
            mode: SolveMode::default(),
            bound_level,
            resume_qdot: DVector::zeros(model.nv),
            resume_rank: 0,
        })
    }

    /// Chooses how each level is factored (default [`SolveMode::Fast`]).
    pub fn set_mode(&mut self, mode: SolveMode) {
        self.mode = mode;
    }

    /// How each level is factored.
    pub fn mode(&self) -> SolveMode {
        self.mode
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

    /// The stacked Jacobian of level `level` at the last [`solve`](Stack::solve) (m×nv).
    pub fn jacobian(&self, level: usize) -> DMatrix<f64> {
        let w = &self.workspaces[level];
        if w.camera.is_some() {
            return &w.interaction * &w.camera_jac;
        }
        if !w.selected {
            return w.jac.clone();
        }
        let mut jac = DMatrix::zeros(w.jac.nrows(), w.jac.ncols());
        for (r, c) in w.columns.iter().enumerate() {
            if let Some(j) = *c {
                jac[(r, j)] = 1.0;
            }
        }
        jac
    }

    /// The camera in whose 6-D velocity space the last [`solve`](Stack::solve) solved level
    /// `level`, if it did (a level of gaze tasks on one camera whose velocity the levels above
    /// leave free; see [`Task::camera_interaction`]).
    pub fn camera_space(&self, level: usize) -> Option<usize> {
        self.workspaces[level].camera
    }

    /// The stacked error of level `level` at the last [`solve`](Stack::solve).
    pub fn error(&self, level: usize) -> &DVector<f64> {
        &self.workspaces[level].error
    }

    /// Writes into `qdot` (length nv, the model's velocity layout) the joint velocity of eq. (7)
    /// at the kinematics in `data` (call
    /// [`forward_kinematics`](crate::kinematics::forward_kinematics) first).
    ///
    /// Tasks of one-sided bounds (joint limits, [`Task::enforce_bounds`]) start each call with
    /// every row inactive; after a pass, the rows whose bound the velocity violates are
    /// activated and the stack is solved again, until no row is added (an active set that only
    /// grows: at most one pass more than the number of bound rows, in practice one or two).
    /// The levels above the first one with bounds do not depend on them: a pass after the
    /// first restarts at that level, from the velocity and projector they left (the same
    /// numbers as solving every level again).
    pub fn solve(
        &mut self,
        model: &Model,
        data: &Data,
        qdot: &mut DVector<f64>,
    ) -> Result<(), SotError> {
        let n = model.nv;
        if qdot.len() != n {
            return Err(SotError::Dimension {
                expected: n,
                got: qdot.len(),
            });
        }
        for task in self.levels.iter_mut().flat_map(|l| l.tasks.iter_mut()) {
            task.reset_bounds();
        }
        let mut start = 0;
        loop {
            self.solve_pass(model, data, qdot, start)?;
            start = self.bound_level.unwrap_or(0);
            let mut added = 0;
            for level in &mut self.levels {
                let gain = level.gain;
                for task in &mut level.tasks {
                    added += task.enforce_bounds(model, data, qdot, gain);
                }
            }
            if added == 0 {
                return Ok(());
            }
        }
    }

    /// One pass of eq. (7) over levels `start`… with the bound rows active now; `start` is 0
    /// or the first level with bounds (then the state the levels above it left is restored).
    fn solve_pass(
        &mut self,
        model: &Model,
        data: &Data,
        qdot: &mut DVector<f64>,
        start: usize,
    ) -> Result<(), SotError> {
        let n = model.nv;
        if start == 0 {
            qdot.fill(0.0);
            self.projector.reset();
        } else {
            qdot.copy_from(&self.resume_qdot);
            self.projector.truncate(self.resume_rank);
        }
        self.space.invalidate();
        let last = self.levels.len().saturating_sub(1);
        for (i, (level, w)) in self.levels.iter_mut().zip(&mut self.workspaces).enumerate() {
            if i < start {
                continue;
            }
            if Some(i) == self.bound_level {
                self.resume_qdot.copy_from(qdot);
                self.resume_rank = self.projector.rank();
            }
            let mut row = 0;
            // A level whose tasks all select velocity coordinates (posture, joint limits) is
            // read off the projector; the reference path always forms the products.
            // A level of gaze tasks on one camera is solved in the camera's velocity space.
            let mut selected = self.mode == SolveMode::Fast;
            let (mut through, mut camera) = (self.mode == SolveMode::Fast, None);
            for task in &mut level.tasks {
                let m = task.dim();
                task.error(model, data, w.error.rows_mut(row, m))?;
                selected &= task.selection(model, data, &mut w.columns[row..row + m]);
                if through {
                    let c = task.camera_interaction(model, data, w.interaction.rows_mut(row, m));
                    through = c.is_some() && (camera.is_none() || camera == c);
                    camera = c;
                }
                row += m;
            }
            w.selected = selected;
            w.camera = None;
            if let (false, true, Some(c)) = (selected, through, camera) {
                let usable = self
                    .space
                    .prepare(model, data, c, &mut self.projector)
                    .map_err(|source| SotError::Model {
                        task: level.tasks[0].name().to_string(),
                        source,
                    })?;
                if usable {
                    w.camera = camera;
                    // (As slices: nalgebra's `copy_from` copies entry by entry.)
                    w.camera_jac
                        .as_mut_slice()
                        .copy_from_slice(self.space.jacobian().as_slice());
                }
            }
            let reduced = w.camera.is_some();
            // The length of the rows the level is factored over (d ≤ 6 in a camera space).
            let ne = if reduced { self.space.dim() } else { n };
            let a = if selected {
                gather_selection(w, qdot, level.gain)
            } else if reduced {
                gather_camera(w, &mut self.space, qdot, level.gain)
            } else {
                let mut row = 0;
                for task in &mut level.tasks {
                    let m = task.dim();
                    task.jacobian(model, data, w.jac.rows_mut(row, m))?;
                    row += m;
                }
                gather_dense(w, &mut self.projector, qdot, level.gain)
            };
            if a == 0 {
                continue;
            }
            let k2 = level.damping * level.damping;
            if i == last && k2 > 0.0 && selected {
                let done = damped_selection(
                    w,
                    &mut self.projector,
                    k2,
                    &mut self.complement,
                    self.step.as_mut_slice(),
                )
                .map_err(|()| SotError::Decomposition { level: i })?;
                if done {
                    // The step is in P's range already: added as it is.
                    *qdot += &self.step;
                    break;
                }
            }
            if selected {
                let a = w.selected_columns.len();
                self.projector.columns(
                    &w.selected_columns,
                    &mut w.projected_t,
                    &mut w.gram[..a * a],
                );
            }
            if i == last && k2 > 0.0 {
                // No projector needed: (J̃J̃ᵀ + k²I) y = residual by Cholesky, step = J̃ᵀ y.
                if reduced {
                    fill_gram(&w.projected_t[..ne * a], ne, &mut w.gram[..a * a]);
                }
                damped_solve(w, a, k2).map_err(|()| SotError::Decomposition { level: i })?;
                let step = if reduced {
                    &mut self.camera_step[..]
                } else {
                    self.step.as_mut_slice()
                };
                step.fill(0.0);
                dense::add_product(&w.projected_t, ne, &w.coefficients[..a], step);
                if reduced {
                    self.space
                        .lift(&self.camera_step, 1, self.step.as_mut_slice());
                }
                self.projector
                    .add_applied(self.step.as_slice(), qdot.as_mut_slice());
                break;
            }
            // Rows in the span of the levels above: nothing left to act on (see SPAN_TOLERANCE).
            let largest = if reduced {
                w.projected_t[..ne * a]
                    .chunks_exact(ne.max(1))
                    .map(|c| c.iter().map(|x| x * x).sum::<f64>())
                    .fold(0.0_f64, f64::max)
            } else {
                (0..a).fold(0.0_f64, |m, d| m.max(w.gram[d + d * a]))
            };
            // (In a camera space `scale` is an upper bound: the exact one is formed only if
            // the level may be skipped.)
            let span = SPAN_TOLERANCE * SPAN_TOLERANCE;
            if ne == 0
                || (largest <= span * w.scale
                    && (!reduced
                        || largest <= span * self.space.scale(w.interaction.as_slice(), &w.active)))
            {
                continue;
            }
            let whole = reduced
                && self.space.whole(
                    &w.projected_t,
                    a,
                    &w.residual,
                    TAU,
                    k2,
                    &mut self.camera_step,
                );
            if whole {
                // The level takes every camera velocity still free: its basis is QN (the
                // identity in the space's coordinates), its step is in `camera_step`.
                w.rank = ne;
                let identity = &mut w.left[..ne * ne];
                identity.fill(0.0);
                for d in 0..ne {
                    identity[d + d * ne] = 1.0;
                }
            } else {
                if reduced {
                    fill_gram(&w.projected_t[..ne * a], ne, &mut w.gram[..a * a]);
                }
                let pivoted = match self.mode {
                    SolveMode::Fast => {
                        pivoted(w, ne, a, k2).map_err(|()| SotError::Decomposition { level: i })?
                    }
                    SolveMode::Reference => None,
                };
                let step = if reduced {
                    &mut self.camera_step[..]
                } else {
                    self.step.as_mut_slice()
                };
                if let Some(rank) = pivoted {
                    w.rank = rank;
                    step.fill(0.0);
                    dense::add_product(&w.left, ne, &w.coefficients[..rank], step);
                } else {
                    decompose(w, ne, a).map_err(|()| SotError::Decomposition { level: i })?;
                    w.rank = a;
                    let largest = w.singular[..a].iter().fold(0.0_f64, |m, &s| m.max(s));
                    // step = J̃ᵀ(J̃J̃ᵀ + k²I)⁻¹ residual = U diag(σ/(σ² + k²)) Vᵀ residual
                    let right = DMatrixView::from_slice(&w.right[..a * a], a, a);
                    let residual = DVectorView::from_slice(&w.residual[..a], a);
                    for (j, c) in w.coefficients[..a].iter_mut().enumerate() {
                        let s = w.singular[j];
                        let projection = right.column(j).dot(&residual);
                        *c = if s <= RANK_TOLERANCE * largest {
                            0.0
                        } else if k2 > 0.0 {
                            projection * s / (s * s + k2)
                        } else {
                            projection / s
                        };
                    }
                    let left = DMatrixView::from_slice(&w.left[..ne * a], ne, a);
                    let coefficients = DVectorView::from_slice(&w.coefficients[..a], a);
                    DVectorViewMut::from_slice(step, ne).gemv(1.0, &left, &coefficients, 0.0);
                }
            }
            if reduced {
                self.space
                    .lift(&self.camera_step, 1, self.step.as_mut_slice());
            }
            self.projector
                .add_applied(self.step.as_slice(), qdot.as_mut_slice());
            if i == last {
                break;
            }
            // P −= J̃⁺J̃ = U Uᵀ (U's columns from the eigendecomposition are zero below tolerance)
            if reduced {
                self.space.lift(&w.left, w.rank, &mut w.lifted);
                self.projector.push(&w.lifted, w.rank);
                self.space.deflate(&w.left, w.rank, self.projector.rank());
            } else {
                self.projector.push(&w.left, w.rank);
            }
        }
        Ok(())
    }
}

/// A dense level's active rows (rows of J with a non-zero entry), their residuals
/// `−λ e − J q̇`, `J̃ᵀ = P Jᵀ` and the Gram matrix `J̃J̃ᵀ`, packed at the front of the level's
/// buffers; returns the number of active rows.
fn gather_dense(
    w: &mut Workspace,
    projector: &mut Projector,
    qdot: &DVector<f64>,
    gain: f64,
) -> usize {
    let (m, n) = w.jac.shape();
    // Jᵀ of every row (each row of J becomes a contiguous column), then the rows without a
    // non-zero entry (±0 counting as zero) dropped by moving the active columns to the front.
    // Each contiguous column of J is read once and scattered across the rows of Jᵀ (15×36:
    // 266 ns against 381 reading J with stride m); for a few rows the strided read is faster.
    let jac = w.jac.as_slice();
    let jac_t = &mut w.jac_t[..n * m];
    if m >= 4 {
        dense::transpose(jac, m, n, jac_t);
    } else {
        for (r, row) in jac_t.chunks_exact_mut(n).enumerate() {
            for (x, c) in row.iter_mut().zip(0..n) {
                *x = jac[c * m + r];
            }
        }
    }
    w.active.clear();
    w.active.extend((0..m).filter(|&r| {
        w.jac_t[r * n..(r + 1) * n]
            .iter()
            .any(|x| x.to_bits() << 1 != 0)
    }));
    let a = w.active.len();
    // The scale and the residuals from the rows in place (the same numbers as after packing).
    w.scale = dense::scales_and_residuals(
        &w.jac_t,
        n,
        &w.active,
        qdot.as_slice(),
        gain,
        w.error.as_slice(),
        &mut w.residual,
    );
    if a < m {
        for (k, &r) in w.active.iter().enumerate() {
            w.jac_t.copy_within(r * n..(r + 1) * n, k * n);
        }
    }
    if a == 0 {
        return 0;
    }
    projector.apply_columns(&w.jac_t[..n * a], a, &mut w.projected_t[..n * a]);
    fill_gram(&w.projected_t[..n * a], n, &mut w.gram[..a * a]);
    a
}

/// The same for a level solved in the camera space `space` (made current for it): the active
/// rows are the non-zero rows of its interaction matrix (with the camera's velocity certified
/// reachable, `L_k F` is non-zero exactly then), and `J̃ᵀ` is replaced by the reduced rows `Kᵀ`
/// (d×a; the Gram matrix is `KKᵀ`, formed by the caller if needed, see [`camera_space`]).
fn gather_camera(
    w: &mut Workspace,
    space: &mut CameraSpace,
    qdot: &DVector<f64>,
    gain: f64,
) -> usize {
    let m = w.error.len();
    let l = w.interaction.as_slice();
    w.active.clear();
    w.active.extend(
        (0..m).filter(|&r| (0..camera_space::DIM).any(|c| l[r + c * m].to_bits() << 1 != 0)),
    );
    let a = w.active.len();
    if a == 0 {
        w.scale = 0.0;
        return 0;
    }
    let ne = space.dim();
    w.scale = space.rows(
        l,
        &w.active,
        w.error.as_slice(),
        qdot.as_slice(),
        gain,
        &mut w.residual,
        &mut w.projected_t[..ne * a],
    );
    a
}

/// The same for a selection level, whose active row k selects coordinate `j_k`: its residual
/// `−λ e − q̇_j` and the coordinates selected (`selected_columns`); returns the number of
/// active rows. [`fill_selection`] then writes `J̃ᵀ` and `J̃J̃ᵀ` if the level needs them.
fn gather_selection(w: &mut Workspace, qdot: &DVector<f64>, gain: f64) -> usize {
    w.active.clear();
    w.active
        .extend((0..w.columns.len()).filter(|&r| w.columns[r].is_some()));
    w.selected_columns.clear();
    w.scale = 1.0;
    for (k, &r) in w.active.iter().enumerate() {
        let j = w.columns[r].unwrap_or_default();
        w.selected_columns.push(j);
        w.residual[k] = -gain * w.error[r] - qdot[j];
    }
    w.active.len()
}

/// The step `P Sᵀ y` of a damped last level that selects distinct coordinates `s` (the active
/// rows' `selected_columns`; b the others) with `y = (P_ss + k²I)⁻¹ ρ`, written into `step`
/// without factoring the a×a matrix: for the orthogonal projector P, `M = P + k²I` has the
/// inverse `N = βI + (α − β)P` (α = 1/(1 + k²), β = 1/k²), and the inverse of its principal
/// block is `M_ss⁻¹ = N_ss − N_sb N_bb⁻¹ N_bs`, so that only the b×b block `N_bb` is factored:
/// `y = βρ + (α − β)[P(Sᵀρ − Bᵀt)]_s` with `N_bb t = (α − β)[P Sᵀρ]_b`, and the step is
/// `α P(Sᵀρ − Bᵀt)`, in P's range (the derivation is in the body). Returns `Ok(false)`
/// (nothing written) when a coordinate is selected twice or b is not the smaller side.
fn damped_selection(
    w: &mut Workspace,
    projector: &mut Projector,
    k2: f64,
    c: &mut Complement,
    step: &mut [f64],
) -> Result<bool, ()> {
    let n = c.selected.len();
    let columns = &w.selected_columns;
    let a = columns.len();
    c.selected.fill(false);
    for &j in columns {
        if c.selected[j] {
            return Ok(false);
        }
        c.selected[j] = true;
    }
    c.rows.clear();
    c.rows.extend((0..n).filter(|&j| !c.selected[j]));
    let b = c.rows.len();
    if b >= a {
        return Ok(false);
    }
    let (alpha, beta) = (1.0 / (1.0 + k2), 1.0 / k2);
    let g = alpha - beta;
    let rho = &w.residual[..a];
    // u = P Sᵀρ
    c.full.fill(0.0);
    for (&j, &r) in columns.iter().zip(rho) {
        c.full[j] = r;
    }
    projector.apply(&c.full, &mut c.projected);
    // N_bb t = g u_b, N_bb = βI + g P_bb
    let (block, t) = (&mut c.block[..b * b], &mut c.small[..b]);
    projector.block(&c.rows, block);
    for x in block.iter_mut() {
        *x *= g;
    }
    for (k, &jk) in c.rows.iter().enumerate() {
        t[k] = g * c.projected[jk];
        block[k + k * b] += beta;
    }
    dense::cholesky(block, b)?;
    dense::solve_lower(block, b, t);
    dense::solve_lower_transposed(block, b, t);
    // y = βρ + g w_s with w = P(Sᵀρ − Bᵀt) = u − P_{:b} t, and step = P Sᵀy = αw: with
    // P Sᵀ S w = P w − P_{:b} w_b, P w = w and w_b = u_b − P_bb t = (β/g) t (from N_bb t = g u_b),
    // P Sᵀy = βu + g w − β P_{:b} t = (β + g) w = α w. t is up to β/α ≈ 1/k² times larger than
    // the step, so w's rounding leaves a part of that order outside P's range: projected once
    // more, as αPw, it keeps the levels above to working precision.
    projector.subtract_columns(&c.rows, t, &mut c.projected);
    for w in &mut c.projected {
        *w *= alpha;
    }
    projector.apply(&c.projected, step);
    Ok(true)
}

/// The Gram matrix `J̃J̃ᵀ` (a×a, column-major) of `J̃ᵀ` (n×a), by [`dense::gram`].
fn fill_gram(projected_t: &[f64], n: usize, gram: &mut [f64]) {
    let a = projected_t.len() / n;
    dense::gram(projected_t, a, n, n, 1.0, gram);
}

/// `coefficients = (J̃J̃ᵀ + k²I)⁻¹ residual` by an in-place Cholesky factorisation (faer) of
/// the a×a Gram matrix plus `k2` on its diagonal: the damped step of a level whose projector
/// is not needed, with no rank decision.
fn damped_solve(w: &mut Workspace, a: usize, k2: f64) -> Result<(), ()> {
    let gram = &mut w.gram[..a * a];
    for d in 0..a {
        gram[d + d * a] += k2;
    }
    dense::cholesky(gram, a)?;
    let y = &mut w.coefficients[..a];
    y.copy_from_slice(&w.residual[..a]);
    dense::solve_lower(gram, a, y);
    dense::solve_lower_transposed(gram, a, y);
    Ok(())
}

/// The level's projector basis (`left`, n×r) and damped-step coefficients from the pivoted
/// Cholesky of its Gram matrix; `Ok(None)` when the rank decision is not certified or the
/// dropped rows are not negligible (the caller then uses the eigendecomposition).
fn pivoted(w: &mut Workspace, n: usize, a: usize, k2: f64) -> Result<Option<usize>, ()> {
    let Some(rank) = w.pivoted.factor(&w.gram[..a * a], a, TAU, k2) else {
        return Ok(None);
    };
    let projected_t = &w.projected_t[..n * a];
    let (left, z) = (&mut w.left[..n * rank], &mut w.coefficients[..rank]);
    w.pivoted.basis(projected_t, n, a, left);
    w.pivoted
        .coefficients(&w.gram[..a * a], a, k2, &w.residual[..a], z)?;
    w.pivoted.reorthonormalize(left, n, z)?;
    if rank < a {
        let dropped = w.pivoted.dropped(projected_t, n, a, left);
        if dropped > MODEL_TOLERANCE * MODEL_TOLERANCE * w.pivoted.largest() {
            return Ok(None);
        }
    }
    Ok(Some(rank))
}

/// `J̃ᵀ = U Σ Vᵀ` from the eigendecomposition `J̃J̃ᵀ = V Σ² Vᵀ` (faer's self-adjoint EVD of
/// the a×a Gram matrix filled by [`fill_gram`]), with `U = J̃ᵀ V Σ⁻¹` over the singular values
/// above tolerance (zero columns elsewhere).
fn decompose(w: &mut Workspace, n: usize, a: usize) -> Result<(), ()> {
    dense::mirror(&mut w.gram[..a * a], a);
    let gram = MatRef::from_column_major_slice(&w.gram[..a * a], a, a);
    let vectors = MatMut::from_column_major_slice_mut(&mut w.right[..a * a], a, a);
    let values = DiagMut::from_slice_mut(&mut w.singular[..a]);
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
    for s in &mut w.singular[..a] {
        *s = s.max(0.0).sqrt();
    }
    let largest = w.singular[..a].iter().fold(0.0_f64, |m, &s| m.max(s));
    let projected_t = DMatrixView::from_slice(&w.projected_t[..n * a], n, a);
    for j in 0..a {
        let s = w.singular[j];
        let right = DVectorView::from_slice(&w.right[j * a..(j + 1) * a], a);
        let mut column = nalgebra::DVectorViewMut::from_slice(&mut w.left[j * n..(j + 1) * n], n);
        if s > RANK_TOLERANCE * largest {
            column.gemv(1.0 / s, &projected_t, &right, 0.0);
        } else {
            column.fill(0.0);
        }
    }
    Ok(())
}
