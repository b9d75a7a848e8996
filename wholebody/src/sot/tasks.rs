//! Built-in tasks: a frame pose, all six rows or a selection of them (feet, hands, head,
//! attitudes), the centre of mass (3-D or its ground projection), a posture, and joint-limit
//! avoidance.

use super::{SotError, Task};
use crate::kinematics::{com, com_jacobian, frame_jacobian};
use crate::model::{Data, Frame, JointKind, Model};
use nalgebra::{
    DMatrixViewMut, DVector, DVectorViewMut, Isometry3, Matrix3xX, Matrix6xX, Vector3, Vector6,
};

fn model_error(task: &str) -> impl FnOnce(crate::ModelError) -> SotError + '_ {
    move |source| SotError::Model {
        task: task.to_string(),
        source,
    }
}

/// Which of a [`FramePoseTask`]'s six rows are kept: position x, y, z (rows 0–2) then rotation
/// vector x, y, z (rows 3–5), all in the world frame. The kept rows stay in that order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PoseComponents {
    mask: u8,
}

impl PoseComponents {
    /// All six rows: the full pose.
    pub const fn all() -> Self {
        PoseComponents { mask: 0b11_1111 }
    }

    /// The position rows 0–2 only (m, world); the orientation is left free.
    pub const fn position() -> Self {
        PoseComponents { mask: 0b00_0111 }
    }

    /// The rotation-vector rows 3–5 only (rad, world); the position is left free.
    pub const fn orientation() -> Self {
        PoseComponents { mask: 0b11_1000 }
    }

    /// Any selection: `position[k]` keeps position axis k (world x, y, z), `rotation[k]` the
    /// rotation vector's axis k.
    pub const fn axes(position: [bool; 3], rotation: [bool; 3]) -> Self {
        let mut mask = 0;
        let mut k = 0;
        while k < 3 {
            mask |= (position[k] as u8) << k | (rotation[k] as u8) << (k + 3);
            k += 1;
        }
        PoseComponents { mask }
    }

    /// Number of kept rows (0–6).
    pub const fn dim(self) -> usize {
        self.mask.count_ones() as usize
    }

    /// Whether row `row` (0–5) of the full pose task is kept.
    pub const fn contains(self, row: usize) -> bool {
        row < 6 && self.mask & (1 << row) != 0
    }

    /// The kept rows of the full task, in increasing order.
    fn rows(self) -> impl Iterator<Item = usize> {
        (0..6).filter(move |&row| self.contains(row))
    }
}

/// Drives a frame to a target pose in the world frame, or only the selected
/// [`PoseComponents`] of it. Full error (6): position difference `p − p*` (m, world), then the
/// rotation vector of `R·R*ᵀ` (rad, world); full Jacobian: the frame's world-aligned 6×nv
/// Jacobian (exact for the position rows, first order for the rotation rows). The task's error
/// and Jacobian are the selected rows of these, in order; the target's unselected part is
/// ignored.
pub struct FramePoseTask {
    name: String,
    frame: Frame,
    components: PoseComponents,
    /// Target pose in the world frame.
    pub target: Isometry3<f64>,
    jac: Matrix6xX<f64>,
}

impl FramePoseTask {
    /// A full (6-D) pose task on `frame` of `model`, towards `target` (world frame).
    pub fn new(model: &Model, name: &str, frame: Frame, target: Isometry3<f64>) -> Self {
        Self::with_components(model, name, frame, target, PoseComponents::all())
    }

    /// A pose task on `frame` of `model` towards `target` (world frame) that keeps only the
    /// rows of `components` (e.g. [`PoseComponents::orientation`] for an attitude task).
    pub fn with_components(
        model: &Model,
        name: &str,
        frame: Frame,
        target: Isometry3<f64>,
        components: PoseComponents,
    ) -> Self {
        FramePoseTask {
            name: name.to_string(),
            frame,
            components,
            target,
            jac: Matrix6xX::zeros(model.nv),
        }
    }

