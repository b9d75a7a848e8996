//! The gaze task as a specification: its Jacobian is the motion of the image features it is
//! fed (checked against finite differences of projected points), a stack with the feet and CoM
//! above it servoes five world points into place without moving the feet, and bad features are
//! rejected by name.

use nalgebra::{DMatrix, DVector};
use vigil_wholebody::kinematics::{com, forward_kinematics, integrate};
use vigil_wholebody::sot::{
    ComTask, FramePoseTask, GazeTask, Level, PostureTask, SotError, Stack, Task,
};
use vigil_wholebody::{Data, Frame, Model};

mod sot_common;

use sot_common::{MODEL, point_interaction, project, scene};

/// The home pose with the chest, neck and arms moved a little (every joint stays in range).
fn bent(model: &Model) -> DVector<f64> {
    let mut q = model.keyframe("home").unwrap().clone();
    for (name, dq) in [
        ("chest_yaw", 0.15),
        ("chest_pitch", 0.1),
        ("neck_yaw", -0.2),
        ("neck_pitch", 0.15),
        ("left_shoulder_pitch", -0.3),
        ("right_elbow", -0.4),
        ("left_knee", 0.2),
    ] {
        q[model.joints[model.joint_id(name).unwrap()].qpos_adr] += dq;
    }
    q
}

#[test]
fn the_jacobian_is_the_image_motion_of_the_points_it_is_fed() {
    let model = Model::from_json_file(MODEL).unwrap();
    let mut data = Data::new(&model);
    let camera = model.camera_id("head_camera").unwrap();
    let home = model.keyframe("home").unwrap().clone();
    forward_kinematics(&model, &mut data, home.as_slice()).unwrap();
    let points = scene(&model, &data);
    let q = bent(&model);
    forward_kinematics(&model, &mut data, q.as_slice()).unwrap();
    let mut task = GazeTask::new(&model, "gaze", camera, 10).unwrap();
    let l = point_interaction(&data, camera, &points);
    task.set_features(l.as_view(), &[0.0; 10]).unwrap();
    let mut jac = DMatrix::zeros(10, model.nv);
    task.jacobian(&model, &data, jac.as_view_mut()).unwrap();

    // Central differences of the projections along each velocity direction.
    let h = 1e-6;
    let (mut moved, mut v) = (q.clone(), DVector::zeros(model.nv));
    let mut numeric = DMatrix::zeros(10, model.nv);
    for j in 0..model.nv {
        let mut side = |sign: f64| {
            v.fill(0.0);
            v[j] = sign * h;
            integrate(
                &model,
                q.as_slice(),
                v.as_slice(),
                1.0,
                moved.as_mut_slice(),
            )
            .unwrap();
            forward_kinematics(&model, &mut data, moved.as_slice()).unwrap();
            project(&data, camera, &points)
        };
        let column = (side(1.0) - side(-1.0)) / (2.0 * h);
        numeric.set_column(j, &column);
    }
    let worst = (&jac - &numeric).amax();
    println!(
        "gaze Jacobian vs finite differences: {worst:e} (largest entry {:e})",
        numeric.amax()
    );
    assert!(worst < 1e-7 * numeric.amax().max(1.0), "{worst:e}");
    // The points really move in the image with the free joint, the chest and the neck.
    for name in ["chest_yaw", "neck_yaw", "neck_pitch"] {
        let d = model.joints[model.joint_id(name).unwrap()].dof_adr;
        assert!(numeric.column(d).amax() > 0.1, "{name}");
    }
}

/// Feet at their current poses and the CoM where it is (level 0).
fn feet_and_com(model: &Model, data: &Data) -> Level {
    let mut tasks: Vec<Box<dyn Task>> = Vec::new();
    for foot in ["left_foot", "right_foot"] {
        let frame = Frame::Site(model.site_id(foot).unwrap());
        let target = *data.frame_pose(frame);
        tasks.push(Box::new(FramePoseTask::new(model, foot, frame, target)));
    }
    tasks.push(Box::new(ComTask::new(model, com(model, data), false)));
    Level::new(tasks, 10.0, 1e-3)
}

