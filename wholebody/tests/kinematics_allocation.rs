//! The control-loop calls allocate nothing: forward kinematics, frame and CoM Jacobians and a
//! stack-of-tasks solve are counted by a global allocator that records every allocation.

mod counting_alloc;

use nalgebra::{DVector, Matrix3xX, Matrix6xX, Vector3};
use vigil_wholebody::kinematics::{com, com_jacobian, forward_kinematics, frame_jacobian};
use vigil_wholebody::sot::{ComTask, FramePoseTask, Level, PostureTask, Stack, Task};
use vigil_wholebody::{Data, Frame, Model};

#[global_allocator]
static GLOBAL: counting_alloc::Counting = counting_alloc::Counting;

const MODEL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../datasets/robots/hrp2c/hrp2c.model.json"
);

#[test]
fn kinematics_and_the_stack_of_tasks_do_not_allocate() {
    let model = Model::from_json_file(MODEL).unwrap();
    let mut data = Data::new(&model);
    let home = model.keyframe("home").unwrap().clone();
    forward_kinematics(&model, &mut data, home.as_slice()).unwrap();
    let mut feet: Vec<Box<dyn Task>> = Vec::new();
    for foot in ["left_foot", "right_foot"] {
        let frame = Frame::Site(model.site_id(foot).unwrap());
        let target = *data.frame_pose(frame);
        feet.push(Box::new(FramePoseTask::new(&model, foot, frame, target)));
    }
    let target = com(&model, &data) + Vector3::new(0.01, 0.0, -0.01);
    feet.push(Box::new(ComTask::new(&model, target, false)));
    let posture = Box::new(PostureTask::new(&model, home.clone()));
    let mut stack = Stack::new(
        &model,
        vec![
            Level::new(feet, 10.0, 1e-3),
            Level::new(vec![posture], 1.0, 1e-2),
        ],
    )
    .unwrap();
    let mut jac = Matrix6xX::zeros(model.nv);
    let mut jac_com = Matrix3xX::zeros(model.nv);
    let mut qdot = DVector::zeros(model.nv);

    let before = counting_alloc::allocations();
    for _ in 0..10 {
        forward_kinematics(&model, &mut data, home.as_slice()).unwrap();
        for s in 0..model.sites.len() {
            frame_jacobian(&model, &data, Frame::Site(s), &mut jac).unwrap();
        }
        com_jacobian(&model, &data, &mut jac_com).unwrap();
        stack.solve(&model, &data, &mut qdot).unwrap();
    }
    let allocations = counting_alloc::allocations() - before;
    assert_eq!(
        allocations, 0,
        "{allocations} allocations in 10 control steps"
    );
    assert!(qdot.amax() > 0.0);
}