    /// The rows this task keeps.
    pub fn components(&self) -> PoseComponents {
        self.components
    }
}

impl Task for FramePoseTask {
    fn name(&self) -> &str {
        &self.name
    }

    fn dim(&self) -> usize {
        self.components.dim()
    }

    fn error(
        &mut self,
        _: &Model,
        data: &Data,
        mut e: DVectorViewMut<'_, f64>,
    ) -> Result<(), SotError> {
        let pose = data.frame_pose(self.frame);
        let dp = pose.translation.vector - self.target.translation.vector;
        let dr = (pose.rotation * self.target.rotation.inverse()).scaled_axis();
        let full = Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z);
        for (k, row) in self.components.rows().enumerate() {
            e[k] = full[row];
        }
        Ok(())
    }

    fn jacobian(
        &mut self,
        model: &Model,
        data: &Data,
        mut jac: DMatrixViewMut<'_, f64>,
    ) -> Result<(), SotError> {
        frame_jacobian(model, data, self.frame, &mut self.jac).map_err(model_error(&self.name))?;
        if self.components == PoseComponents::all() {
            copy_rows(&mut jac, self.jac.as_slice(), 6);
        } else {
            for (k, row) in self.components.rows().enumerate() {
                jac.row_mut(k).copy_from(&self.jac.row(row));
            }
        }
        Ok(())
    }
}

/// Drives the robot's centre of mass (root-body subtree) to a target (world frame, m): all
/// three coordinates, or only x and y (its ground projection) when built with `planar`.
pub struct ComTask {
    /// Target CoM in the world frame (z ignored when planar).
    pub target: Vector3<f64>,
    dim: usize,
    jac: Matrix3xX<f64>,
}

impl ComTask {
    /// A CoM task towards `target`; `planar` keeps only the x and y rows.
    pub fn new(model: &Model, target: Vector3<f64>, planar: bool) -> Self {
        ComTask {
            target,
            dim: if planar { 2 } else { 3 },
            jac: Matrix3xX::zeros(model.nv),
        }
    }
}

impl Task for ComTask {
    fn name(&self) -> &str {
        "com"
    }

    fn dim(&self) -> usize {
        self.dim
    }

    fn error(
        &mut self,
        model: &Model,
        data: &Data,
        mut e: DVectorViewMut<'_, f64>,
    ) -> Result<(), SotError> {
        let c = com(model, data) - self.target;
        e.copy_from(&c.rows(0, self.dim));
        Ok(())
    }

    fn jacobian(
        &mut self,
        model: &Model,
        data: &Data,
        mut jac: DMatrixViewMut<'_, f64>,
    ) -> Result<(), SotError> {
        com_jacobian(model, data, &mut self.jac).map_err(model_error("com"))?;
        copy_rows(&mut jac, self.jac.as_slice(), 3);
        Ok(())
    }
}

/// Drives every hinge and slide joint to a reference posture (the free joint is left alone).
/// Error: `q − q*` per actuated joint (rad or m, joint order) at the configuration of the last
/// forward kinematics; Jacobian: the selection of their velocity columns.
pub struct PostureTask {
    /// Reference configuration (length nq; free-joint entries ignored).
    pub target: DVector<f64>,
    joints: Vec<(usize, usize)>,
}

impl PostureTask {
    /// A posture task towards `target` (length nq).
    pub fn new(model: &Model, target: DVector<f64>) -> Self {
        let joints = model
            .joints
            .iter()
            .filter(|j| j.kind != JointKind::Free)
            .map(|j| (j.qpos_adr, j.dof_adr))
            .collect();
        PostureTask { target, joints }
    }
}

impl Task for PostureTask {
    fn name(&self) -> &str {
        "posture"
    }

    fn dim(&self) -> usize {
        self.joints.len()
    }

    fn error(
        &mut self,
        _: &Model,
        data: &Data,
        mut e: DVectorViewMut<'_, f64>,
    ) -> Result<(), SotError> {
        let q = data.configuration();
        for (row, &(a, _)) in self.joints.iter().enumerate() {
            e[row] = q[a] - self.target[a];
        }
        Ok(())
    }

