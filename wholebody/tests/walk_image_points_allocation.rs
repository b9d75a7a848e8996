//! The image-points task's per-step work (projection, interaction matrix, `L_s · J_c`) allocates
//! nothing after construction.

mod counting_alloc;

use vigil_wholebody::kinematics::forward_kinematics;
use vigil_wholebody::nalgebra::{DMatrix, DVector, Point3};
use vigil_wholebody::sot::Task;
use vigil_wholebody::walk::ImagePointsTask;
use vigil_wholebody::{Data, Model};

#[global_allocator]
static GLOBAL: counting_alloc::Counting = counting_alloc::Counting;

const MODEL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../datasets/robots/hrp2c/hrp2c.model.json"
);

#[test]
fn error_and_jacobian_do_not_allocate() {
    let model = Model::from_json_file(MODEL).unwrap();
    let camera = model.camera_id("head_camera").unwrap();
    let mut data = Data::new(&model);
    let home = model.keyframe("home").unwrap().clone();
    forward_kinematics(&model, &mut data, home.as_slice()).unwrap();
    let optical = data.camera_optical_pose(camera);
    let points = [[0.0, 0.0, 2.0], [0.3, 0.2, 2.2], [-0.25, 0.15, 1.8]]
        .iter()
        .map(|&[x, y, z]| optical * Point3::new(x, y, z))
        .collect();
    let mut task = ImagePointsTask::new(&model, camera, points, vec![[0.05, 0.0]; 3]).unwrap();
    let (mut e, mut jac) = (DVector::zeros(6), DMatrix::zeros(6, model.nv));
    let before = counting_alloc::allocations();
    for _ in 0..10 {
        task.error(&model, &data, e.rows_mut(0, 6)).unwrap();
        task.jacobian(&model, &data, jac.rows_mut(0, 6)).unwrap();
    }
    let allocations = counting_alloc::allocations() - before;
    assert_eq!(allocations, 0, "{allocations} allocations in 10 steps");
    assert!(e.amax() > 0.0 && jac.amax() > 0.0);
}
