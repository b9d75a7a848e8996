//! The servo's costs (issue 11, item 8), in one criterion run:
//!
//! - `law 4 points`: the current features of a tag's 4 corners at a pose (`set_from_pose`),
//!   their interaction matrix, the error and the law `v = −λ L̂⁺ e` (`Law::velocity`), against
//!   ViSP's `vpServo` through the `vigil_visp` bridge on the same features (its
//!   `servo_step`: the features built, `computeControlLaw`, the velocity copied back — the
//!   bridge's own conversions included);
//! - `sot step`: one full step of the stack with the visual and centering tasks on the 30-DoF
//!   model (feet + CoM / centering / visual, 16 rows / joint limits / posture): forward
//!   kinematics, the tag's features at the head camera, both feeds and the solve; and the
//!   solve alone.
//!
//! - `gaze controller`: one frame of `GazeController` (schedule match included), seen and
//!   predicted — the controller's own time per frame in the closed loop, beside the stack's
//!   step above.
//!
//! `cargo bench -p vigil-servo --bench servo`

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{DVector, Isometry3, Translation3, UnitQuaternion, Vector3};
use std::hint::black_box;
use vigil_servo::feature::{DepthChoice, PointFeatures, centroid, tag_corners};
use vigil_servo::gaze::GazeFeed;
use vigil_servo::law::{Gain, InteractionChoice, Inversion, Law, LawOptions};
use vigil_visp::{InteractionMatrix, ServoGain, ServoPoint, servo_step};
use vigil_wholebody::kinematics::{com, forward_kinematics};
use vigil_wholebody::sot::{
    ComTask, FramePoseTask, GazeTask, JointLimitTask, Level, PostureTask, Stack, Task,
};
use vigil_wholebody::{Data, Frame, Model};

const MODEL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../datasets/robots/hrp2c/hrp2c.model.json"
);

fn facing(depth: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(0.0, 0.0, depth),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
    )
}

fn law(c: &mut Criterion) {
    let corners = tag_corners(0.16);
    let c_m_o = Isometry3::from_parts(
        Translation3::new(0.05, -0.03, 0.1),
        UnitQuaternion::from_scaled_axis(Vector3::new(0.05, 0.1, 0.02)),
    ) * facing(1.2);
    let mut desired = PointFeatures::new("desired", 4);
    desired.set_from_pose(&facing(1.0), &corners).unwrap();
    let mut current = PointFeatures::new("current", 4);
    let mut law = Law::new(
        LawOptions {
            interaction: InteractionChoice::Current,
            inversion: Inversion::PseudoInverse,
            gain: Gain::Constant(0.5),
            depth: DepthChoice::Current,
        },
        4,
    )
    .unwrap();
    current.set_from_pose(&c_m_o, &corners).unwrap();
    let ours = law.velocity(current.points(), desired.points()).unwrap();
    let visp = |p: &PointFeatures| -> Vec<ServoPoint> {
        p.points()
            .iter()
            .map(|f| ServoPoint {
                x: f.x,
                y: f.y,
                z: f.z,
            })
            .collect()
    };
    let (vc, vd) = (visp(&current), visp(&desired));
    let theirs = servo_step(
        &vc,
        &vd,
        InteractionMatrix::Current,
        vigil_visp::Inversion::PseudoInverse,
        ServoGain::Constant(0.5),
        None,
    )
    .unwrap();
    let diff = ours
        .iter()
        .zip(&theirs.velocity)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!("vigil vs vpServo velocity: largest difference {diff:.1e}");

    let mut group = c.benchmark_group("servo");
    group.bench_function("law 4 points: features + L + v (vigil)", |b| {
        b.iter(|| {
            current.set_from_pose(black_box(&c_m_o), &corners).unwrap();
            black_box(law.velocity(current.points(), desired.points()).unwrap())
        })
    });
    group.bench_function("law 4 points: vpServo through the bridge", |b| {
        b.iter(|| {
            black_box(
                servo_step(
                    black_box(&vc),
                    &vd,
                    InteractionMatrix::Current,
                    vigil_visp::Inversion::PseudoInverse,
                    ServoGain::Constant(0.5),
                    None,
                )
                .unwrap(),
            )
        })
    });
    group.finish();
}

