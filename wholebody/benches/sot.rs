//! One stack-of-tasks step on the 30-DoF HRP-2-class model (issue 4's goal: ≤ 20 µs): four
//! levels — feet + CoM (15 rows) / a 10-D gaze task on five image points / joint limits (30
//! rows, active near the limits only) / posture (30 rows) — timed as forward kinematics +
//! feature update + solve, and the solve alone, for the default path (`SolveMode::Fast`:
//! certified pivoted Cholesky) and the reference path (`SolveMode::Reference`: one
//! eigendecomposition per level), in the same run. The baseline in another language (the same
//! kind of stack in C++ with Pinocchio and Eigen) is `bench/sot_vs_pinocchio.py`.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{DVector, Isometry3, Point3, Translation3, Vector3};
use std::hint::black_box;
use vigil_servo::feature::{DepthChoice, PointFeatures};
use vigil_servo::gaze::GazeFeed;
use vigil_servo::law::InteractionChoice;
use vigil_wholebody::kinematics::{com, forward_kinematics};
use vigil_wholebody::sot::{
    ComTask, FramePoseTask, GazeTask, JointLimitTask, Level, PostureTask, SolveMode, Stack, Task,
};
use vigil_wholebody::{Data, Frame, Model};

const MODEL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../datasets/robots/hrp2c/hrp2c.model.json"
);

/// Five world points in front of the head camera with their desired normalised image
/// coordinates, and the servo's features and feed the per-step update refills (the servo owns
/// image features and their interaction matrices).
struct Features {
    camera: usize,
    points: [Point3<f64>; 5],
    current: PointFeatures,
    desired: PointFeatures,
    feed: GazeFeed,
}

impl Features {
    fn new(model: &Model, data: &Data) -> Features {
        let camera = model.camera_id("head_camera").unwrap();
        let pose = data.camera_optical_pose(camera);
        let local = [
            [0.0, 0.0, 2.0],
            [0.3, 0.2, 2.2],
            [-0.25, 0.15, 1.8],
            [0.2, -0.3, 2.5],
            [-0.3, -0.2, 2.1],
        ];
        let points = local.map(|[x, y, z]| pose.transform_point(&Point3::new(x, y, z)));
        let xy = local.map(|[x, y, z]| [x / z + 0.05, y / z - 0.03]);
        let mut desired = PointFeatures::new("desired", 5);
        desired
            .set_from_image(&xy, &local.map(|[_, _, z]| z))
            .unwrap();
        Features {
            camera,
            points,
            current: PointFeatures::new("current", 5),
            desired,
            feed: GazeFeed::new(5, InteractionChoice::Current, DepthChoice::Current).unwrap(),
        }
    }

    /// The current point features `(X/Z, Y/Z)` in the optical frame at `data`.
    fn update(&mut self, data: &Data) {
        let pose = data.camera_optical_pose(self.camera).inverse();
        self.current.set_from_pose(&pose, &self.points).unwrap();
    }

    /// Their error and interaction matrix into the gaze task.
    fn feed(&mut self, stack: &mut Stack) {
        let gaze = stack.task_mut::<GazeTask>(1, 0).unwrap();
        self.feed
            .feed_visual(gaze, self.current.points(), self.desired.points())
            .unwrap();
    }
}

/// Feet and CoM a centimetre or two from the home pose (level 0), the gaze (level 1), joint
/// limits (level 2), the home posture (level 3).
fn four_levels(model: &Model, data: &Data) -> Stack {
    let shift = Translation3::new(0.01, -0.01, 0.02);
    let mut top: Vec<Box<dyn Task>> = Vec::new();
    for foot in ["left_foot", "right_foot"] {
        let frame = Frame::Site(model.site_id(foot).unwrap());
        let target: Isometry3<f64> = shift * data.frame_pose(frame);
        top.push(Box::new(FramePoseTask::new(model, foot, frame, target)));
    }
    let target = com(model, data) + Vector3::new(0.02, 0.0, -0.01);
    top.push(Box::new(ComTask::new(model, target, false)));
    let camera = model.camera_id("head_camera").unwrap();
    let gaze = GazeTask::new(model, "gaze", camera, 10).unwrap();
    let home = model.keyframe("home").unwrap().clone();
    let levels = vec![
        Level::new(top, 10.0, 1e-3),
        Level::new(vec![Box::new(gaze)], 5.0, 1e-2),
        Level::new(vec![Box::new(JointLimitTask::new(model, 0.05))], 10.0, 1e-2),
        Level::new(vec![Box::new(PostureTask::new(model, home))], 1.0, 1e-2),
    ];
    Stack::new(model, levels).unwrap()
}

fn sot(c: &mut Criterion) {
    let model = Model::from_json_file(MODEL).expect("the committed hrp2c model loads");
    let mut data = Data::new(&model);
    let home = model.keyframe("home").expect("home keyframe").clone();
    forward_kinematics(&model, &mut data, home.as_slice()).unwrap();
    let mut features = Features::new(&model, &data);
    let mut stack = four_levels(&model, &data);
    let mut qdot = DVector::zeros(model.nv);
    features.update(&data);
    features.feed(&mut stack);
    stack.solve(&model, &data, &mut qdot).unwrap();
    let active: Vec<usize> = (0..4)
        .map(|i| {
            let jac = stack.jacobian(i);
            (0..jac.nrows())
                .filter(|&r| jac.row(r).amax() > 0.0)
                .count()
        })
        .collect();
    println!("active rows per level: {active:?}");
    stack.set_mode(SolveMode::Reference);
    let mut reference = DVector::zeros(model.nv);
    stack.solve(&model, &data, &mut reference).unwrap();
    println!(
        "fast vs reference solve: relative difference {:e}",
        (&qdot - &reference).amax() / reference.amax()
    );

    let mut group = c.benchmark_group("hrp2c sot step");
    for (mode, label) in [
        (SolveMode::Fast, "fast"),
        (SolveMode::Reference, "reference"),
    ] {
        stack.set_mode(mode);
        group.bench_function(format!("fk + gaze features + solve ({label})"), |b| {
            b.iter(|| {
                forward_kinematics(&model, &mut data, black_box(home.as_slice())).unwrap();
                features.update(&data);
                features.feed(&mut stack);
                stack.solve(&model, &data, &mut qdot).unwrap();
                black_box(&qdot);
            })
        });
        group.bench_function(format!("solve ({label})"), |b| {
            b.iter(|| {
                stack.solve(&model, black_box(&data), &mut qdot).unwrap();
                black_box(&qdot);
            })
        });
    }
    group.finish();
}

criterion_group!(benches, sot);
criterion_main!(benches);