#[test]
fn a_stack_with_feet_and_com_above_the_gaze_servoes_five_points_without_moving_the_feet() {
    let model = Model::from_json_file(MODEL).unwrap();
    let mut data = Data::new(&model);
    let camera = model.camera_id("head_camera").unwrap();
    let home = model.keyframe("home").unwrap().clone();
    // The desired image: the five points as seen from the bent pose; the robot starts at home.
    forward_kinematics(&model, &mut data, home.as_slice()).unwrap();
    let points = scene(&model, &data);
    forward_kinematics(&model, &mut data, bent(&model).as_slice()).unwrap();
    let desired = project(&data, camera, &points);
    forward_kinematics(&model, &mut data, home.as_slice()).unwrap();
    let feet: Vec<Frame> = ["left_foot", "right_foot"]
        .iter()
        .map(|f| Frame::Site(model.site_id(f).unwrap()))
        .collect();
    let start_feet: Vec<_> = feet.iter().map(|&f| *data.frame_pose(f)).collect();
    let gaze = GazeTask::new(&model, "gaze", camera, 10).unwrap();
    let levels = vec![
        feet_and_com(&model, &data),
        Level::new(vec![Box::new(gaze)], 5.0, 1e-3),
        Level::new(
            vec![Box::new(PostureTask::new(&model, home.clone()))],
            1.0,
            1e-2,
        ),
    ];
    let mut stack = Stack::new(&model, levels).unwrap();
    let mut alone = Stack::new(&model, vec![feet_and_com(&model, &data)]).unwrap();

    let (mut q, mut next) = (home.clone(), home.clone());
    let (mut qdot, mut qdot_alone) = (DVector::zeros(model.nv), DVector::zeros(model.nv));
    let start_error = (project(&data, camera, &points) - &desired).norm();
    let mut worst_priority = 0.0_f64;
    for _ in 0..300 {
        forward_kinematics(&model, &mut data, q.as_slice()).unwrap();
        let s = project(&data, camera, &points);
        let l = point_interaction(&data, camera, &points);
        let task = stack.task_mut::<GazeTask>(1, 0).unwrap();
        task.set_features(l.as_view(), (s - &desired).as_slice())
            .unwrap();
        stack.solve(&model, &data, &mut qdot).unwrap();
        alone.solve(&model, &data, &mut qdot_alone).unwrap();
        let j1 = &stack.jacobian(0);
        worst_priority = worst_priority.max((j1 * &qdot - j1 * &qdot_alone).amax());
        integrate(
            &model,
            q.as_slice(),
            qdot.as_slice(),
            0.005,
            next.as_mut_slice(),
        )
        .unwrap();
        std::mem::swap(&mut q, &mut next);
    }
    forward_kinematics(&model, &mut data, q.as_slice()).unwrap();
    let end_error = (project(&data, camera, &points) - &desired).norm();
    let drift = feet
        .iter()
        .zip(&start_feet)
        .map(|(&f, start)| {
            let pose = data.frame_pose(f);
            let dp = (pose.translation.vector - start.translation.vector).amax();
            let dr = (pose.rotation * start.rotation.inverse()).angle();
            dp.max(dr)
        })
        .fold(0.0_f64, f64::max);
    println!(
        "gaze: image error {start_error:e} -> {end_error:e} in 1.5 s; feet drift {drift:e}; \
         J1 q̇ change from the lower levels {worst_priority:e}"
    );
    assert!(
        start_error > 0.1,
        "the desired image is too close ({start_error:e})"
    );
    assert!(
        end_error < 0.01 * start_error,
        "image error {start_error:e} -> {end_error:e}"
    );
    assert!(drift < 1e-6, "the feet moved by {drift:e} (m or rad)");
    assert!(
        worst_priority < 1e-10,
        "the gaze changed J1 q̇ by {worst_priority:e}"
    );
}

#[test]
fn features_of_the_wrong_shape_or_non_finite_are_rejected_by_field() {
    let model = Model::from_json_file(MODEL).unwrap();
    let camera = model.camera_id("head_camera").unwrap();
    let mut task = GazeTask::new(&model, "gaze", camera, 4).unwrap();
    let l = DMatrix::from_element(4, 6, 0.5);
    task.set_features(l.as_view(), &[0.1; 4]).unwrap();

    let wrong = DMatrix::zeros(4, 5);
    let err = task.set_features(wrong.as_view(), &[0.0; 4]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "task \"gaze\": interaction: expected a 4×6 matrix, got 4×5"
    );
    let mut nan = l.clone();
    nan[(2, 3)] = f64::NAN;
    let err = task.set_features(nan.as_view(), &[0.0; 4]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "task \"gaze\": interaction: entry (2, 3) is NaN"
    );
    let err = task.set_features(l.as_view(), &[0.0; 3]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "task \"gaze\": error: expected 4 entries, got 3"
    );
    let err = task
        .set_features(l.as_view(), &[0.0, f64::INFINITY, 0.0, 0.0])
        .unwrap_err();
    assert_eq!(err.to_string(), "task \"gaze\": error: entry 1 is inf");
    // A rejected call keeps the previous features.
    assert_eq!(task.interaction(), &l);

    assert!(matches!(
        GazeTask::new(&model, "gaze", 7, 10),
        Err(SotError::Model { .. })
    ));
    let err = GazeTask::new(&model, "gaze", camera, 0).err().unwrap();
    assert!(
        matches!(err, SotError::Features { field: "dim", .. }),
        "{err}"
    );
}

#[test]
fn an_unfed_gaze_task_has_no_active_rows() {
    let model = Model::from_json_file(MODEL).unwrap();
    let mut data = Data::new(&model);
    let home = model.keyframe("home").unwrap().clone();
    forward_kinematics(&model, &mut data, home.as_slice()).unwrap();
    let camera = model.camera_id("head_camera").unwrap();
    let gaze = GazeTask::new(&model, "gaze", camera, 10).unwrap();
    let mut stack = Stack::new(&model, vec![Level::new(vec![Box::new(gaze)], 5.0, 1e-3)]).unwrap();
    let mut qdot = DVector::from_element(model.nv, 1.0);
    stack.solve(&model, &data, &mut qdot).unwrap();
    assert_eq!(qdot.amax(), 0.0);
    assert_eq!(stack.jacobian(0).amax(), 0.0);
}
