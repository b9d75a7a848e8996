//! The visual task in the stack of tasks: feet + CoM / centering / visual (point features of a
//! tag, sized for 8 points) / joint limits / posture on the 30-DoF model. The visual task only
//! uses what locomotion leaves free (feet and CoM velocities the same with and without it), the
//! error decays at the visual level's rate, the target landmark changes without rebuilding the
//! stack, and the gaze motion is shared between the waist (pelvis), chest and neck.

use nalgebra::{DVector, Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use vigil_servo::feature::{DepthChoice, PointFeatures, centroid, tag_corners};
use vigil_servo::gaze::GazeFeed;
use vigil_servo::law::InteractionChoice;
use vigil_wholebody::kinematics::{camera_jacobian, com, forward_kinematics, integrate};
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
const MAX_POINTS: usize = 8;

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

/// The landmark's pose in the desired camera frame (ViSP's cdMo): 1 m ahead, facing the camera
/// (the tag's z towards the viewer, its y up).
fn desired_pose() -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(0.0, 0.0, 1.0),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
    )
}

/// A "CAD model": six points of a 0.3 m box face and two on its top edge (landmark frame, m).
fn box_points() -> Vec<Point3<f64>> {
    vec![
        Point3::new(-0.15, -0.1, 0.0),
        Point3::new(0.15, -0.1, 0.0),
        Point3::new(0.15, 0.1, 0.0),
        Point3::new(-0.15, 0.1, 0.0),
        Point3::new(-0.15, 0.1, -0.2),
        Point3::new(0.15, 0.1, -0.2),
    ]
}

struct Run {
    worst_priority: f64,
    errors: Vec<f64>,
    centering: Vec<f64>,
    /// ∫‖J_c,group q̇_group‖ dt for the waist (free joint), chest and neck.
    share: [f64; 3],
}

/// Where the centering task goes.
#[derive(Clone, Copy, PartialEq)]
enum Centering {
    Above,
    Below,
    Absent,
}

