//! The walking closed loop without rendering, shared by `tests/walking_loop.rs` and
//! `examples/walking_loop.rs`: the whole-body [`Stepper`] at 200 Hz (5 s of standing, then six
//! 0.15 m steps forward) with its gaze slot (centering + visual, λ = 2 /s) fed by the servo; a
//! synthetic head camera at 30 Hz (the true tag corners projected through the head camera's
//! pose with vigil-vision's camera model, 0.3 px noise, 10 % dropped frames, the guiding tag
//! occluded for 1 s while walking); the tag pose estimated from those pixels by vigil-vision;
//! between frames and while the tag is not seen, the last pose is predicted from the robot's own
//! camera motion (`LandmarkPrediction`). Two tags: A guides first, B from `switch` on, with or
//! without the continuity term.
//!
//! The loop never reads the tags' true poses: they only make the pixels and the recorded truth.

#![allow(dead_code)]

use nalgebra::{DMatrix, Isometry3, Matrix6xX, Translation3, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vigil_servo::feature::{DepthChoice, PointFeatures, centroid, tag_corners};
use vigil_servo::gaze::GazeFeed;
use vigil_servo::law::InteractionChoice;
use vigil_servo::predict::{LandmarkPrediction, PoseSource};
use vigil_vision::apriltag::estimate_pose;
use vigil_vision::camera::Camera;
use vigil_wholebody::Model;
use vigil_wholebody::kinematics::camera_jacobian;
use vigil_wholebody::pattern::{Foot, Footstep, PatternGenerator};
use vigil_wholebody::sot::GazeTask;
use vigil_wholebody::walk::{GazeSlot, Stepper, TrackingParams, pattern_params_for};

pub const MODEL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../datasets/robots/hrp2c/hrp2c.model.json"
);
/// The gaze levels' rate λ, 1/s.
pub const RATE: f64 = 2.0;
/// Tag side, metres.
pub const TAG: f64 = 0.16;
/// Camera frame rate, Hz.
pub const CAMERA_HZ: f64 = 30.0;
/// Standing phase before the first step, seconds (the CoM starts moving ≈ 2.6 s in: the ZMP
/// transfer at 4.2 s enters the 1.6 s preview window).
pub const STANDING: f64 = 5.0;
/// The guiding tag is occluded over this time range, seconds.
pub const OCCLUSION: (f64, f64) = (6.0, 7.0);
/// Decay rate μ of the continuity term, 1/s.
pub const MU: f64 = 4.0;

/// Options of one run.
#[derive(Clone, Copy, Debug)]
pub struct Options {
    /// When the guiding tag changes from A to B, seconds (`None`: A all along).
    pub switch: Option<f64>,
    /// Whether the switch uses the continuity term.
    pub continuity: bool,
}

/// One control tick of the loop.
#[derive(Clone, Debug)]
pub struct Record {
    pub t: f64,
    /// 0 for tag A, 1 for B.
    pub guiding: usize,
    /// Whether a camera frame arrived at this tick, and whether the guiding tag was detected in it.
    pub frame: bool,
    pub detected: bool,
    /// Where the guiding tag's pose came from.
    pub source: PoseSource,
    /// ‖s − s*‖ of the features the servo used, and of the true features.
    pub error: f64,
    pub true_error: f64,
    /// The smallest distance of a true corner of the guiding tag to the image border, pixels.
    pub margin: f64,
    /// Whether the CoM had started moving (walking phase).
    pub walking: bool,
    /// ‖q̇(k) − q̇(k−1)‖∞, rad/s.
    pub qdot_change: f64,
    /// The same over the chest and neck joints (the gaze's; the walk hardly moves them).
    pub gaze_qdot_change: f64,
    /// Largest feet position error against the pattern, metres.
    pub foot_error: f64,
}

