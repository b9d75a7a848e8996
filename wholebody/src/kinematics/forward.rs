//! Forward kinematics: MuJoCo's `mj_kinematics` (body, site and camera poses) plus the dof
//! axes and anchors of `mj_comPos`, and the subtree centres of mass.
//!
//! The common body — one hinge at its origin about a coordinate axis of its frame, as every
//! hinge of the project's humanoid is — takes a cheaper road than MuJoCo's. Its rotation
//! matrix is its parent's (times the body's fixed turn, if it has one) turned about that axis,
//! which mixes two columns, instead of being rebuilt from its quaternion; the quaternion is
//! turned with the eight non-zero terms of the product only, which gives the full product's
//! value bit for bit (but for the sign of a zero). The matrix and the quaternion then agree to
//! rounding rather than exactly: ≤ 1.1e-15 per entry over hrp2c's chains at random
//! configurations, as far as either is from MuJoCo's. Every other arrangement (several joints,
//! slide joints, a hinge off the body origin or about a skew axis, no joint) takes MuJoCo's
//! road, as before.

use crate::model::{Body, Data, Joint, JointKind, Model, ModelError};
use nalgebra::{Isometry3, Matrix3, Quaternion, Translation3, Unit, UnitQuaternion, Vector3};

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
        match &model.joints[body.joints.clone()] {
            [joint] if joint.kind == JointKind::Hinge && is_zero(&joint.pos) => {
                let angle = q[joint.qpos_adr] - model.qpos0[joint.qpos_adr];
                match coordinate_axis(&joint.axis) {
                    Some(0) => aligned_hinge::<0>(data, b, parent, body, joint, angle),
                    Some(1) => aligned_hinge::<1>(data, b, parent, body, joint, angle),
                    Some(_) => aligned_hinge::<2>(data, b, parent, body, joint, angle),
                    None => centred_hinge(data, b, parent, body, joint, angle),
                }
            }
            [joint] if joint.kind == JointKind::Free => free_body(data, b, body, joint, q),
            _ => general_body(model, data, b, parent, body, q),
        }
        // The first term of the subtree centres of mass, while the body's is at hand.
        data.subtree_com[b] = data.body_com[b] * body.mass;
    }
    data.subtree_com[0] = data.body_com[0] * model.bodies[0].mass;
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
    // Children come after their parent, so when the reverse sweep reaches a body its subtree's
    // sum is complete: pass it up, then turn it into a centre.
    for b in (0..model.bodies.len()).rev() {
        let weighted = data.subtree_com[b];
        if let Some(parent) = model.bodies[b].parent {
            data.subtree_com[parent] += weighted;
        }
        let mass = model.subtree_mass[b];
        data.subtree_com[b] = if mass > 0.0 {
            weighted / mass
        } else {
            data.body_pose[b].translation.vector
        };
    }
    Ok(())
}

/// The bits of `x` without its sign: 0 for ±0, `1.0f64.to_bits()` for ±1. The tests of a
/// model's constants below compare these as integers, which takes fewer instructions than
/// floating-point comparisons (each of which also tests for NaN) and means the same.
#[inline(always)]
fn magnitude_bits(x: f64) -> u64 {
    x.to_bits() & !(1 << 63)
}

/// Whether every component of `v` is ±0.
#[inline(always)]
fn is_zero(v: &Vector3<f64>) -> bool {
    magnitude_bits(v.x) | magnitude_bits(v.y) | magnitude_bits(v.z) == 0
}

/// Which coordinate axis `axis` is (±x, ±y or ±z, exactly), if any.
#[inline(always)]
fn coordinate_axis(axis: &Vector3<f64>) -> Option<usize> {
    const ONE: u64 = 1.0f64.to_bits();
    match [axis.x, axis.y, axis.z].map(magnitude_bits) {
        [ONE, 0, 0] => Some(0),
        [0, ONE, 0] => Some(1),
        [0, 0, ONE] => Some(2),
        _ => None,
    }
}

/// Whether `quat` is the identity rotation (either sign), as `== UnitQuaternion::identity()`
/// tells, without a call.
#[inline(always)]
fn unturned(quat: &UnitQuaternion<f64>) -> bool {
    let q = quat.quaternion();
    magnitude_bits(q.w) == 1.0f64.to_bits() && is_zero(&q.imag())
}

