//! A kinematic closed loop without rendering, standing: a synthetic pinhole camera (the tag's
//! corners projected through the head camera's pose with vigil-vision's camera model, pixel
//! noise, dropped frames and a 1 s occlusion), the tag pose estimated from those pixels by
//! vigil-vision, the features and the stack of tasks (feet + CoM / centering / visual /
//! joint limits / posture). The landmark stays in the image, the visual error decays at ≈ λ,
//! the occlusion is bridged by prediction (frames marked), and re-detection does not jump.

use nalgebra::{DVector, Isometry3, Translation3, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vigil_servo::feature::{DepthChoice, PointFeatures, centroid, tag_corners};
use vigil_servo::gaze::GazeFeed;
use vigil_servo::law::InteractionChoice;
use vigil_servo::predict::{LandmarkPrediction, PoseSource};
use vigil_vision::apriltag::estimate_pose;
use vigil_vision::camera::Camera;
use vigil_wholebody::kinematics::{com, forward_kinematics, integrate};
use vigil_wholebody::sot::{
    ComTask, FramePoseTask, GazeTask, JointLimitTask, Level, PostureTask, Stack, Task,
};
use vigil_wholebody::{Data, Frame, Model};

const MODEL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../datasets/robots/hrp2c/hrp2c.model.json"
);
const DT: f64 = 0.005;
const RATE: f64 = 2.0;
const TAG: f64 = 0.16;

