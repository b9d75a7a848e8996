//! The walking closed loop without rendering, shared by `tests/walking_loop.rs` and
//! `examples/walking_loop.rs`: the product's loop ([`GazeWalk`]: the whole-body stepper at
//! 200 Hz with its centering task, λ = 2 /s, fed by the gaze controller, and the landmark
//! schedule) on 5 s of standing, then six 0.15 m steps forward; the eye is a synthetic head
//! camera at 30 Hz (the true tag corners projected through the head camera's pose with
//! vigil-vision's camera model, 0.3 px noise, 10 % dropped frames, the guiding tag occluded for
//! 1 s while walking), the tag pose estimated from those pixels by vigil-vision. While the tag
//! is not seen the controller servoes on its prediction from the robot's own camera motion.
//! Two tags: A guides first, B from the point the pattern's CoM passes at `switch` seconds on,
//! with or without the continuity term.
//!
//! The loop never reads the tags' true poses: they only make the pixels and the recorded truth.

#![allow(dead_code)]

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vigil_servo::controller::{
    GazeController, GazeParams, GazeWalk, Schedule, ScheduleSample, Sighting,
};
use vigil_servo::feature::{PointFeatures, centroid, tag_corners};
use vigil_servo::predict::PoseSource;
use vigil_vision::apriltag::estimate_pose;
use vigil_vision::camera::Camera;
use vigil_wholebody::Model;
use vigil_wholebody::pattern::{Foot, Footstep, PatternGenerator};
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
    /// ‖s‖ of the centering feature the controller used at the last frame (its desired value
    /// is the optical axis), and of the true centroid of the guiding tag's corners.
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

/// The schedule: tag A until the pattern's CoM passes its position at `switch` seconds, then B
/// (samples every millimetre along the walk's straight line, heading 0).
fn schedule(stepper: &Stepper, switch: Option<f64>) -> Schedule {
    let p = stepper.pattern();
    let x_switch = switch.map(|ts| {
        let k = p.t.iter().position(|&t| t >= ts).unwrap();
        p.com[k][0]
    });
    let (x0, x1) = (p.com[0][0] - 0.2, p.com[p.len() - 1][0] + 0.2);
    let samples = (0..=((x1 - x0) / 1e-3) as usize)
        .map(|i| {
            let x = x0 + i as f64 * 1e-3;
            ScheduleSample {
                x,
                y: 0.0,
                theta: 0.0,
                landmark: usize::from(x_switch.is_some_and(|xs| x >= xs)),
            }
        })
        .collect();
    Schedule::new(samples, 2).unwrap()
}