/// `origin + rot · offset`, skipping the product for the many zero offsets of a model (body
/// origins on their parent's, centres of mass on their body's). Always inlined: the compiler
/// left it out of line in the three copies of [`aligned_hinge`], which cost ~1.4k
/// instructions per call of [`forward_kinematics`] on hrp2c.
#[inline(always)]
fn offset(origin: &Vector3<f64>, rot: &Matrix3<f64>, offset: &Vector3<f64>) -> Vector3<f64> {
    if is_zero(offset) {
        *origin
    } else {
        origin + rot * offset
    }
}

/// Stores body `b`'s world pose, rotation matrix and centre of mass.
#[inline(always)]
fn place(
    data: &mut Data,
    b: usize,
    body: &Body,
    pos: Vector3<f64>,
    quat: UnitQuaternion<f64>,
    rot: Matrix3<f64>,
) {
    data.body_com[b] = offset(&pos, &rot, &body.com);
    data.body_pose[b] = Isometry3::from_parts(Translation3::from(pos), quat);
    data.body_rot[b] = rot;
}

/// A body with one hinge at its origin about its frame's axis `K` (±): the hinge's world axis
/// is column `K` of the rotation, the same before and after its own turn, and its anchor is the
/// body origin. One copy per axis, so that the columns and components it mixes are known where
/// it is compiled.
fn aligned_hinge<const K: usize>(
    data: &mut Data,
    b: usize,
    parent: usize,
    body: &Body,
    joint: &Joint,
    angle: f64,
) {
    // The joint's rotation is (cos θ/2, sin θ/2 · axis), as `UnitQuaternion::from_axis_angle`
    // makes it; its axis is ±e_K, so the sign goes into the sine. Taken first: the call to
    // `sincos` clobbers every floating-point register, and nothing else is loaded yet.
    let (sin, cos) = (angle / 2.0).sin_cos();
    let sin = sin * joint.axis[K];
    let parent_pose = &data.body_pose[parent];
    let pos = offset(
        &parent_pose.translation.vector,
        &data.body_rot[parent],
        &body.pos,
    );
    // Most bodies are not turned in their parent: the parent's frame is theirs before the joint.
    let (quat, mut rot) = if unturned(&body.quat) {
        (*parent_pose.rotation.quaternion(), data.body_rot[parent])
    } else {
        let quat = parent_pose.rotation * body.quat;
        (*quat.quaternion(), quat.to_rotation_matrix().into_inner())
    };
    let [px, py, pz, pw] = [quat.i, quat.j, quat.k, quat.w];
    // `quat * (cos, sin · e_K)` without its products by zero: the sums left have two terms, so
    // their order does not matter and the result is the full product's. A product of unit
    // quaternions is unit to rounding: MuJoCo's renormalisation after each joint changes the
    // result by ~1e-16 only, and is skipped here.
    let quat = match K {
        0 => Quaternion::new(
            pw * cos - px * sin,
            pw * sin + px * cos,
            py * cos + pz * sin,
            pz * cos - py * sin,
        ),
        1 => Quaternion::new(
            pw * cos - py * sin,
            px * cos - pz * sin,
            pw * sin + py * cos,
            px * sin + pz * cos,
        ),
        _ => Quaternion::new(
            pw * cos - pz * sin,
            px * cos + py * sin,
            py * cos - px * sin,
            pw * sin + pz * cos,
        ),
    };
    // cos θ and sin θ from the half angle's: the elementary rotation then carries the square
    // norm of the joint's quaternion as `to_rotation_matrix` would, so the matrix keeps track
    // of the quaternion down the chain.
    let (c, s) = (cos * cos - sin * sin, 2.0 * cos * sin);
    // Turning about e_K mixes the other two columns, I = K + 1 and J = K + 2 (mod 3).
    let (i, j) = ((K + 1) % 3, (K + 2) % 3);
    for r in 0..3 {
        let (ri, rj) = (rot[(r, i)], rot[(r, j)]);
        rot[(r, i)] = ri * c + rj * s;
        rot[(r, j)] = rj * c - ri * s;
    }
    data.dof_axis[joint.dof_adr] = rot.column(K) * joint.axis[K];
    data.dof_anchor[joint.dof_adr] = pos;
    place(data, b, body, pos, UnitQuaternion::new_unchecked(quat), rot);
}

