//! The Jacobians are the derivatives of forward kinematics: at random configurations of the
//! HRP-2-class model, central finite differences of site, camera and CoM positions and
//! orientations along each velocity direction match the analytic columns.

use nalgebra::{DVector, Matrix3xX, Matrix6xX, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vigil_wholebody::kinematics::{
    camera_jacobian, com, com_jacobian, forward_kinematics, frame_jacobian, integrate,
};
use vigil_wholebody::model::JointKind;
use vigil_wholebody::{Data, Frame, Model};

const MODEL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../datasets/robots/hrp2c/hrp2c.model.json"
);

fn model() -> Model {
    Model::from_json_file(MODEL).expect("the committed hrp2c model loads")
}

/// A random configuration: free-joint position in a 2 m box, a uniformly random unit
/// quaternion, every hinge uniformly within its limits.
fn random_q(model: &Model, rng: &mut ChaCha8Rng) -> DVector<f64> {
    let mut q = model.qpos0.clone();
    for joint in &model.joints {
        let a = joint.qpos_adr;
        match joint.kind {
            JointKind::Free => {
                for k in 0..3 {
                    q[a + k] = rng.random_range(-1.0..1.0);
                }
                let quat = loop {
                    let v: [f64; 4] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
                    let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
                    if n > 0.1 && n <= 1.0 {
                        break v.map(|x| x / n);
                    }
                };
                q.rows_mut(a + 3, 4).copy_from_slice(&quat);
            }
            _ => {
                let [lo, hi] = joint.range.expect("every hrp2c hinge is limited");
                q[a] = rng.random_range(lo..hi);
            }
        }
    }
    q
}

/// Central difference of frame position and orientation along dof `d`, as a 6-vector
/// (linear velocity, world angular velocity).
fn finite_difference(
    model: &Model,
    q: &DVector<f64>,
    d: usize,
    h: f64,
    pose_of: impl Fn(&Data) -> (Vector3<f64>, UnitQuaternion<f64>),
) -> (Vector3<f64>, Vector3<f64>) {
    let mut v = DVector::zeros(model.nv);
    v[d] = 1.0;
    let mut poses = [(Vector3::zeros(), UnitQuaternion::identity()); 2];
    for (pose, sign) in poses.iter_mut().zip([1.0, -1.0]) {
        let mut moved = q.clone();
        integrate(
            model,
            q.as_slice(),
            v.as_slice(),
            sign * h,
            moved.as_mut_slice(),
        )
        .unwrap();
        let mut data = Data::new(model);
        forward_kinematics(model, &mut data, moved.as_slice()).unwrap();
        *pose = pose_of(&data);
    }
    let linear = (poses[0].0 - poses[1].0) / (2.0 * h);
    let angular = (poses[0].1 * poses[1].1.inverse()).scaled_axis() / (2.0 * h);
    (linear, angular)
}

#[test]
fn frame_jacobians_are_derivatives_of_frame_poses() {
    let model = model();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let mut data = Data::new(&model);
    let mut jac = Matrix6xX::zeros(model.nv);
    let frames: Vec<Frame> = (0..model.sites.len())
        .map(Frame::Site)
        .chain((0..model.cameras.len()).map(Frame::Camera))
        .chain([Frame::Body(model.root_body)])
        .collect();
    let h = 1e-6;
    let mut worst = 0.0_f64;
    for _ in 0..10 {
        let q = random_q(&model, &mut rng);
        forward_kinematics(&model, &mut data, q.as_slice()).unwrap();
        for &frame in &frames {
            frame_jacobian(&model, &data, frame, &mut jac).unwrap();
            for d in 0..model.nv {
                let (linear, angular) = finite_difference(&model, &q, d, h, |data| {
                    let pose = data.frame_pose(frame);
                    (pose.translation.vector, pose.rotation)
                });
                let column = jac.column(d);
                worst = worst
                    .max((column.fixed_rows::<3>(0) - linear).amax())
                    .max((column.fixed_rows::<3>(3) - angular).amax());
            }
        }
    }
    assert!(
        worst < 1e-7,
        "largest Jacobian/finite-difference gap {worst:e}"
    );
}