/// The tag frame (ViSP's: x right, y up, z towards the viewer) of a tag facing the camera
/// (its z against the optical axis), as a desired pose 'cdMo' at `depth` metres, shifted by
/// `x` metres to the right in the image.
fn facing(x: f64, depth: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(x, 0.0, depth),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
    )
}

/// The footprints: the stance at the origin, then six 0.15 m steps forward.
pub fn footprints() -> Vec<Footstep> {
    let mut out = vec![
        Footstep::new(Foot::Left, 0.0, 0.095, 0.0),
        Footstep::new(Foot::Right, 0.0, -0.095, 0.0),
    ];
    for i in 0..6 {
        let foot = if i % 2 == 0 { Foot::Left } else { Foot::Right };
        out.push(Footstep::new(
            foot,
            0.15 * (i + 1) as f64,
            foot.side() * 0.095,
            0.0,
        ));
    }
    out
}

/// The stepper of the loop (gaze slot: 16 visual rows, centering, λ = [`RATE`]).
pub fn stepper(model: &Model) -> Stepper {
    let mut params = pattern_params_for(model).unwrap();
    params.timing.initial_double_support = STANDING;
    let pattern = PatternGenerator::new(params)
        .unwrap()
        .generate(&footprints())
        .unwrap();
    let camera = model.camera_id("head_camera").unwrap();
    let slot = GazeSlot {
        gain: RATE,
        ..GazeSlot::new(camera)
    };
    Stepper::new(
        model.clone(),
        pattern,
        TrackingParams::default(),
        Some(slot),
    )
    .unwrap()
}