    fn jacobian(
        &mut self,
        _: &Model,
        _: &Data,
        mut jac: DMatrixViewMut<'_, f64>,
    ) -> Result<(), SotError> {
        zero(&mut jac);
        for (row, &(_, d)) in self.joints.iter().enumerate() {
            jac[(row, d)] = 1.0;
        }
        Ok(())
    }

    fn selection(&self, _: &Model, _: &Data, columns: &mut [Option<usize>]) -> bool {
        for (c, &(_, d)) in columns.iter_mut().zip(&self.joints) {
            *c = Some(d);
        }
        true
    }
}

/// Keeps every limited hinge and slide joint at least `margin` inside its range, as one-sided
/// velocity bounds (a velocity damper): with `lo' = lo + margin`, `hi' = hi − margin` and the
/// level's rate λ, each joint's velocity must satisfy
///
/// ```text
/// −λ (q − lo') ≤ q̇ ≤ λ (hi' − q)
/// ```
///
/// so that a joint approaches `lo'` or `hi'` no faster than exponentially at rate λ and never
/// crosses it (a joint already beyond it is pushed back at that rate). A row is active — it
/// asks for the bound's velocity, error `q − lo'` or `q − hi'` — only when the stack's
/// solution without it violates its bound ([`Task::enforce_bounds`]); otherwise it is a zero
/// row. The velocity is then continuous: a bound takes over exactly where the unconstrained
/// velocity reaches it, and lets go when the motion turns away from the limit.
///
/// An equality task active in a buffer zone, the earlier design, held a joint on the buffer's
/// edge even when every lower level pulled it away from the limit, and released it with a
/// velocity jump when the levels above moved it out (a 0.25 rad/s step of the chest pitch in
/// one 5 ms tick while walking with a gaze task: a 17 cm spike of the multibody ZMP).
///
/// Why this and not ViSP's gradient projection (`vpServo::secondaryTaskJointLimitAvoidance`,
/// a gradient applied in the null space of the main task): there the limits have the lowest
/// priority, so a main task that drives a joint into its limit wins; here the limits can rank
/// above the feet and CoM.
pub struct JointLimitTask {
    /// Per limited joint: its qpos and dof addresses and the range inside its margins,
    /// `[lo + margin, hi − margin]`.
    joints: Vec<(usize, usize, [f64; 2])>,
    /// Per row: which bound is active (`Bound::Free` when none).
    active: Vec<Bound>,
}

/// Which side of a joint-limit row is active.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Bound {
    Free,
    Lower,
    Upper,
}

/// A velocity beyond its bound by no more than this (rad/s or m/s) counts as on it: the
/// solution of a pass with the row active meets the bound to rounding.
const BOUND_TOLERANCE: f64 = 1e-9;

impl JointLimitTask {
    /// Joint-limit avoidance for every limited non-free joint of `model`, keeping `margin`
    /// (rad or m) from each limit (clamped to half the range).
    pub fn new(model: &Model, margin: f64) -> Self {
        let joints: Vec<_> = model
            .joints
            .iter()
            .filter(|j| j.kind != JointKind::Free)
            .filter_map(|j| {
                j.range.map(|[lo, hi]| {
                    let margin = margin.min(0.5 * (hi - lo));
                    (j.qpos_adr, j.dof_adr, [lo + margin, hi - margin])
                })
            })
            .collect();
        let active = vec![Bound::Free; joints.len()];
        JointLimitTask { joints, active }
    }

    /// The error of row `row` at configuration `q`: `q − lo'` or `q − hi'` for an active
    /// bound, 0 for a free row.
    fn row_error(&self, q: &[f64], row: usize) -> f64 {
        let (a, _, [low, high]) = self.joints[row];
        match self.active[row] {
            Bound::Free => 0.0,
            Bound::Lower => q[a] - low,
            Bound::Upper => q[a] - high,
        }
    }