#[test]
fn com_jacobian_is_the_derivative_of_the_com() {
    let model = model();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut data = Data::new(&model);
    let mut jac = Matrix3xX::zeros(model.nv);
    let mut worst = 0.0_f64;
    for _ in 0..10 {
        let q = random_q(&model, &mut rng);
        forward_kinematics(&model, &mut data, q.as_slice()).unwrap();
        com_jacobian(&model, &data, &mut jac).unwrap();
        for d in 0..model.nv {
            let (linear, _) = finite_difference(&model, &q, d, 1e-6, |data| {
                (com(&model, data), UnitQuaternion::identity())
            });
            worst = worst.max((jac.column(d) - linear).amax());
        }
    }
    assert!(
        worst < 1e-7,
        "largest CoM Jacobian/finite-difference gap {worst:e}"
    );
}

#[test]
fn free_joint_columns_are_world_linear_then_body_angular() {
    let model = model();
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let q = random_q(&model, &mut rng);
    let mut data = Data::new(&model);
    forward_kinematics(&model, &mut data, q.as_slice()).unwrap();
    let mut jac = Matrix6xX::zeros(model.nv);
    let root = model.root_body;
    frame_jacobian(&model, &data, Frame::Body(root), &mut jac).unwrap();
    let rot = data.body_rotation(root);
    for k in 0..3 {
        assert_eq!(jac.fixed_view::<3, 1>(0, k), Vector3::ith(k, 1.0));
        assert!((jac.fixed_view::<3, 1>(3, 3 + k) - rot.column(k)).amax() < 1e-15);
        assert!(jac.fixed_view::<3, 1>(0, 3 + k).amax() < 1e-15);
    }
}

#[test]
fn camera_jacobian_is_the_optical_frame_velocity_screw() {
    let model = model();
    let camera = model.camera_id("head_camera").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut data = Data::new(&model);
    let mut jac = Matrix6xX::zeros(model.nv);
    let h = 1e-6;
    let mut worst = 0.0_f64;
    for _ in 0..10 {
        let q = random_q(&model, &mut rng);
        forward_kinematics(&model, &mut data, q.as_slice()).unwrap();
        camera_jacobian(&model, &data, camera, &mut jac).unwrap();
        let pose = data.camera_optical_pose(camera);
        for d in 0..model.nv {
            // Finite differences of the optical frame, then expressed in it: v_c = Rᵀ ṗ, and
            // ω_c from the relative rotation R(−h)ᵀ R(+h).
            let mut v = DVector::zeros(model.nv);
            v[d] = 1.0;
            let mut poses = Vec::new();
            for sign in [1.0, -1.0] {
                let mut moved = q.clone();
                integrate(
                    &model,
                    q.as_slice(),
                    v.as_slice(),
                    sign * h,
                    moved.as_mut_slice(),
                )
                .unwrap();
                let mut moved_data = Data::new(&model);
                forward_kinematics(&model, &mut moved_data, moved.as_slice()).unwrap();
                poses.push(moved_data.camera_optical_pose(camera));
            }
            let linear = pose.rotation.inverse()
                * (poses[0].translation.vector - poses[1].translation.vector)
                / (2.0 * h);
            let angular =
                (poses[1].rotation.inverse() * poses[0].rotation).scaled_axis() / (2.0 * h);
            worst = worst
                .max((jac.fixed_view::<3, 1>(0, d) - linear).amax())
                .max((jac.fixed_view::<3, 1>(3, d) - angular).amax());
        }
    }
    assert!(
        worst < 1e-7,
        "largest camera Jacobian/finite-difference gap {worst:e}"
    );
}