#[test]
fn the_loop_converges_at_its_rate_and_bridges_a_one_second_occlusion() {
    let model = Model::from_json_file(MODEL).unwrap();
    let mut data = Data::new(&model);
    let cam = model.camera_id("head_camera").unwrap();
    let spec = &model.cameras[cam];
    let camera = Camera::from_fovy(spec.resolution[0], spec.resolution[1], spec.fovy).unwrap();
    let home = model.keyframe("home").unwrap().clone();
    forward_kinematics(&model, &mut data, home.as_slice()).unwrap();
    let c_d_m_o = Isometry3::from_parts(
        Translation3::new(0.0, 0.0, 0.9),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
    );
    let w_m_o = data.camera_optical_pose(cam)
        * Isometry3::from_parts(
            Translation3::new(0.04, 0.03, 0.06),
            UnitQuaternion::from_scaled_axis(Vector3::new(0.0, 0.08, 0.03)),
        )
        * c_d_m_o;

    let mut levels = Vec::new();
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
    levels.push(Level::new(top, 10.0, 1e-3));
    levels.push(Level::new(
        vec![Box::new(
            GazeTask::new(&model, "centering", cam, 2).unwrap(),
        )],
        RATE,
        1e-3,
    ));
    levels.push(Level::new(
        vec![Box::new(GazeTask::new(&model, "visual", cam, 8).unwrap())],
        RATE,
        1e-3,
    ));
    levels.push(Level::new(
        vec![Box::new(JointLimitTask::new(&model, 0.05))],
        20.0,
        1e-3,
    ));
    levels.push(Level::new(
        vec![Box::new(PostureTask::new(&model, home.clone()))],
        1.0,
        1e-2,
    ));
    let mut stack = Stack::new(&model, levels).unwrap();
    let mut feed = GazeFeed::new(4, InteractionChoice::Current, DepthChoice::Current).unwrap();
    let mut prediction = LandmarkPrediction::new();
    let (mut current, mut desired) = (
        PointFeatures::new("current", 4),
        PointFeatures::new("desired", 4),
    );
    desired.set_from_pose(&c_d_m_o, &tag_corners(TAG)).unwrap();
    let target = centroid(desired.points()).0;

    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (steps, occluded) = (1000, 400..600); // 5 s at 200 Hz; occlusion from 2 s to 3 s
    let (mut q, mut next) = (home.clone(), home.clone());
    let mut qdot = DVector::zeros(model.nv);
    let (mut errors, mut truth_errors, mut sources) = (Vec::new(), Vec::new(), Vec::new());
    let mut min_margin = f64::INFINITY;
    for step in 0..steps {
        forward_kinematics(&model, &mut data, q.as_slice()).unwrap();
        let w_m_c = data.camera_optical_pose(cam);
        let c_m_o = w_m_c.inverse() * w_m_o;
        // The synthetic camera: true corners → pixels (+0.3 px noise); 10 % frames dropped.
        let pixels = tag_corners(TAG).map(|p| {
            let c = c_m_o * p;
            camera.project([c.x, c.y, c.z]).unwrap()
        });
        for uv in &pixels {
            let margin = uv[0]
                .min(uv[1])
                .min(spec.resolution[0] as f64 - uv[0])
                .min(spec.resolution[1] as f64 - uv[1]);
            min_margin = min_margin.min(margin);
        }
        let seen = !occluded.contains(&step) && rng.random_range(0.0..1.0) > 0.1;
        let measured = seen.then(|| {
            let noisy = pixels.map(|[u, v]| {
                [
                    u + rng.random_range(-0.5..0.5) * 0.6,
                    v + rng.random_range(-0.5..0.5) * 0.6,
                ]
            });
            estimate_pose(&noisy, TAG, &camera)
                .unwrap()
                .closest_to(&c_m_o)
                .c_m_o
        });
        let (pose, source) = prediction.update(measured, &w_m_c);
        sources.push(source);
        let pose = pose.expect("the first frame is seen");
        current.set_from_pose(&pose, &tag_corners(TAG)).unwrap();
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
        errors.push(feed.error().iter().map(|x| x * x).sum::<f64>().sqrt());
        let mut truth = PointFeatures::new("truth", 4);
        truth.set_from_pose(&c_m_o, &tag_corners(TAG)).unwrap();
        let te: f64 = truth
            .points()
            .iter()
            .zip(desired.points())
            .map(|(a, b)| (a.x - b.x).powi(2) + (a.y - b.y).powi(2))
            .sum::<f64>()
            .sqrt();
        truth_errors.push(te);
        stack.solve(&model, &data, &mut qdot).unwrap();
        integrate(
            &model,
            q.as_slice(),
            qdot.as_slice(),
            DT,
            next.as_mut_slice(),
        )
        .unwrap();
        std::mem::swap(&mut q, &mut next);
    }
    // Fitted decay rate of the true error over the first 1.5 s (above the noise floor).
    let pts: Vec<(f64, f64)> = (0..300)
        .map(|k| (k as f64 * DT, truth_errors[k].ln()))
        .collect();
    let n = pts.len() as f64;
    let mt = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let rate = -pts.iter().map(|(t, y)| (t - mt) * (y - my)).sum::<f64>()
        / pts.iter().map(|(t, _)| (t - mt).powi(2)).sum::<f64>();
    let predicted = sources
        .iter()
        .filter(|s| **s == PoseSource::Predicted)
        .count();
    let in_occlusion = occluded
        .clone()
        .all(|k| sources[k] == PoseSource::Predicted);
    let jump = (errors[occluded.end] - errors[occluded.end - 1]).abs();
    let noise_floor = errors[350..400]
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(0.0_f64, f64::max);
    println!(
        "closed loop: true error {:.3e} → {:.3e} (1.5 s) → {:.3e} (5 s); fitted rate {rate:.3} /s \
         (λ = {RATE}); {predicted} predicted frames ({} in the occlusion); error jump at \
         re-detection {jump:.1e} (largest frame-to-frame change before it {noise_floor:.1e}); \
         true error during the occlusion ≤ {:.2e}; smallest corner margin {min_margin:.0} px",
        truth_errors[0],
        truth_errors[300],
        truth_errors[steps - 1],
        occluded.len(),
        truth_errors[occluded.clone()]
            .iter()
            .fold(0.0_f64, |m, &x| m.max(x))
    );
    assert!(min_margin > 0.0, "the tag left the image");
    assert!((rate - RATE).abs() < 0.15 * RATE, "rate {rate}");
    assert!(in_occlusion);
    assert!(jump <= 2.0 * noise_floor.max(1e-4), "jump {jump:e}");
    assert!(truth_errors[steps - 1] < 0.05 * truth_errors[0]);
}
