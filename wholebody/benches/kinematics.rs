//! Kinematics per control step on the HRP-2-class model: forward kinematics alone, forward
//! kinematics + every site Jacobian + the CoM Jacobian (the unit of work the stack of tasks needs
//! each step), and one stack-of-tasks step (forward kinematics + a four-level solve: feet and
//! CoM, a 6-D head-camera pose standing in for the gaze task, joint limits, posture). MuJoCo's own calls for the same work are timed by `bench/kinematics_vs_mujoco.py`;
//! bench/README.md ("Kinematics") has both and their ratio.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Matrix3xX, Matrix6xX};
use std::hint::black_box;
use vigil_wholebody::kinematics::{com, com_jacobian, forward_kinematics, frame_jacobian};
use vigil_wholebody::sot::{
    ComTask, FramePoseTask, JointLimitTask, Level, PostureTask, Stack, Task,
};
use vigil_wholebody::{Data, Frame, Model};

const MODEL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../datasets/robots/hrp2c/hrp2c.model.json"
);

fn kinematics(c: &mut Criterion) {
    let model = Model::from_json_file(MODEL).expect("the committed hrp2c model loads");
    let mut data = Data::new(&model);
    let q = model.keyframe("home").expect("home keyframe").clone();
    let mut jac = Matrix6xX::zeros(model.nv);
    let mut jac_com = Matrix3xX::zeros(model.nv);
    let mut group = c.benchmark_group("hrp2c kinematics");
    group.bench_function("fk", |b| {
        b.iter(|| forward_kinematics(&model, &mut data, black_box(q.as_slice())).unwrap())
    });
    group.bench_function("fk + site jacobians + com jacobian", |b| {
        b.iter(|| {
            forward_kinematics(&model, &mut data, black_box(q.as_slice())).unwrap();
            for s in 0..model.sites.len() {
                frame_jacobian(&model, &data, Frame::Site(s), &mut jac).unwrap();
                black_box(&jac);
            }
            com_jacobian(&model, &data, &mut jac_com).unwrap();
            black_box(&jac_com);
        })
    });
    group.bench_function(
        "sot step: fk + solve (feet+com 15 / camera 6 / limits 30 / posture 30)",
        |b| {
            let mut stack = four_levels(&model, &mut data);
            let mut qdot = nalgebra::DVector::zeros(model.nv);
            b.iter(|| {
                forward_kinematics(&model, &mut data, black_box(q.as_slice())).unwrap();
                stack.solve(&model, &data, &mut qdot).unwrap();
                black_box(&qdot);
            })
        },
    );
    group.finish();
}

/// Feet and CoM (level 0), the head camera pose (level 1), joint limits (level 2), the home
/// posture (level 3), with targets a few centimetres from the home pose.
fn four_levels(model: &Model, data: &mut Data) -> Stack {
    let home = model.keyframe("home").unwrap().clone();
    forward_kinematics(model, data, home.as_slice()).unwrap();
    let shift = nalgebra::Translation3::new(0.01, -0.01, 0.02);
    let mut top: Vec<Box<dyn Task>> = Vec::new();
    for foot in ["left_foot", "right_foot"] {
        let frame = Frame::Site(model.site_id(foot).unwrap());
        top.push(Box::new(FramePoseTask::new(
            model,
            foot,
            frame,
            shift * data.frame_pose(frame),
        )));
    }
    let target = com(model, data) + nalgebra::Vector3::new(0.02, 0.0, -0.01);
    top.push(Box::new(ComTask::new(model, target, false)));
    let camera = Frame::Camera(model.camera_id("head_camera").unwrap());
    let gaze = FramePoseTask::new(model, "gaze", camera, shift * data.frame_pose(camera));
    let posture = PostureTask::new(model, home);
    let levels = vec![
        Level::new(top, 10.0, 1e-3),
        Level::new(vec![Box::new(gaze)], 5.0, 1e-2),
        Level::new(vec![Box::new(JointLimitTask::new(model, 0.05))], 10.0, 1e-2),
        Level::new(vec![Box::new(posture)], 1.0, 1e-2),
    ];
    Stack::new(model, levels).unwrap()
}

criterion_group!(benches, kinematics);
criterion_main!(benches);
