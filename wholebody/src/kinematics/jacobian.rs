//! Frame and point Jacobians (MuJoCo's `mj_jac`, `mj_jacSite`, `mj_jacBody`): world-aligned,
//! linear rows at the point, angular rows of the body.

use crate::model::{Data, DofMotion, Frame, Model, ModelError};
use nalgebra::{Matrix6xX, Vector3};

/// Writes into `jac` (6×nv) the Jacobian of a point `point` (world frame, m) rigidly attached
/// to body `body`: rows 0–2 give its world-frame linear velocity, rows 3–5 the body's
/// world-frame angular velocity, per unit of each velocity entry. Uses the dof axes of the last
/// [`forward_kinematics`](super::forward_kinematics).
pub fn point_jacobian(
    model: &Model,
    data: &Data,
    body: usize,
    point: &Vector3<f64>,
    jac: &mut Matrix6xX<f64>,
) -> Result<(), ModelError> {
    model.frame_body(Frame::Body(body))?;
    check_columns(model, jac.ncols())?;
    // One memset of the contiguous storage (nalgebra's `fill` stores entry by entry through
    // its generic iterator: most of this function's time before).
    jac.as_mut_slice().fill(0.0);
    let mut dof = model.body_last_dof[body];
    while let Some(d) = dof {
        let (linear, angular) = dof_column(model, data, d, point);
        jac.fixed_view_mut::<3, 1>(0, d).copy_from(&linear);
        jac.fixed_view_mut::<3, 1>(3, d).copy_from(&angular);
        dof = model.dof_parent[d];
    }
    Ok(())
}

/// Writes into `jac` (6×nv) the Jacobian of `frame` at its origin (as `mj_jacSite` for a site,
/// `mj_jacBody` for a body); for a camera, the MuJoCo camera frame's origin.
pub fn frame_jacobian(
    model: &Model,
    data: &Data,
    frame: Frame,
    jac: &mut Matrix6xX<f64>,
) -> Result<(), ModelError> {
    let body = model.frame_body(frame)?;
    let origin = data.frame_pose(frame).translation.vector;
    point_jacobian(model, data, body, &origin, jac)
}

/// Linear and angular velocity of `point` per unit velocity of dof `d`.
#[inline]
pub(crate) fn dof_column(
    model: &Model,
    data: &Data,
    d: usize,
    point: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let axis = data.dof_axis[d];
    match model.dof_motion[d] {
        DofMotion::WorldLinear(_) | DofMotion::Slide(_) => (axis, Vector3::zeros()),
        DofMotion::BodyAngular(_) | DofMotion::Hinge(_) => {
            (axis.cross(&(point - data.dof_anchor[d])), axis)
        }
    }
}

pub(crate) fn check_columns(model: &Model, got: usize) -> Result<(), ModelError> {
    if got != model.nv {
        return Err(ModelError::Dimension {
            what: "jacobian columns",
            expected: model.nv,
            got,
        });
    }
    Ok(())
}

/// Writes into `jac` (6×nv) the Jacobian of camera `camera`'s OpenCV/ViSP optical frame
/// (x right, y down, z forward) expressed in that frame: rows 0–2 the linear velocity of the
/// camera centre, rows 3–5 the angular velocity, both in optical-frame coordinates — the
/// camera velocity screw `(v, ω)` of ViSP's interaction matrices, per unit of each velocity
/// entry.
pub fn camera_jacobian(
    model: &Model,
    data: &Data,
    camera: usize,
    jac: &mut Matrix6xX<f64>,
) -> Result<(), ModelError> {
    frame_jacobian(model, data, Frame::Camera(camera), jac)?;
    let world_from_optical = data
        .camera_optical_pose(camera)
        .rotation
        .to_rotation_matrix();
    let optical_from_world = world_from_optical.matrix().transpose();
    // Only the columns of the camera body's chain of dofs are non-zero.
    let mut dof = model.body_last_dof[model.frame_body(Frame::Camera(camera))?];
    while let Some(d) = dof {
        let mut column = jac.column_mut(d);
        let linear = optical_from_world * column.fixed_rows::<3>(0);
        let angular = optical_from_world * column.fixed_rows::<3>(3);
        column.fixed_rows_mut::<3>(0).copy_from(&linear);
        column.fixed_rows_mut::<3>(3).copy_from(&angular);
        dof = model.dof_parent[d];
    }
    Ok(())
}
