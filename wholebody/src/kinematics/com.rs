//! The robot's centre of mass and its Jacobian (MuJoCo's `subtree_com` and
//! `mj_jacSubtreeCom` on the root body — not body 0, whose subtree includes world-fixed masses).

use super::jacobian::{check_columns, dof_column};
use crate::model::{Data, Model, ModelError};
use nalgebra::{Matrix3xX, Vector3};

/// World position (m) of the centre of mass of the robot (the root body's subtree), as of the
/// last [`forward_kinematics`](super::forward_kinematics).
pub fn com(model: &Model, data: &Data) -> Vector3<f64> {
    data.subtree_com[model.root_body]
}

/// Writes into `jac` (3×nv) the Jacobian of the robot's centre of mass: its world-frame
/// velocity per unit of each velocity entry. Column `d` is the mass-weighted velocity of the
/// part of the robot that dof `d` moves, i.e. `m_sub/M` times the velocity of that part's CoM.
pub fn com_jacobian(
    model: &Model,
    data: &Data,
    jac: &mut Matrix3xX<f64>,
) -> Result<(), ModelError> {
    check_columns(model, jac.ncols())?;
    for (d, column) in jac.as_mut_slice().chunks_exact_mut(3).enumerate() {
        let linear = match model.dof_com_body[d] {
            Some(body) => {
                let (linear, _) = dof_column(model, data, d, &data.subtree_com[body]);
                linear * model.dof_com_share[d]
            }
            None => Vector3::zeros(),
        };
        column.copy_from_slice(linear.as_slice());
    }
    Ok(())
}
