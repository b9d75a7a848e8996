//! Loading the HRP-2-class model: what the committed file holds, and the errors a malformed
//! file produces (each names the file, the field and the reason).

use vigil_wholebody::kinematics::{com, forward_kinematics};
use vigil_wholebody::model::JointKind;
use vigil_wholebody::{Data, Model, ModelError};

const MODEL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../datasets/robots/hrp2c/hrp2c.model.json"
);

fn text() -> String {
    std::fs::read_to_string(MODEL).unwrap()
}

fn error_of(text: &str) -> String {
    Model::from_json_str(text, "bad.json")
        .unwrap_err()
        .to_string()
}

#[test]
fn hrp2c_has_a_free_pelvis_and_30_hinges_at_hrp2_scale() {
    let model = Model::from_json_file(MODEL).unwrap();
    assert_eq!((model.nq, model.nv), (37, 36));
    assert_eq!(model.bodies[model.root_body].name, "pelvis");
    assert_eq!(model.joints[0].kind, JointKind::Free);
    let hinges = model
        .joints
        .iter()
        .filter(|j| j.kind == JointKind::Hinge)
        .count();
    assert_eq!(hinges, 30);
    assert!((model.mass() - 58.0).abs() < 1e-9, "mass {}", model.mass());
    assert_eq!(model.sole, Some([0.24, 0.14]));
    let camera = &model.cameras[model.camera_id("head_camera").unwrap()];
    assert_eq!(camera.resolution, [320, 240]);
    assert!((camera.fovy - 60f64.to_radians()).abs() < 1e-12);
    // f = (240/2) / tan(30°), principal point at the centre of the 320×240 image.
    let pinhole = camera.intrinsics(None).unwrap();
    assert!(
        (pinhole.px - 120.0 * 3f64.sqrt()).abs() < 1e-9,
        "{pinhole:?}"
    );
    assert_eq!([pinhole.u0, pinhole.v0], [159.5, 119.5]);
    assert_eq!(pinhole.size, Some([320, 240]));
}

#[test]
fn home_pose_puts_both_soles_on_the_floor_and_the_com_between_them() {
    let model = Model::from_json_file(MODEL).unwrap();
    let mut data = Data::new(&model);
    let home = model.keyframe("home").unwrap();
    forward_kinematics(&model, &mut data, home.as_slice()).unwrap();
    let left = data
        .site_pose(model.site_id("left_foot").unwrap())
        .translation
        .vector;
    let right = data
        .site_pose(model.site_id("right_foot").unwrap())
        .translation
        .vector;
    assert!(
        left.z.abs() < 1e-4 && right.z.abs() < 1e-4,
        "soles at {left} {right}"
    );
    let c = com(&model, &data);
    let [length, _] = model.sole.unwrap();
    assert!(
        (c.x - left.x).abs() < length / 2.0 && c.y.abs() < 1e-12,
        "CoM {c}"
    );
}

#[test]
fn a_missing_file_is_reported_with_its_path() {
    let err = Model::from_json_file("/nonexistent/robot.json").unwrap_err();
    assert!(matches!(err, ModelError::Io { .. }));
    assert!(
        err.to_string()
            .starts_with("/nonexistent/robot.json: cannot read"),
        "{err}"
    );
}

#[test]
fn a_file_of_another_format_is_rejected() {
    let err = error_of(&text().replace("\"vigil.robot-model\"", "\"urdf\""));
    assert!(
        err.starts_with("bad.json: format: \"urdf\" is not"),
        "{err}"
    );
}

#[test]
fn a_missing_field_is_named() {
    let err = error_of(&text().replace("\"nv\":", "\"nv_\":"));
    assert!(err.contains("missing field `nv`"), "{err}");
}

#[test]
fn a_ball_joint_is_reported_as_unsupported() {
    let err = error_of(&text().replacen("\"type\": \"hinge\"", "\"type\": \"ball\"", 1));
    assert!(
        err.contains("joints[1].type: joint type \"ball\" is not supported"),
        "{err}"
    );
}

#[test]
fn a_parent_after_its_child_is_rejected() {
    let err = error_of(&text().replacen("\"parent\": 1,", "\"parent\": 5,", 1));
    assert!(
        err.contains("bodies[2].parent: parent 5 does not come before body 2"),
        "{err}"
    );
}

#[test]
fn a_zero_quaternion_is_rejected() {
    let err = error_of(&text().replacen(
        "\"quat\": [1.0, 0.0, 0.0, 0.0], \"mass\": 10.4",
        "\"quat\": [0.0, 0.0, 0.0, 0.0], \"mass\": 10.4",
        1,
    ));
    assert!(
        err.contains("bodies[1].quat: quaternion has zero norm"),
        "{err}"
    );
}

#[test]
fn a_wrong_length_q_is_rejected() {
    let model = Model::from_json_file(MODEL).unwrap();
    let mut data = Data::new(&model);
    let err = forward_kinematics(&model, &mut data, &[0.0; 36]).unwrap_err();
    assert_eq!(err.to_string(), "q: expected 37, got 36");
}
