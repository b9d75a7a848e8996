//! The image-points (gaze-like) task: its error is the pinhole projection of the points in the
//! head camera's optical frame, and its Jacobian is the derivative of that error (checked
//! against central finite differences along every degree of freedom). A point that cannot be
//! projected is an error naming the task, the point and why.

use vigil_wholebody::kinematics::{forward_kinematics, integrate};
use vigil_wholebody::nalgebra::{DMatrix, DVector, Point3};
use vigil_wholebody::sot::{SotError, Task};
use vigil_wholebody::walk::ImagePointsTask;
use vigil_wholebody::{Data, Model};

const MODEL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../datasets/robots/hrp2c/hrp2c.model.json"
);

fn setup() -> (Model, DVector<f64>, ImagePointsTask) {
    let model = Model::from_json_file(MODEL).unwrap();
    let mut q = model.keyframe("home").unwrap().clone();
    for (i, x) in q.iter_mut().enumerate().skip(7) {
        *x += 0.05 * ((i as f64) * 1.7).sin();
    }
    let camera = model.camera_id("head_camera").unwrap();
    let mut data = Data::new(&model);
    forward_kinematics(&model, &mut data, q.as_slice()).unwrap();
    let optical = data.camera_optical_pose(camera);
    let points = [
        (0.0, 0.0),
        (0.4, 0.3),
        (-0.5, 0.2),
        (0.3, -0.4),
        (-0.2, -0.3),
    ]
    .iter()
    .enumerate()
    .map(|(k, &(x, y))| optical * Point3::new(x, y, 1.5 + 0.2 * k as f64))
    .collect();
    let desired = vec![[0.01, -0.02]; 5];
    let task = ImagePointsTask::new(&model, camera, points, desired).unwrap();
    (model, q, task)
}

#[test]
fn the_error_is_the_pinhole_projection_minus_the_desired_point() {
    let (model, q, mut task) = setup();
    let mut data = Data::new(&model);
    forward_kinematics(&model, &mut data, q.as_slice()).unwrap();
    let mut e = DVector::zeros(task.dim());
    task.error(&model, &data, e.rows_mut(0, 10)).unwrap();
    let expected = [
        (0.0, 0.0),
        (0.4, 0.3),
        (-0.5, 0.2),
        (0.3, -0.4),
        (-0.2, -0.3),
    ];
    for (k, &(x, y)) in expected.iter().enumerate() {
        let z = 1.5 + 0.2 * k as f64;
        assert!((e[2 * k] - (x / z - 0.01)).abs() < 1e-12);
        assert!((e[2 * k + 1] - (y / z + 0.02)).abs() < 1e-12);
    }
}

#[test]
fn the_jacobian_matches_finite_differences_of_the_error() {
    let (model, q, mut task) = setup();
    let mut data = Data::new(&model);
    forward_kinematics(&model, &mut data, q.as_slice()).unwrap();
    let mut jac = DMatrix::zeros(10, model.nv);
    task.jacobian(&model, &data, jac.rows_mut(0, 10)).unwrap();
    let h = 1e-6;
    let mut worst = 0.0_f64;
    let (mut plus, mut minus) = (DVector::zeros(model.nq), DVector::zeros(model.nq));
    for dof in 0..model.nv {
        let mut v = DVector::zeros(model.nv);
        v[dof] = 1.0;
        integrate(&model, q.as_slice(), v.as_slice(), h, plus.as_mut_slice()).unwrap();
        integrate(&model, q.as_slice(), v.as_slice(), -h, minus.as_mut_slice()).unwrap();
        let mut error_at = |config: &DVector<f64>| {
            forward_kinematics(&model, &mut data, config.as_slice()).unwrap();
            let mut e = DVector::zeros(10);
            task.error(&model, &data, e.rows_mut(0, 10)).unwrap();
            e
        };
        let numeric = (error_at(&plus) - error_at(&minus)) / (2.0 * h);
        worst = worst.max((numeric - jac.column(dof)).amax());
    }
    println!("image-point Jacobian vs central differences: {worst:e}");
    assert!(worst < 1e-7, "{worst:e}");
}

/// How `error` and `jacobian` of a task on `points_in_camera` (m, head camera's optical frame
/// at the home configuration) reject it: `(field, reason)` of each one's
/// [`SotError::Features`], checked to name the task `image points`.
fn rejections(points_in_camera: &[[f64; 3]]) -> Vec<(&'static str, String)> {
    let model = Model::from_json_file(MODEL).unwrap();
    let camera = model.camera_id("head_camera").unwrap();
    let mut data = Data::new(&model);
    let home = model.keyframe("home").unwrap().clone();
    forward_kinematics(&model, &mut data, home.as_slice()).unwrap();
    let optical = data.camera_optical_pose(camera);
    let points = points_in_camera
        .iter()
        .map(|&[x, y, z]| optical * Point3::new(x, y, z))
        .collect::<Vec<_>>();
    let desired = vec![[0.0, 0.0]; points.len()];
    let mut task = ImagePointsTask::new(&model, camera, points, desired).unwrap();
    let m = task.dim();
    let mut e = DVector::zeros(m);
    let mut jac = DMatrix::zeros(m, model.nv);
    [
        task.error(&model, &data, e.rows_mut(0, m)).unwrap_err(),
        task.jacobian(&model, &data, jac.rows_mut(0, m))
            .unwrap_err(),
    ]
    .into_iter()
    .map(|error| match error {
        SotError::Features {
            task,
            field,
            reason,
        } => {
            assert_eq!(task, "image points");
            (field, reason)
        }
        other => panic!("expected a features error, got {other}"),
    })
    .collect()
}

#[test]
fn a_point_behind_the_camera_is_rejected_with_its_index() {
    for (field, reason) in rejections(&[[0.0, 0.0, 1.0], [0.1, 0.0, 2.0], [0.2, 0.1, -0.5]]) {
        assert_eq!(field, "points");
        assert!(
            reason.starts_with("point 2 is not in front of the camera"),
            "{reason}"
        );
    }
    for (field, reason) in rejections(&[[0.0, 0.0, 0.0]]) {
        assert_eq!(field, "points");
        assert!(
            reason.starts_with("point 0 is not in front of the camera"),
            "{reason}"
        );
    }
}

#[test]
fn a_non_finite_point_is_rejected_with_its_index() {
    for (field, reason) in rejections(&[[0.0, 0.0, 1.0], [f64::NAN, 0.0, 2.0]]) {
        assert_eq!(field, "points");
        assert!(reason.starts_with("point 1 is not finite"), "{reason}");
    }
}

#[test]
fn an_empty_point_list_and_an_unknown_camera_are_rejected() {
    let model = Model::from_json_file(MODEL).unwrap();
    let camera = model.camera_id("head_camera").unwrap();
    let point = Point3::new(0.0, 0.0, 1.0);
    let empty = ImagePointsTask::new(&model, camera, vec![point], vec![]);
    assert!(
        matches!(empty, Err(SotError::Features { field: "dim", .. })),
        "an empty list gives no feature row"
    );
    let unknown = ImagePointsTask::new(&model, camera + 100, vec![point], vec![[0.0, 0.0]]);
    assert!(matches!(unknown, Err(SotError::Model { .. })));
}