fn sot(c: &mut Criterion) {
    let model = Model::from_json_file(MODEL).unwrap();
    let mut data = Data::new(&model);
    let cam = model.camera_id("head_camera").unwrap();
    let home = model.keyframe("home").unwrap().clone();
    forward_kinematics(&model, &mut data, home.as_slice()).unwrap();
    let w_m_o = data.camera_optical_pose(cam)
        * Isometry3::from_parts(
            Translation3::new(0.04, -0.03, 0.06),
            UnitQuaternion::from_scaled_axis(Vector3::new(0.0, 0.08, 0.03)),
        )
        * facing(1.0);
    let mut top: Vec<Box<dyn Task>> = Vec::new();
    for foot in ["left_foot", "right_foot"] {
        let frame = Frame::Site(model.site_id(foot).unwrap());
        top.push(Box::new(FramePoseTask::new(
            &model,
            foot,
            frame,
            *data.frame_pose(frame),
        )));
    }
    top.push(Box::new(ComTask::new(&model, com(&model, &data), false)));
    let gaze = |name: &str, rows: usize| -> Level {
        Level::new(
            vec![Box::new(GazeTask::new(&model, name, cam, rows).unwrap())],
            2.0,
            1e-2,
        )
    };
    let levels = vec![
        Level::new(top, 10.0, 1e-3),
        gaze("centering", 2),
        gaze("visual", 16),
        Level::new(
            vec![Box::new(JointLimitTask::new(&model, 0.05))],
            20.0,
            1e-3,
        ),
        Level::new(
            vec![Box::new(PostureTask::new(&model, home.clone()))],
            1.0,
            1e-2,
        ),
    ];
    let mut stack = Stack::new(&model, levels).unwrap();
    let corners = tag_corners(0.2);
    let mut feed = GazeFeed::new(8, InteractionChoice::Current, DepthChoice::Current).unwrap();
    let mut current = PointFeatures::new("current", 8);
    let mut desired = PointFeatures::new("desired", 8);
    desired.set_from_pose(&facing(1.0), &corners).unwrap();
    let target = centroid(desired.points()).0;
    let mut qdot = DVector::zeros(model.nv);
    let mut step = |data: &mut Data, stack: &mut Stack, qdot: &mut DVector<f64>| {
        forward_kinematics(&model, data, black_box(home.as_slice())).unwrap();
        let c_m_o = data.camera_optical_pose(cam).inverse() * w_m_o;
        current.set_from_pose(&c_m_o, &corners).unwrap();
        feed.feed_visual(
            stack.task_mut::<GazeTask>(2, 0).unwrap(),
            current.points(),
            desired.points(),
        )
        .unwrap();
        feed.feed_centering(
            stack.task_mut::<GazeTask>(1, 0).unwrap(),
            current.points(),
            target,
        )
        .unwrap();
        stack.solve(&model, data, qdot).unwrap();
    };
    step(&mut data, &mut stack, &mut qdot);
    let mut group = c.benchmark_group("servo");
    group.bench_function("sot step: fk + features + feeds + solve (30 DoF)", |b| {
        b.iter(|| {
            step(&mut data, &mut stack, &mut qdot);
            black_box(&qdot);
        })
    });
    group.bench_function("sot step: solve alone", |b| {
        b.iter(|| {
            stack.solve(&model, black_box(&data), &mut qdot).unwrap();
            black_box(&qdot);
        })
    });
    group.finish();
}

fn controller(c: &mut Criterion) {
    use vigil_servo::controller::{GazeController, GazeParams, Schedule, ScheduleSample, Sighting};
    let samples: Vec<ScheduleSample> = (0..4000)
        .map(|i| ScheduleSample {
            x: i as f64 * 2e-3,
            y: 0.0,
            theta: 0.0,
            landmark: usize::from(i >= 2000),
        })
        .collect();
    let map = vec![
        Isometry3::translation(3.0, 0.5, 1.2),
        Isometry3::translation(6.0, -0.5, 1.2),
    ];
    let looking = UnitQuaternion::from_euler_angles(
        -std::f64::consts::FRAC_PI_2,
        0.0,
        -std::f64::consts::FRAC_PI_2,
    );
    let w_m_c = Isometry3::from_parts(Translation3::new(0.5, 0.0, 1.2), looking);
    let sighting = Sighting::new([0.05, -0.02], Some(w_m_c.inverse() * map[0]));
    let mut group = c.benchmark_group("gaze controller");
    group.bench_function("frame, seen (schedule match + feature + L)", |b| {
        let mut schedule = Schedule::new(samples.clone(), 2).unwrap();
        let mut ctl = GazeController::new(map.clone(), GazeParams::default()).unwrap();
        let mut t = 0.0;
        b.iter(|| {
            t += 1.0 / 30.0;
            let k = schedule.at(black_box(0.5), 0.01, 0.0);
            black_box(ctl.frame(t % 2.0, k, &w_m_c, Some(&sighting)).unwrap());
        })
    });
    group.bench_function("frame, predicted", |b| {
        let mut ctl = GazeController::new(map.clone(), GazeParams::default()).unwrap();
        ctl.frame(0.0, 0, &w_m_c, Some(&sighting)).unwrap();
        b.iter(|| black_box(ctl.frame(0.5, 0, black_box(&w_m_c), None).unwrap()))
    });
    group.finish();
}

criterion_group!(benches, law, sot, controller);
criterion_main!(benches);
