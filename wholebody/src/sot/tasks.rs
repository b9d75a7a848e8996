//! Built-in tasks: a 6-D frame pose (feet, hands, head), the centre of mass (3-D or its
//! ground projection), a posture, and joint-limit avoidance.

use super::{SotError, Task};
use crate::kinematics::{com, com_jacobian, frame_jacobian};
use crate::model::{Data, Frame, JointKind, Model};
use nalgebra::{DMatrixViewMut, DVector, DVectorViewMut, Isometry3, Matrix3xX, Matrix6xX, Vector3};

fn model_error(task: &str) -> impl FnOnce(crate::ModelError) -> SotError + '_ {
    move |source| SotError::Model {
        task: task.to_string(),
        source,
    }
}

/// Drives a frame to a target pose in the world frame. Error (6): position difference
/// `p − p*` (m, world), then the rotation vector of `R·R*ᵀ` (rad, world); Jacobian: the frame's
/// world-aligned 6×nv Jacobian (exact for the position rows, first order for the rotation rows).
pub struct FramePoseTask {
    name: String,
    frame: Frame,
    /// Target pose in the world frame.
    pub target: Isometry3<f64>,
    jac: Matrix6xX<f64>,
}

impl FramePoseTask {
    /// A pose task on `frame` of `model`, towards `target` (world frame).
    pub fn new(model: &Model, name: &str, frame: Frame, target: Isometry3<f64>) -> Self {
        FramePoseTask {
            name: name.to_string(),
            frame,
            target,
            jac: Matrix6xX::zeros(model.nv),
        }
    }
}

impl Task for FramePoseTask {
    fn name(&self) -> &str {
        &self.name
    }

    fn dim(&self) -> usize {
        6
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
        e.fixed_rows_mut::<3>(0).copy_from(&dp);
        e.fixed_rows_mut::<3>(3).copy_from(&dr);
        Ok(())
    }

    fn jacobian(
        &mut self,
        model: &Model,
        data: &Data,
        mut jac: DMatrixViewMut<'_, f64>,
    ) -> Result<(), SotError> {
        frame_jacobian(model, data, self.frame, &mut self.jac).map_err(model_error(&self.name))?;
        jac.copy_from(&self.jac);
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
        jac.copy_from(&self.jac.rows(0, self.dim));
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

/// Keeps every limited hinge and slide joint inside its range, as an equality task that is
/// active only near the limits: for a joint with range `[lo, hi]` and buffer `margin`, the
/// row's error is `q − (hi − margin)` above `hi − margin`, `q − (lo + margin)` below
/// `lo + margin`, and the row (error and Jacobian) is zero in between. Put at the top of the
/// stack, it pushes joints back out of the buffer zone at the level's rate, and lower levels
/// can only move them inside it.
///
/// Why this and not ViSP's gradient projection (`vpServo::secondaryTaskJointLimitAvoidance`,
/// a gradient applied in the null space of the main task): there the limits have the lowest
/// priority, so a main task that drives a joint into its limit wins; here the limits can rank
/// above the feet and CoM, at the price of a velocity that switches on when a joint enters the
/// buffer (no smooth activation).
pub struct JointLimitTask {
    margin: f64,
    joints: Vec<(usize, usize, [f64; 2])>,
}

impl JointLimitTask {
    /// Joint-limit avoidance for every limited non-free joint of `model`, with a buffer of
    /// `margin` (rad or m) inside each limit (clamped to half the range).
    pub fn new(model: &Model, margin: f64) -> Self {
        let joints = model
            .joints
            .iter()
            .filter(|j| j.kind != JointKind::Free)
            .filter_map(|j| j.range.map(|range| (j.qpos_adr, j.dof_adr, range)))
            .collect();
        JointLimitTask { margin, joints }
    }

    /// The signed distance into the buffer zone of joint row `row` at configuration `q`
    /// (0 when outside the buffers).
    fn excess(&self, q: &[f64], row: usize) -> f64 {
        let (a, _, [lo, hi]) = self.joints[row];
        let margin = self.margin.min(0.5 * (hi - lo));
        if q[a] > hi - margin {
            q[a] - (hi - margin)
        } else if q[a] < lo + margin {
            q[a] - (lo + margin)
        } else {
            0.0
        }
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
            e[row] = self.excess(data.configuration(), row);
        }
        Ok(())
    }

    fn jacobian(
        &mut self,
        _: &Model,
        data: &Data,
        mut jac: DMatrixViewMut<'_, f64>,
    ) -> Result<(), SotError> {
        zero(&mut jac);
        for row in 0..self.joints.len() {
            if self.excess(data.configuration(), row) != 0.0 {
                jac[(row, self.joints[row].1)] = 1.0;
            }
        }
        Ok(())
    }

    fn selection(&self, _: &Model, data: &Data, columns: &mut [Option<usize>]) -> bool {
        for (row, c) in columns.iter_mut().enumerate() {
            let active = self.excess(data.configuration(), row) != 0.0;
            *c = active.then_some(self.joints[row].1);
        }
        true
    }
}

/// Zeroes `jac` column by column (each column is contiguous; nalgebra's `fill` on a view walks
/// it entry by entry with its strides).
fn zero(jac: &mut DMatrixViewMut<'_, f64>) {
    for mut column in jac.column_iter_mut() {
        column.as_mut_slice().fill(0.0);
    }
}