/// Servoes from home for `steps` samples with the centering task above or below the visual task
/// (or none); at `switch_at` the target becomes the box (6 points).
fn run(steps: usize, placement: Centering, switch_at: Option<usize>) -> Run {
    let model = Model::from_json_file(MODEL).unwrap();
    let mut data = Data::new(&model);
    let camera = model.camera_id("head_camera").unwrap();
    let home = model.keyframe("home").unwrap().clone();
    forward_kinematics(&model, &mut data, home.as_slice()).unwrap();
    let start_camera = data.camera_optical_pose(camera);
    // The tag and the box, each seen from the start camera displaced from its desired view.
    let offset = |t: [f64; 3], axis: Vector3<f64>, angle: f64| {
        Isometry3::from_parts(
            Translation3::new(t[0], t[1], t[2]),
            UnitQuaternion::from_scaled_axis(axis * angle),
        )
    };
    let w_m_tag = start_camera * offset([0.04, -0.03, 0.06], Vector3::y(), 0.08) * desired_pose();
    let w_m_box = start_camera * offset([-0.03, 0.02, 0.04], Vector3::x(), -0.06) * desired_pose();
    let corners = tag_corners(0.2);
    let (mut current, mut desired) = (
        PointFeatures::new("current", MAX_POINTS),
        PointFeatures::new("desired", MAX_POINTS),
    );

    let visual = Level::new(
        vec![Box::new(
            GazeTask::new(&model, "visual", camera, 2 * MAX_POINTS).unwrap(),
        )],
        RATE,
        1e-3,
    );
    let centering = Level::new(
        vec![Box::new(
            GazeTask::new(&model, "centering", camera, 2).unwrap(),
        )],
        RATE,
        1e-3,
    );
    let (vis_level, cen_level) = match placement {
        Centering::Above => (2, 1),
        _ => (1, 2),
    };
    let middle = match placement {
        Centering::Above => vec![centering, visual],
        Centering::Below => vec![visual, centering],
        Centering::Absent => vec![visual],
    };
    let mut levels = vec![feet_and_com(&model, &data)];
    levels.extend(middle);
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
    // The stack's default (fast) path in every placement: centering below the visual task is
    // a level in the span of the one above, which the stack skips (docs/sot.md).
    let mut stack = Stack::new(&model, levels).unwrap();
    let mut alone = Stack::new(&model, vec![feet_and_com(&model, &data)]).unwrap();
    let mut feed =
        GazeFeed::new(MAX_POINTS, InteractionChoice::Current, DepthChoice::Current).unwrap();

    let groups: Vec<Vec<usize>> = [
        vec!["root"],
        vec!["chest_yaw", "chest_pitch"],
        vec!["neck_yaw", "neck_pitch"],
    ]
    .iter()
    .map(|names| {
        names
            .iter()
            .flat_map(|n| {
                let j = &model.joints[model.joint_id(n).unwrap()];
                let width = if j.kind == vigil_wholebody::model::JointKind::Free {
                    6
                } else {
                    1
                };
                j.dof_adr..j.dof_adr + width
            })
            .collect()
    })
    .collect();
    let mut jc = nalgebra::Matrix6xX::zeros(model.nv);

    let (mut q, mut next) = (home.clone(), home.clone());
    let (mut qdot, mut qdot_alone) = (DVector::zeros(model.nv), DVector::zeros(model.nv));
    let mut out = Run {
        worst_priority: 0.0,
        errors: Vec::new(),
        centering: Vec::new(),
        share: [0.0; 3],
    };
    for step in 0..steps {
        forward_kinematics(&model, &mut data, q.as_slice()).unwrap();
        let c = data.camera_optical_pose(camera);
        let on_box = switch_at.is_some_and(|s| step >= s);
        let (w_m_o, points): (_, &[Point3<f64>]) = if on_box {
            (w_m_box, &box_points())
        } else {
            (w_m_tag, &corners)
        };
        if let Err(e) = current.set_from_pose(&(c.inverse() * w_m_o), points) {
            panic!(
                "step {step}: {e}; errors so far {:?}",
                &out.errors[..step.min(8)]
            );
        }
        desired.set_from_pose(&desired_pose(), points).unwrap();
        let target = centroid(desired.points()).0;
        feed.feed_visual(
            stack.task_mut::<GazeTask>(vis_level, 0).unwrap(),
            current.points(),
            desired.points(),
        )
        .unwrap();
        out.errors
            .push(feed.error().iter().map(|x| x * x).sum::<f64>().sqrt());
        let cen = centroid(current.points()).0;
        out.centering
            .push(((cen[0] - target[0]).powi(2) + (cen[1] - target[1]).powi(2)).sqrt());
        if placement != Centering::Absent {
            feed.feed_centering(
                stack.task_mut::<GazeTask>(cen_level, 0).unwrap(),
                current.points(),
                target,
            )
            .unwrap();
        }
        stack.solve(&model, &data, &mut qdot).unwrap();
        alone.solve(&model, &data, &mut qdot_alone).unwrap();
        let j1 = stack.jacobian(0);
        out.worst_priority = out
            .worst_priority
            .max((&j1 * &qdot - &j1 * &qdot_alone).amax());
        camera_jacobian(&model, &data, camera, &mut jc).unwrap();
        for (g, dofs) in groups.iter().enumerate() {
            let mut v = nalgebra::Vector6::zeros();
            for &d in dofs {
                v += jc.column(d) * qdot[d];
            }
            out.share[g] += v.norm() * DT;
        }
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
    out
}

/// The least-squares slope of ln ‖e‖ over samples `from..to`, as a decay rate (1/s).
fn fitted_rate(errors: &[f64], from: usize, to: usize) -> f64 {
    let pts: Vec<(f64, f64)> = (from..to)
        .map(|k| (k as f64 * DT, errors[k].ln()))
        .collect();
    let n = pts.len() as f64;
    let (mt, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let num: f64 = pts.iter().map(|(t, y)| (t - mt) * (y - my)).sum();
    let den: f64 = pts.iter().map(|(t, _)| (t - mt).powi(2)).sum();
    -num / den
}

#[test]
fn the_visual_task_uses_only_what_locomotion_leaves_free_and_decays_at_its_rate() {
    let r = run(500, Centering::Above, None);
    let rate = fitted_rate(&r.errors, 0, 500);
    let total: f64 = r.share.iter().sum();
    println!(
        "visual error {:.3e} → {:.3e} in 2.5 s, fitted rate {rate:.3} /s (λ = {RATE}); \
         feet + CoM velocity with vs without the visual tasks: {:.1e}",
        r.errors[0], r.errors[499], r.worst_priority
    );
    println!(
        "gaze motion (∫‖J_c q̇‖ dt per group): waist (pelvis) {:.0}%, chest {:.0}%, neck {:.0}%",
        100.0 * r.share[0] / total,
        100.0 * r.share[1] / total,
        100.0 * r.share[2] / total
    );
    assert!(r.worst_priority < 1e-10, "{:e}", r.worst_priority);
    assert!(r.errors[499] < 0.02 * r.errors[0]);
    assert!((rate - RATE).abs() < 0.1 * RATE, "fitted rate {rate}");
    assert!(r.share.iter().all(|&s| s > 0.0));
}

#[test]
fn the_target_landmark_changes_without_rebuilding_the_stack() {
    let r = run(800, Centering::Above, Some(300));
    println!(
        "tag (8 of 16 rows) → box (12 of 16 rows) at 1.5 s: error {:.3e} → {:.3e} after the switch, \
         {:.3e} at 4 s; priority {:.1e}",
        r.errors[299], r.errors[300], r.errors[799], r.worst_priority
    );
    assert!(r.errors[300] > 10.0 * r.errors[299]);
    assert!(r.errors[799] < 0.02 * r.errors[300]);
    assert!(r.worst_priority < 1e-10, "{:e}", r.worst_priority);
}

#[test]
fn centering_above_the_visual_task_does_not_disturb_it() {
    // Centering's target is the centroid of s*, consistent with the visual task: above it, it
    // keeps the landmark in view first and, when the visual task is met, hardly changes its
    // motion. Below it, its rows are (up to the damping) in the visual task's row space.
    let above = run(200, Centering::Above, None);
    let below = run(200, Centering::Below, None);
    let absent = run(200, Centering::Absent, None);
    let diff = |r: &Run| {
        r.errors
            .iter()
            .zip(&absent.errors)
            .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()))
    };
    println!(
        "visual error over 1 s vs no centering task: centering above {:.1e}, below {:.1e} \
         (start {:.3e})",
        diff(&above),
        diff(&below),
        absent.errors[0]
    );
    assert!(diff(&above) < 1e-4, "{:e}", diff(&above));
    // Below, its rows lie in the visual task's row space: the level is skipped, the motion is
    // the one without it to the last bit.
    assert_eq!(diff(&below), 0.0);
}