    /// Activates row `row` if `qdot` violates one of its bounds at rate `gain`.
    fn activate(&mut self, q: &[f64], qdot: &[f64], gain: f64, row: usize) -> bool {
        let (a, d, [low, high]) = self.joints[row];
        if self.active[row] != Bound::Free {
            return false;
        }
        if qdot[d] < -gain * (q[a] - low) - BOUND_TOLERANCE {
            self.active[row] = Bound::Lower;
        } else if qdot[d] > gain * (high - q[a]) + BOUND_TOLERANCE {
            self.active[row] = Bound::Upper;
        } else {
            return false;
        }
        true
    }

    /// Number of active rows (bounds that held at the last solve).
    pub fn active_rows(&self) -> usize {
        self.active.iter().filter(|b| **b != Bound::Free).count()
    }
}

impl Task for JointLimitTask {
    fn name(&self) -> &str {
        "joint limits"
    }

    fn dim(&self) -> usize {
        self.joints.len()
    }

    fn error(
        &mut self,
        _: &Model,
        data: &Data,
        mut e: DVectorViewMut<'_, f64>,
    ) -> Result<(), SotError> {
        for row in 0..self.joints.len() {
            e[row] = self.row_error(data.configuration(), row);
        }
        Ok(())
    }

    fn jacobian(
        &mut self,
        _: &Model,
        _: &Data,
        mut jac: DMatrixViewMut<'_, f64>,
    ) -> Result<(), SotError> {
        zero(&mut jac);
        for row in 0..self.joints.len() {
            if self.active[row] != Bound::Free {
                jac[(row, self.joints[row].1)] = 1.0;
            }
        }
        Ok(())
    }

    fn selection(&self, _: &Model, _: &Data, columns: &mut [Option<usize>]) -> bool {
        for (row, c) in columns.iter_mut().enumerate() {
            *c = (self.active[row] != Bound::Free).then_some(self.joints[row].1);
        }
        true
    }

    fn has_bounds(&self) -> bool {
        true
    }

    fn reset_bounds(&mut self) {
        self.active.fill(Bound::Free);
    }

    fn enforce_bounds(&mut self, _: &Model, data: &Data, qdot: &DVector<f64>, gain: f64) -> usize {
        let q = data.configuration();
        (0..self.joints.len())
            .filter(|&row| self.activate(q, qdot.as_slice(), gain, row))
            .count()
    }
}

/// Copies into `jac` (k×nv) the first k rows of the column-major `src` (`ld` ≥ k rows per
/// column), column by column (nalgebra's `copy_from` between views copies entry by entry).
pub(super) fn copy_rows(jac: &mut DMatrixViewMut<'_, f64>, src: &[f64], ld: usize) {
    // The usual row counts as fixed-size copies (a copy of a slice of run-time length is a
    // call to memcpy per column).
    match jac.nrows() {
        6 => copy_fixed::<6>(jac, src, ld),
        3 => copy_fixed::<3>(jac, src, ld),
        2 => copy_fixed::<2>(jac, src, ld),
        k => {
            for (j, mut column) in jac.column_iter_mut().enumerate() {
                column
                    .as_mut_slice()
                    .copy_from_slice(&src[j * ld..j * ld + k]);
            }
        }
    }
}

/// [`copy_rows`] for K rows.
fn copy_fixed<const K: usize>(jac: &mut DMatrixViewMut<'_, f64>, src: &[f64], ld: usize) {
    for (j, mut column) in jac.column_iter_mut().enumerate() {
        let to: &mut [f64; K] = column
            .as_mut_slice()
            .try_into()
            .expect("a column of K rows");
        *to = src[j * ld..j * ld + K].try_into().expect("K rows");
    }
}

/// Zeroes `jac` column by column (each column is contiguous; nalgebra's `fill` on a view walks
/// it entry by entry with its strides).
fn zero(jac: &mut DMatrixViewMut<'_, f64>) {
    for mut column in jac.column_iter_mut() {
        column.as_mut_slice().fill(0.0);
    }
}