/// Runs the loop; returns one record per tick.
pub fn run(options: Options) -> Vec<Record> {
    let model = Model::from_json_file(MODEL).unwrap();
    let cam = model.camera_id("head_camera").unwrap();
    let spec = &model.cameras[cam];
    let (width, height) = (spec.resolution[0] as f64, spec.resolution[1] as f64);
    let camera = Camera::from_fovy(spec.resolution[0], spec.resolution[1], spec.fovy).unwrap();
    let stepper = stepper(&model);
    let start_com = stepper.com();

    // The tags, placed from the start camera: A seen 6 cm / 5 cm off and turned from its desired
    // view 2.5 m ahead; B 0.45 m to the right of it, 2.7 m ahead.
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
    // The map the controller is given: the tags' poses (as a scene gives them).
    let params = GazeParams {
        mu: MU,
        continuity: options.continuity,
        ..GazeParams::default()
    };
    let controller = GazeController::new(tags.to_vec(), params).unwrap();
    let schedule = schedule(&stepper, options.switch);
    let mut walk = GazeWalk::new(stepper, schedule, controller).unwrap();
    let corners = tag_corners(TAG);

    let mut truth = PointFeatures::new("truth", 4);
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let mut last_qdot = walk.stepper().qdot().clone();
    let gaze_dofs: Vec<usize> = ["chest_yaw", "chest_pitch", "neck_yaw", "neck_pitch"]
        .iter()
        .map(|n| model.joints[model.joint_id(n).unwrap()].dof_adr)
        .collect();
    let mut frames = 0_u64;
    let mut source = PoseSource::Unknown;
    let mut error = f64::NAN;
    let mut out = Vec::new();
    loop {
        let t = walk.stepper().time();
        let guiding = walk.guiding();
        let w_m_c = walk.camera_pose();
        // A camera frame at 30 Hz (t_k = k / 30 s, taken at the first tick at or after it): the
        // guiding tag detected unless the frame is dropped (10 %) or the tag occluded.
        let frame = (t * CAMERA_HZ).floor() as u64 >= frames;
        if frame {
            frames += 1;
        }
        let dropped = frame && rng.random_range(0.0..1.0) < 0.1;
        let occluded = t >= OCCLUSION.0 && t < OCCLUSION.1;
        let c_m_o = w_m_c.inverse() * tags[guiding];
        let mut detected = false;
        if frame {
            let measured = (!dropped && !occluded)
                .then(|| {
                    let pixels = corners.map(|p| {
                        let c = c_m_o * p;
                        camera.project([c.x, c.y, c.z]).ok()
                    });
                    let inside = pixels.iter().all(|p| {
                        p.is_some_and(|[u, v]| u > 0.0 && v > 0.0 && u < width && v < height)
                    });
                    inside.then(|| {
                        pixels.map(|p| {
                            let [u, v] = p.unwrap();
                            [
                                u + rng.random_range(-0.5..0.5) * 0.6,
                                v + rng.random_range(-0.5..0.5) * 0.6,
                            ]
                        })
                    })
                })
                .flatten();
            // The eye: the corners' centroid (normalised) and the pose estimated from the
            // pixels, the planar ambiguity resolved by the controller's prediction.
            let sighting = measured.map(|noisy| {
                let mut centre = [0.0; 2];
                for uv in &noisy {
                    let p = camera.unproject(*uv);
                    centre[0] += 0.25 * p[0] / p[2];
                    centre[1] += 0.25 * p[1] / p[2];
                }
                let previous = walk.predicted_pose().unwrap();
                let pose = estimate_pose(&noisy, TAG, &camera)
                    .unwrap()
                    .closest_to(&previous)
                    .c_m_o;
                Sighting::new(centre, Some(pose))
            });
            detected = sighting.is_some();
            let answer = walk.frame(sighting.as_ref()).unwrap();
            source = answer.source;
            error = answer.error_norm().unwrap_or(f64::NAN);
        }
        truth.set_from_pose(&c_m_o, &corners).unwrap();
        let true_error = {
            let c = centroid(truth.points()).0;
            c[0].hypot(c[1])
        };
        let margin = corners
            .iter()
            .map(|p| {
                let c = c_m_o * p;
                let [u, v] = camera.project([c.x, c.y, c.z]).unwrap();
                u.min(v).min(width - u).min(height - v)
            })
            .fold(f64::INFINITY, f64::min);
        let walking = (walk.stepper().com() - start_com).xy().norm() > 1e-3;
        let (qdot_change, gaze_qdot_change, foot_error) = if walk.stepper().done() {
            (0.0, 0.0, 0.0)
        } else {
            walk.step().unwrap();
            let qdot = walk.stepper().qdot();
            let change = (qdot - &last_qdot).amax();
            let gaze_change = gaze_dofs
                .iter()
                .map(|&d| (qdot[d] - last_qdot[d]).abs())
                .fold(0.0, f64::max);
            last_qdot.copy_from(qdot);
            let errors = walk.stepper().tick().errors;
            (change, gaze_change, errors.feet[0].0.max(errors.feet[1].0))
        };
        out.push(Record {
            t,
            guiding,
            frame,
            detected,
            source,
            error,
            true_error,
            margin,
            walking,
            qdot_change,
            gaze_qdot_change,
            foot_error,
        });
        if out.len() == walk.stepper().pattern().len() {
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