/// Body `body`'s origin and rotation before its joints: its parent's frame moved by the body's
/// fixed offset and turn.
#[inline(always)]
fn parent_frame(data: &Data, parent: usize, body: &Body) -> (Vector3<f64>, UnitQuaternion<f64>) {
    let parent_pose = &data.body_pose[parent];
    let pos = offset(
        &parent_pose.translation.vector,
        &data.body_rot[parent],
        &body.pos,
    );
    let quat = if unturned(&body.quat) {
        parent_pose.rotation
    } else {
        parent_pose.rotation * body.quat
    };
    (pos, quat)
}

/// A body with one hinge at its origin about a skew axis: as [`aligned_hinge`], with the
/// rotation matrix made from the quaternion.
fn centred_hinge(data: &mut Data, b: usize, parent: usize, body: &Body, joint: &Joint, angle: f64) {
    let (pos, quat) = parent_frame(data, parent, body);
    let local = UnitQuaternion::from_axis_angle(&Unit::new_unchecked(joint.axis), angle);
    // Not renormalised, as in `aligned_hinge`.
    let quat = quat * local;
    let rot = quat.to_rotation_matrix().into_inner();
    data.dof_axis[joint.dof_adr] = rot * joint.axis;
    data.dof_anchor[joint.dof_adr] = pos;
    place(data, b, body, pos, quat, rot);
}

/// A body whose one joint is free (as a validated model's free joints all are): its pose is
/// the joint's, its rotation matrix made once from the joint's quaternion.
fn free_body(data: &mut Data, b: usize, body: &Body, joint: &Joint, q: &[f64]) {
    let (pos, quat) = free_pose(data, joint, q);
    place(data, b, body, pos, quat, data.body_rot[b]);
}

/// A free joint's pose from `q` (position, then quaternion), and its dof axes and anchors: the
/// translational dofs move along the world axes, the rotational ones turn about the body's.
/// Its rotation matrix is left in `data.body_rot[joint.body]`.
fn free_pose(data: &mut Data, joint: &Joint, q: &[f64]) -> (Vector3<f64>, UnitQuaternion<f64>) {
    let a = joint.qpos_adr;
    let quat = Quaternion::new(q[a + 3], q[a + 4], q[a + 5], q[a + 6]);
    let quat = UnitQuaternion::try_new(quat, 1e-15).unwrap_or_else(UnitQuaternion::identity);
    let pos = Vector3::new(q[a], q[a + 1], q[a + 2]);
    let rot = quat.to_rotation_matrix().into_inner();
    for k in 0..3 {
        data.dof_axis[joint.dof_adr + k] = Vector3::ith(k, 1.0);
        data.dof_axis[joint.dof_adr + 3 + k] = rot.column(k).into_owned();
        data.dof_anchor[joint.dof_adr + k] = pos;
        data.dof_anchor[joint.dof_adr + 3 + k] = pos;
    }
    data.body_rot[joint.body] = rot;
    (pos, quat)
}

/// Any other body (no joint, several, slides, a hinge off the body origin): MuJoCo's joint by
/// joint composition, each hinge's quaternion renormalised.
fn general_body(model: &Model, data: &mut Data, b: usize, parent: usize, body: &Body, q: &[f64]) {
    let first = body.joints.clone().next().map(|j| &model.joints[j]);
    let (mut pos, mut quat) = match first {
        Some(joint) if joint.kind == JointKind::Free => free_pose(data, joint, q),
        _ => parent_frame(data, parent, body),
    };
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
                let local =
                    UnitQuaternion::from_axis_angle(&Unit::new_unchecked(joint.axis), displacement);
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
    place(data, b, body, pos, quat, rot);
}

/// The world pose of a frame at `pos`, `quat` in a body whose world pose is `body`.
fn attach(
    body: &Isometry3<f64>,
    rot: &Matrix3<f64>,
    pos: &Vector3<f64>,
    quat: &UnitQuaternion<f64>,
) -> Isometry3<f64> {
    // Sites are mostly not turned in their body: skip the identity product.
    let rotation = if unturned(quat) {
        body.rotation
    } else {
        body.rotation * quat
    };
    Isometry3::from_parts(
        Translation3::from(offset(&body.translation.vector, rot, pos)),
        rotation,
    )
}
