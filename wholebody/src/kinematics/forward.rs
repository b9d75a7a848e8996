//! Forward kinematics: MuJoCo's `mj_kinematics` (body, site and camera poses) plus the dof
//! axes and anchors of `mj_comPos`, and the subtree centres of mass.

use crate::model::{Data, JointKind, Model, ModelError};
use nalgebra::{Isometry3, Quaternion, Translation3, Unit, UnitQuaternion, Vector3};

/// Computes, for configuration `q` (length `nq`, MuJoCo's qpos order), every world pose in
/// `data`, the world axis and anchor of every dof, and the centres of mass. A free joint's
/// quaternion (w, x, y, z) is normalised first (a zero one reads as the identity, as in MuJoCo).
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[f64]) -> Result<(), ModelError> {
    if q.len() != model.nq {
        return Err(ModelError::Dimension {
            what: "q",
            expected: model.nq,
            got: q.len(),
        });
    }
    data.check(model)?;
    data.q.copy_from_slice(q);
    for b in 1..model.bodies.len() {
        let body = &model.bodies[b];
        let parent = body.parent.expect("only the world has no parent");
        let first = body.joints.clone().next().map(|j| &model.joints[j]);
        let (mut pos, mut quat) = match first {
            Some(joint) if joint.kind == JointKind::Free => {
                let a = joint.qpos_adr;
                let quat = Quaternion::new(q[a + 3], q[a + 4], q[a + 5], q[a + 6]);
                let quat =
                    UnitQuaternion::try_new(quat, 1e-15).unwrap_or_else(UnitQuaternion::identity);
                let pos = Vector3::new(q[a], q[a + 1], q[a + 2]);
                let rot = quat.to_rotation_matrix();
                for k in 0..3 {
                    data.dof_axis[joint.dof_adr + k] = Vector3::ith(k, 1.0);
                    data.dof_axis[joint.dof_adr + 3 + k] = rot.matrix().column(k).into_owned();
                    data.dof_anchor[joint.dof_adr + k] = pos;
                    data.dof_anchor[joint.dof_adr + 3 + k] = pos;
                }
                (pos, quat)
            }
            _ => {
                let parent_pose = &data.body_pose[parent];
                let pos = parent_pose.translation.vector + data.body_rot[parent] * body.pos;
                // Most bodies are not turned in their parent: skip the identity product.
                let quat = if body.quat == UnitQuaternion::identity() {
                    parent_pose.rotation
                } else {
                    parent_pose.rotation * body.quat
                };
                (pos, quat)
            }
        };
        // A body with one hinge at its origin (the usual case): the hinge's world axis is the
        // same before and after its own rotation, so it is read off the body's final rotation
        // matrix, and the anchor is the body's origin.
        let single = model.joints.get(body.joints.start);
        if let Some(joint) = single.filter(|j| {
            body.joints.len() == 1 && j.kind == JointKind::Hinge && j.pos == Vector3::zeros()
        }) {
            let a = joint.qpos_adr;
            let local = UnitQuaternion::from_axis_angle(
                &Unit::new_unchecked(joint.axis),
                q[a] - model.qpos0[a],
            );
            // A product of unit quaternions is unit to rounding: MuJoCo's renormalisation after
            // each joint changes the result by ~1e-16 only, and is skipped here.
            quat *= local;
            let rot = quat.to_rotation_matrix().into_inner();
            data.dof_axis[joint.dof_adr] = rot * joint.axis;
            data.dof_anchor[joint.dof_adr] = pos;
            data.body_pose[b] = Isometry3::from_parts(Translation3::from(pos), quat);
            data.body_rot[b] = rot;
            data.body_com[b] = pos + rot * body.com;
            continue;
        }
        for j in body.joints.clone() {
            let joint = &model.joints[j];
            let a = joint.qpos_adr;
            let displacement = q[a] - model.qpos0[a];
            match joint.kind {
                JointKind::Free => {}
                JointKind::Hinge => {
                    let anchor = pos + quat * joint.pos;
                    data.dof_axis[joint.dof_adr] = quat * joint.axis;
                    data.dof_anchor[joint.dof_adr] = anchor;
                    let local = UnitQuaternion::from_axis_angle(
                        &Unit::new_unchecked(joint.axis),
                        displacement,
                    );
                    quat = UnitQuaternion::new_normalize(*(quat * local).quaternion());
                    pos = anchor - quat * joint.pos;
                }
                JointKind::Slide => {
                    let axis = quat * joint.axis;
                    data.dof_axis[joint.dof_adr] = axis;
                    data.dof_anchor[joint.dof_adr] = pos + quat * joint.pos;
                    pos += axis * displacement;
                }
            }
        }
        let rot = quat.to_rotation_matrix().into_inner();
        data.body_pose[b] = Isometry3::from_parts(Translation3::from(pos), quat);
        data.body_rot[b] = rot;
        data.body_com[b] = pos + rot * body.com;
    }
    for (pose, site) in data.site_pose.iter_mut().zip(&model.sites) {
        *pose = attach(
            &data.body_pose[site.body],
            &data.body_rot[site.body],
            &site.pos,
            &site.quat,
        );
    }
    for (pose, cam) in data.camera_pose.iter_mut().zip(&model.cameras) {
        *pose = attach(
            &data.body_pose[cam.body],
            &data.body_rot[cam.body],
            &cam.pos,
            &cam.quat,
        );
    }
    for (b, body) in model.bodies.iter().enumerate() {
        data.subtree_com[b] = data.body_com[b] * body.mass;
    }
    for b in (1..model.bodies.len()).rev() {
        let parent = model.bodies[b]
            .parent
            .expect("only the world has no parent");
        let weighted = data.subtree_com[b];
        data.subtree_com[parent] += weighted;
    }
    for b in 0..model.bodies.len() {
        let mass = model.subtree_mass[b];
        data.subtree_com[b] = if mass > 0.0 {
            data.subtree_com[b] / mass
        } else {
            data.body_pose[b].translation.vector
        };
    }
    Ok(())
}

/// The world pose of a frame at `pos`, `quat` in a body whose world pose is `body`.
fn attach(
    body: &Isometry3<f64>,
    rot: &nalgebra::Matrix3<f64>,
    pos: &Vector3<f64>,
    quat: &UnitQuaternion<f64>,
) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(body.translation.vector + rot * pos),
        body.rotation * quat,
    )
}
