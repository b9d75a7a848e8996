//! Moving a configuration along a velocity (MuJoCo's `mj_integratePos`).

use crate::model::{JointKind, Model, ModelError};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// Writes into `out` (length `nq`) the configuration reached from `q` (length `nq`) after
/// moving at velocity `v` (length `nv`) for `dt` seconds: hinge and slide entries advance by
/// `v·dt`; a free joint's position by its world-frame linear velocity, its quaternion by the
/// rotation `exp(ω·dt)` of its body-frame angular velocity ω (right-multiplied, then
/// normalised).
pub fn integrate(
    model: &Model,
    q: &[f64],
    v: &[f64],
    dt: f64,
    out: &mut [f64],
) -> Result<(), ModelError> {
    for (what, expected, got) in [
        ("q", model.nq, q.len()),
        ("v", model.nv, v.len()),
        ("out", model.nq, out.len()),
    ] {
        if expected != got {
            return Err(ModelError::Dimension {
                what,
                expected,
                got,
            });
        }
    }
    for joint in &model.joints {
        let (a, d) = (joint.qpos_adr, joint.dof_adr);
        match joint.kind {
            JointKind::Hinge | JointKind::Slide => out[a] = q[a] + v[d] * dt,
            JointKind::Free => {
                for k in 0..3 {
                    out[a + k] = q[a + k] + v[d + k] * dt;
                }
                let quat = UnitQuaternion::new_normalize(Quaternion::new(
                    q[a + 3],
                    q[a + 4],
                    q[a + 5],
                    q[a + 6],
                ));
                let turn = UnitQuaternion::from_scaled_axis(
                    Vector3::new(v[d + 3], v[d + 4], v[d + 5]) * dt,
                );
                let moved = quat * turn;
                out[a + 3] = moved.w;
                out[a + 4] = moved.i;
                out[a + 5] = moved.j;
                out[a + 6] = moved.k;
            }
        }
    }
    Ok(())
}