/// ‖a − b‖ over the point features.
fn distance(a: &PointFeatures, b: &PointFeatures) -> f64 {
    a.points()
        .iter()
        .zip(b.points())
        .map(|(p, q)| (p.x - q.x).powi(2) + (p.y - q.y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// An offset applied to the error fed to a gaze task after a switch (continuity term):
/// `e_fed = e − exp(−μ(t − t_s)) c` with `c = e(t_s) + ṡ(t_s⁻)/λ`, so that the level's
/// reference `−λ e_fed` starts at the features' velocity just before the switch and blends into
/// `−λ e` (ViSP's `computeControlLaw(t)` is the case ṡ(t_s⁻) = 0, a switch from rest).
struct Continuity {
    start: f64,
    offset: Vec<f64>,
}

impl Continuity {
    fn begin(
        task: &GazeTask,
        camera_velocity: &nalgebra::Vector6<f64>,
        t: f64,
        error: &[f64],
    ) -> Continuity {
        let sdot = task.interaction() * camera_velocity;
        Continuity {
            start: t,
            offset: error
                .iter()
                .zip(sdot.iter())
                .map(|(e, v)| e + v / RATE)
                .collect(),
        }
    }

    /// Re-feeds `task` with its error minus the decaying offset.
    fn apply(&self, task: &mut GazeTask, t: f64, error: &[f64]) {
        let w = (-MU * (t - self.start)).exp();
        let fed: Vec<f64> = error
            .iter()
            .zip(&self.offset)
            .map(|(e, c)| e - w * c)
            .collect();
        let l: DMatrix<f64> = task.interaction().clone();
        task.set_features(l.as_view(), &fed).unwrap();
    }
}

/// Runs the loop; returns one record per tick.
pub fn run(options: Options) -> Vec<Record> {
    let model = Model::from_json_file(MODEL).unwrap();
    let cam = model.camera_id("head_camera").unwrap();
    let spec = &model.cameras[cam];
    let (width, height) = (spec.resolution[0] as f64, spec.resolution[1] as f64);
    let camera = Camera::from_fovy(spec.resolution[0], spec.resolution[1], spec.fovy).unwrap();
    let mut stepper = stepper(&model);
    let start_com = stepper.com();

    // The tags, placed from the start camera: A seen 6 cm / 5 cm off and turned from its desired
    // view 2.5 m ahead; B 0.45 m to the right of it, 2.7 m ahead. Desired: each centred, 2.5 m.
    let c0 = stepper.data().camera_optical_pose(cam);
    let off = |t: [f64; 3], w: [f64; 3]| {
        Isometry3::from_parts(
            Translation3::new(t[0], t[1], t[2]),
            UnitQuaternion::from_scaled_axis(Vector3::new(w[0], w[1], w[2])),
        )
    };
    let tags = [
        c0 * off([0.06, 0.05, 0.1], [0.0, 0.1, 0.04]) * facing(0.0, 2.5),
        c0 * off([0.45, -0.05, 0.2], [0.0, -0.1, 0.0]) * facing(0.0, 2.5),
    ];
    let corners = tag_corners(TAG);

    let mut feed = GazeFeed::new(8, InteractionChoice::Current, DepthChoice::Current).unwrap();
    let mut predictions = [LandmarkPrediction::new(), LandmarkPrediction::new()];
    let mut current = PointFeatures::new("current", 4);
    let mut truth = PointFeatures::new("truth", 4);
    let mut desired = PointFeatures::new("desired", 4);
    let mut truth_desired = PointFeatures::new("desired", 4);
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let mut jc = Matrix6xX::zeros(model.nv);
    let mut last_qdot = stepper.qdot().clone();
    let gaze_dofs: Vec<usize> = ["chest_yaw", "chest_pitch", "neck_yaw", "neck_pitch"]
        .iter()
        .map(|n| model.joints[model.joint_id(n).unwrap()].dof_adr)
        .collect();
    let mut guiding = 0;
    let mut continuity: Option<(Continuity, Continuity)> = None;
    let mut frames = 0_u64;
    let mut out = Vec::new();
    loop {
        let t = stepper.time();
        let w_m_c = stepper.data().camera_optical_pose(cam);
        // A camera frame at 30 Hz: each tag detected unless the frame is dropped (10 %) or,
        // for the guiding one, occluded.
        let frame = (t * CAMERA_HZ).floor() as u64 >= frames;
        if frame {
            frames += 1;
        }
        let dropped = frame && rng.random_range(0.0..1.0) < 0.1;
        let occluded = t >= OCCLUSION.0 && t < OCCLUSION.1;
        let mut detected = false;
        for (k, w_m_o) in tags.iter().enumerate() {
            let c_m_o = w_m_c.inverse() * w_m_o;
            let seen = frame && !dropped && !(occluded && k == guiding);
            let measured = seen
                .then(|| {
                    let pixels = corners.map(|p| {
                        let c = c_m_o * p;
                        camera.project([c.x, c.y, c.z]).ok()
                    });
                    let inside = pixels.iter().all(|p| {
                        p.is_some_and(|[u, v]| u > 0.0 && v > 0.0 && u < width && v < height)
                    });
                    inside.then(|| {
                        let noisy = pixels.map(|p| {
                            let [u, v] = p.unwrap();
                            [
                                u + rng.random_range(-0.5..0.5) * 0.6,
                                v + rng.random_range(-0.5..0.5) * 0.6,
                            ]
                        });
                        let previous = predictions[k].update(None, &w_m_c).0.unwrap_or(c_m_o);
                        estimate_pose(&noisy, TAG, &camera)
                            .unwrap()
                            .closest_to(&previous)
                            .c_m_o
                    })
                })
                .flatten();
            if k == guiding {
                detected = measured.is_some();
            }
            predictions[k].update(measured, &w_m_c);
        }
        let (pose, source) = predictions[guiding].update(None, &w_m_c);
        let source = if detected {
            PoseSource::Measured
        } else {
            source
        };
        let pose = pose.expect("the guiding tag was seen once");
        // Desired: the tag centred and facing the camera at its current (estimated) distance —
        // the distance is the walk's to change, not the gaze's.
        desired
            .set_from_pose(&facing(0.0, pose.translation.z), &corners)
            .unwrap();
        let target = centroid(desired.points()).0;
        current.set_from_pose(&pose, &corners).unwrap();
        feed.feed_visual(
            stepper.visual_task().unwrap(),
            current.points(),
            desired.points(),
        )
        .unwrap();
        feed.feed_centering(stepper.centering_task().unwrap(), current.points(), target)
            .unwrap();
        // The switch: B guides from now on; with the continuity term, the offsets are taken
        // from B's features and the camera velocity of the last tick.
        if let Some(ts) = options.switch
            && guiding == 0
            && t >= ts
        {
            guiding = 1;
            let pose = predictions[1].update(None, &w_m_c).0.unwrap();
            desired
                .set_from_pose(&facing(0.0, pose.translation.z), &corners)
                .unwrap();
            current.set_from_pose(&pose, &corners).unwrap();
            feed.feed_visual(
                stepper.visual_task().unwrap(),
                current.points(),
                desired.points(),
            )
            .unwrap();
            feed.feed_centering(stepper.centering_task().unwrap(), current.points(), target)
                .unwrap();
            if options.continuity {
                camera_jacobian(stepper.model(), stepper.data(), cam, &mut jc).unwrap();
                let v = &jc * &last_qdot;
                let visual_error = feed.error().to_vec();
                let c = centroid(current.points()).0;
                let centering_error = [c[0] - target[0], c[1] - target[1]];
                let vis = Continuity::begin(stepper.visual_task().unwrap(), &v, t, &visual_error);
                let cen =
                    Continuity::begin(stepper.centering_task().unwrap(), &v, t, &centering_error);
                continuity = Some((vis, cen));
            }
        }
        if let Some((vis, cen)) = &continuity {
            let visual_error = feed.error().to_vec();
            let c = centroid(current.points()).0;
            vis.apply(stepper.visual_task().unwrap(), t, &visual_error);
            cen.apply(
                stepper.centering_task().unwrap(),
                t,
                &[c[0] - target[0], c[1] - target[1]],
            );
        }
        let c_m_o = w_m_c.inverse() * tags[guiding];
        truth.set_from_pose(&c_m_o, &corners).unwrap();
        truth_desired
            .set_from_pose(&facing(0.0, c_m_o.translation.z), &corners)
            .unwrap();
        let margin = corners
            .iter()
            .map(|p| {
                let c = c_m_o * p;
                let [u, v] = camera.project([c.x, c.y, c.z]).unwrap();
                u.min(v).min(width - u).min(height - v)
            })
            .fold(f64::INFINITY, f64::min);
        let walking = (stepper.com() - start_com).xy().norm() > 1e-3;
        let (qdot_change, gaze_qdot_change, foot_error) = if stepper.done() {
            (0.0, 0.0, 0.0)
        } else {
            let tick = stepper.step().unwrap().clone();
            let change = (stepper.qdot() - &last_qdot).amax();
            let gaze_change = gaze_dofs
                .iter()
                .map(|&d| (stepper.qdot()[d] - last_qdot[d]).abs())
                .fold(0.0, f64::max);
            last_qdot.copy_from(stepper.qdot());
            (
                change,
                gaze_change,
                tick.errors.feet[0].0.max(tick.errors.feet[1].0),
            )
        };
        out.push(Record {
            t,
            guiding,
            frame,
            detected,
            source,
            error: distance(&current, &desired),
            true_error: distance(&truth, &truth_desired),
            margin,
            walking,
            qdot_change,
            gaze_qdot_change,
            foot_error,
        });
        if out.len() == stepper.pattern().len() {
            break;
        }
    }
    out
}

/// The least-squares slope of ln y over `(t, y)`, as a decay rate (1/s).
pub fn fitted_rate(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let mt = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1.ln()).sum::<f64>() / n;
    let num: f64 = points.iter().map(|(t, y)| (t - mt) * (y.ln() - my)).sum();
    let den: f64 = points.iter().map(|(t, _)| (t - mt).powi(2)).sum();
    -num / den
}
