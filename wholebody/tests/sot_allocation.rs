//! The four-level step (feet + CoM / 10-D gaze / joint limits / posture), with its
//! per-step feature update (the servo's features and feed), allocates nothing — on both solver paths.

mod counting_alloc;
mod sot_common;

use nalgebra::DVector;
use sot_common::{GazeFeeder, MODEL, four_levels, scene};
use vigil_wholebody::kinematics::forward_kinematics;
use vigil_wholebody::sot::SolveMode;
use vigil_wholebody::{Data, Model};

#[global_allocator]
static GLOBAL: counting_alloc::Counting = counting_alloc::Counting;

#[test]
fn the_four_level_step_does_not_allocate() {
    let model = Model::from_json_file(MODEL).unwrap();
    let mut data = Data::new(&model);
    let home = model.keyframe("home").unwrap().clone();
    forward_kinematics(&model, &mut data, home.as_slice()).unwrap();
    let points = scene(&model, &data);
    let desired = [[0.05; 2]; 5];
    let mut feeder = GazeFeeder::new(5);
    let mut stack = four_levels(&model, &data, 0.3);
    let mut qdot = DVector::zeros(model.nv);
    for mode in [SolveMode::Fast, SolveMode::Reference] {
        stack.set_mode(mode);
        let before = counting_alloc::allocations();
        for _ in 0..10 {
            forward_kinematics(&model, &mut data, home.as_slice()).unwrap();
            feeder.feed(&mut stack, &data, &points, &desired);
            stack.solve(&model, &data, &mut qdot).unwrap();
        }
        let allocations = counting_alloc::allocations() - before;
        assert_eq!(
            allocations, 0,
            "{mode:?}: {allocations} allocations in 10 steps"
        );
        assert!(qdot.amax() > 0.0);
    }
}
