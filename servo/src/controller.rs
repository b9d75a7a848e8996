//! The gaze controller of the closed loop: everything between "a detection or a track of the
//! guiding landmark arrived" and "the gaze tasks' features for this tick".
//!
//! - [`Schedule`]: which landmark guides at each point of the walk — the plan's samples
//!   followed by the robot's planar pose.
//! - [`GazeController`]: the centering feature of the guiding landmark from a [`Sighting`], its
//!   prediction from the robot's own motion while it is not seen ([`LandmarkPrediction`]: its
//!   last estimated pose, or its map pose after a switch, so the head turns towards the next
//!   landmark at once), hold and release, and the continuity term at switches.
//! - [`GazeWalk`]: the controller, the schedule and the whole-body [`Stepper`] together — the
//!   loop `vigil simulate` runs (one call per rendered frame, one per control tick) and the
//!   Rust tests drive with projected instead of rendered landmarks.
//!
//! `docs/servo.md` ("The gaze controller") has the laws and the constants.

use crate::ServoError;
use crate::feature::ImagePoint;
use crate::localize::{Localizer, lift, planar, planar_base};
use crate::predict::{LandmarkPrediction, PoseSource};
use nalgebra::{DMatrixView, Isometry3, Point3};
use vigil_geom::{Pose2, wrap_angle};
use vigil_wholebody::walk::{
    Correction, Estimate, Estimator, EstimatorParams, Sensed, Stabilizer, StabilizerParams,
    StabilizerState, Stepper,
};

/// One sample of the plan: the planar pose of the robot's centre and the landmark guiding there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScheduleSample {
    /// Position, metres (world frame).
    pub x: f64,
    /// Position, metres.
    pub y: f64,
    /// Heading, radians.
    pub theta: f64,
    /// Index of the guiding landmark (the scene's order).
    pub landmark: usize,
}

/// Which landmark guides: the plan's samples followed by the robot's planar pose. Each call
/// takes, among the next [`Schedule::WINDOW`] samples from the last one matched, the one nearest
/// the pose in (x, y, θ) with [`Schedule::HEADING_WEIGHT`] metres per radian — at a switch the
/// plan turns in place and only the heading tells the turn's samples apart — so the schedule
/// only moves forward.
#[derive(Clone, Debug)]
pub struct Schedule {
    samples: Vec<ScheduleSample>,
    cursor: usize,
}

impl Schedule {
    /// Metres per radian of heading difference when matching the pose to a sample.
    pub const HEADING_WEIGHT: f64 = 0.5;
    /// Samples searched ahead of the last one matched.
    pub const WINDOW: usize = 400;

    /// The schedule of `samples` for a scene with `landmarks` landmarks: at least one sample,
    /// every number finite, every landmark index below `landmarks`.
    pub fn new(samples: Vec<ScheduleSample>, landmarks: usize) -> Result<Self, ServoError> {
        if samples.is_empty() {
            return Err(ServoError::Count {
                what: "schedule samples",
                reason: "a schedule needs at least one sample".into(),
            });
        }
        for (i, s) in samples.iter().enumerate() {
            for (field, v) in [("x", s.x), ("y", s.y), ("theta", s.theta)] {
                if !v.is_finite() {
                    return Err(ServoError::Feature {
                        feature: format!("schedule sample {i}"),
                        field,
                        reason: format!("{v} is not finite"),
                    });
                }
            }
            if s.landmark >= landmarks {
                return Err(ServoError::Feature {
                    feature: format!("schedule sample {i}"),
                    field: "landmark",
                    reason: format!("index {} with {landmarks} landmark(s)", s.landmark),
                });
            }
        }
        Ok(Schedule { samples, cursor: 0 })
    }

    /// The guiding landmark at the planar pose (`x`, `y`, `heading`); moves the cursor.
    pub fn at(&mut self, x: f64, y: f64, heading: f64) -> usize {
        let lo = self.cursor;
        let hi = self.samples.len().min(lo + Self::WINDOW);
        let mut best = (f64::INFINITY, lo);
        for (i, s) in self.samples[lo..hi].iter().enumerate() {
            let cost = (s.x - x).hypot(s.y - y)
                + Self::HEADING_WEIGHT * wrap_angle(s.theta - heading).abs();
            if cost < best.0 {
                best = (cost, lo + i);
            }
        }
        self.cursor = best.1;
        self.samples[self.cursor].landmark
    }

    /// The index of the sample last matched.
    pub fn cursor(&self) -> usize {
        self.cursor
    }

    /// The samples.
    pub fn samples(&self) -> &[ScheduleSample] {
        &self.samples
    }
}

/// The guiding landmark in one camera frame, as the eye (a tag detector, a model tracker) gives
/// it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sighting {
    /// The centering feature: the landmark's centre in normalised image coordinates (a tag's
    /// corner centroid, a tag column's axis, a model face's centroid).
    pub centre: [f64; 2],
    /// The landmark's pose in the optical frame (the point servoed on at its origin), when the
    /// eye estimated one in front of the camera: its depth goes into the interaction matrix.
    pub c_m_o: Option<Isometry3<f64>>,
    /// Whether the pose is good enough to be kept as the landmark's estimate (what the
    /// controller predicts from while the landmark is lost, and a lost model tracker restarts
    /// from); an eye unsure of its pose (a model tracked with a large projection error) says
    /// false and the estimate stays the last confident one, or the map pose.
    pub confident: bool,
    /// Whether the pose's orientation is good enough to measure the robot's heading by (the
    /// drift correction, [`Localizer`]): a tag's is; a model tracker's, off by degrees on a
    /// distant box, is not (its position still is).
    pub heading: bool,
}

impl Sighting {
    /// A confident sighting of `centre` with the pose `c_m_o`.
    pub fn new(centre: [f64; 2], c_m_o: Option<Isometry3<f64>>) -> Self {
        Sighting {
            centre,
            c_m_o,
            confident: true,
            heading: true,
        }
    }
}

/// The controller's constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GazeParams {
    /// A lost landmark without a prediction keeps the last features this long (s), then the
    /// gaze is released to the posture.
    pub hold: f64,
    /// A lost landmark is servoed on its prediction for at most this long (s).
    pub predict: f64,
    /// Decay rate μ of the continuity term at a switch (1/s).
    pub mu: f64,
    /// Whether switches use the continuity term.
    pub continuity: bool,
    /// The depth assumed (m) until a pose has been estimated.
    pub initial_depth: f64,
}

impl Default for GazeParams {
    fn default() -> Self {
        GazeParams {
            hold: 0.5,
            predict: 3.0,
            mu: 4.0,
            continuity: true,
            initial_depth: 3.0,
        }
    }
}

impl GazeParams {
    fn check(&self) -> Result<(), ServoError> {
        for (option, v) in [
            ("hold", self.hold),
            ("predict", self.predict),
            ("mu", self.mu),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ServoError::Option {
                    option,
                    reason: format!("{v} is not finite and ≥ 0"),
                });
            }
        }
        if !(self.initial_depth.is_finite() && self.initial_depth > 0.0) {
            return Err(ServoError::Option {
                option: "initial_depth",
                reason: format!("{} m is not finite and > 0", self.initial_depth),
            });
        }
        Ok(())
    }
}

/// What the gaze tasks get from one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GazeCommand {
    /// The centering task's interaction matrix (the point's at its depth) and the error fed to
    /// it (the feature, less the decaying continuity offset after a switch).
    Centering {
        /// 2×6, optical-frame screw (v, ω).
        interaction: [[f64; 6]; 2],
        /// The error fed to the task.
        error: [f64; 2],
    },
    /// Nothing new: the tasks keep the last features (lost for less than `hold`).
    Hold,
    /// Nothing to servo on: the gaze tasks are made inactive, the posture holds the head.
    Release,
}

/// The controller's answer for one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GazeFrame {
    /// The guiding landmark.
    pub landmark: usize,
    /// Where the feature came from.
    pub source: PoseSource,
    /// The centering feature (normalised coordinates; its desired value is (0, 0)).
    pub feature: Option<[f64; 2]>,
    /// The depth used in the interaction matrix, metres.
    pub depth: Option<f64>,
    /// What the gaze tasks get.
    pub command: GazeCommand,
}

impl GazeFrame {
    /// ‖feature‖: how far the landmark's centre is from the optical axis (normalised).
    pub fn error_norm(&self) -> Option<f64> {
        self.feature.map(|[x, y]| x.hypot(y))
    }

    /// Whether the feature was predicted (the landmark not seen in this frame).
    pub fn predicted(&self) -> bool {
        self.source == PoseSource::Predicted
    }
}

/// The gaze controller: from the guiding landmark's sighting (or its absence) in each frame to
/// the centering task's features.
///
/// - **Seen**: the feature is the sighting's centre, its depth the pose's (the last one when the
///   sighting has none); the landmark's pose in the world is kept (`wMc · cMo`).
/// - **Not seen**: the feature is predicted — the kept pose of this landmark (or, not seen since
///   it became the guiding one, its map pose) seen from the camera pose the kinematics give now —
///   for at most `predict` s since it was last seen (or became the guiding one); past that the
///   last features are held for `hold` s since the last sighting, then the gaze is released.
///   A prediction behind the camera releases at once.
/// - **A switch** (the servoed landmark changes): the error fed is made continuous,
///   `e − exp(−μ (t − t_s)) · (e(t_s) − e_fed(t_s⁻))`, the continuity term of ViSP's
///   `computeControlLaw(t)` applied to the error.
#[derive(Clone, Debug)]
pub struct GazeController {
    params: GazeParams,
    map: Vec<Isometry3<f64>>,
    estimate: Option<(usize, LandmarkPrediction)>,
    guiding: Option<usize>,
    guiding_since: f64,
    last_seen: f64,
    last_depth: f64,
    servoed: Option<usize>,
    last_error: Option<[f64; 2]>,
    jump: [f64; 2],
    t_switch: f64,
}

impl GazeController {
    /// A controller for landmarks whose map poses (`wMo`, the scene's position and facing) are
    /// `map`.
    pub fn new(map: Vec<Isometry3<f64>>, params: GazeParams) -> Result<Self, ServoError> {
        params.check()?;
        if map.is_empty() {
            return Err(ServoError::Count {
                what: "landmarks",
                reason: "the gaze controller needs at least one landmark".into(),
            });
        }
        Ok(GazeController {
            last_depth: params.initial_depth,
            params,
            map,
            estimate: None,
            guiding: None,
            guiding_since: 0.0,
            last_seen: f64::NEG_INFINITY,
            servoed: None,
            last_error: None,
            jump: [0.0; 2],
            t_switch: 0.0,
        })
    }

    /// The constants.
    pub fn params(&self) -> &GazeParams {
        &self.params
    }

    /// The number of landmarks.
    pub fn landmarks(&self) -> usize {
        self.map.len()
    }

    fn check_landmark(&self, landmark: usize) -> Result<(), ServoError> {
        if landmark >= self.map.len() {
            return Err(ServoError::Feature {
                feature: "guiding landmark".into(),
                field: "index",
                reason: format!("{landmark} with {} landmark(s)", self.map.len()),
            });
        }
        Ok(())
    }

    /// The map pose `wMo` of `landmark`.
    pub fn map_pose(&self, landmark: usize) -> Option<&Isometry3<f64>> {
        self.map.get(landmark)
    }

    /// The map pose of `landmark` seen from the camera pose `w_m_c` (`cMo`).
    pub fn map_view(&self, landmark: usize, w_m_c: &Isometry3<f64>) -> Option<Isometry3<f64>> {
        self.map.get(landmark).map(|w_m_o| {
            LandmarkPrediction::with_prior(*w_m_o)
                .predict(w_m_c)
                .unwrap()
        })
    }

    /// The predicted `cMo` of `landmark` from the camera pose `w_m_c`: its last estimate when
    /// it was the last landmark seen, else its map pose (what a model tracker re-initialises
    /// from).
    pub fn predicted_pose(
        &self,
        landmark: usize,
        w_m_c: &Isometry3<f64>,
    ) -> Option<Isometry3<f64>> {
        match &self.estimate {
            Some((k, p)) if *k == landmark => p.predict(w_m_c),
            _ => self.map_view(landmark, w_m_c),
        }
    }

    /// The controller's answer for the frame at time `t` (s) of the guiding `landmark`, seen
    /// from the camera pose `w_m_c` (from the kinematics), with its `sighting` when the eye
    /// found it.
    pub fn frame(
        &mut self,
        t: f64,
        landmark: usize,
        w_m_c: &Isometry3<f64>,
        sighting: Option<&Sighting>,
    ) -> Result<GazeFrame, ServoError> {
        self.check_landmark(landmark)?;
        if !t.is_finite() {
            return Err(ServoError::Option {
                option: "t",
                reason: format!("{t} s is not finite"),
            });
        }
        if self.guiding != Some(landmark) {
            self.guiding = Some(landmark);
            self.guiding_since = t;
        }
        let idle = |source, command| GazeFrame {
            landmark,
            source,
            feature: None,
            depth: None,
            command,
        };
        let (feature, depth, source) = match sighting {
            Some(s) => {
                for (k, v) in s.centre.iter().enumerate() {
                    if !v.is_finite() {
                        return Err(ServoError::Feature {
                            feature: "sighting centre".into(),
                            field: ["x", "y"][k],
                            reason: format!("{v} is not finite"),
                        });
                    }
                }
                let depth = match s.c_m_o {
                    Some(c_m_o) if c_m_o.translation.z > 0.0 => {
                        if s.confident {
                            let mut p = LandmarkPrediction::new();
                            p.update(Some(c_m_o), w_m_c);
                            self.estimate = Some((landmark, p));
                        }
                        c_m_o.translation.z
                    }
                    _ => self.last_depth,
                };
                self.last_seen = t;
                (s.centre, depth, PoseSource::Measured)
            }
            None => {
                let (known, since) = match &self.estimate {
                    Some((k, p)) if *k == landmark => (p.world_pose(), self.last_seen),
                    _ => (
                        Some(self.map[landmark]),
                        self.last_seen.max(self.guiding_since),
                    ),
                };
                let Some(w_m_o) = known.filter(|_| t - since <= self.params.predict) else {
                    let command = if t - self.last_seen > self.params.hold {
                        GazeCommand::Release
                    } else {
                        GazeCommand::Hold
                    };
                    return Ok(idle(PoseSource::Unknown, command));
                };
                let centre = w_m_c.inverse() * Point3::from(w_m_o.translation.vector);
                if centre.z <= 0.0 {
                    return Ok(idle(PoseSource::Unknown, GazeCommand::Release));
                }
                (
                    [centre.x / centre.z, centre.y / centre.z],
                    centre.z,
                    PoseSource::Predicted,
                )
            }
        };
        self.last_depth = depth;
        let interaction = ImagePoint {
            x: feature[0],
            y: feature[1],
            z: depth,
        }
        .interaction();
        if self.servoed != Some(landmark) {
            if self.params.continuity
                && let (Some(_), Some(last)) = (self.servoed, self.last_error)
            {
                self.jump = [feature[0] - last[0], feature[1] - last[1]];
                self.t_switch = t;
            }
            self.servoed = Some(landmark);
        }
        let w = (-self.params.mu * (t - self.t_switch)).exp();
        let error = [feature[0] - w * self.jump[0], feature[1] - w * self.jump[1]];
        self.last_error = Some(error);
        Ok(GazeFrame {
            landmark,
            source,
            feature: Some(feature),
            depth: Some(depth),
            command: GazeCommand::Centering { interaction, error },
        })
    }
}

/// The closed loop's controller side: the whole-body [`Stepper`] (with a gaze slot that has the
/// centering task), the [`Schedule`] and the [`GazeController`]. Per control tick,
/// [`GazeWalk::step`]; per camera frame, [`GazeWalk::frame`] with what the eye saw of
/// [`GazeWalk::guiding`].
pub struct GazeWalk {
    stepper: Stepper,
    schedule: Schedule,
    controller: GazeController,
    camera: usize,
    guiding: usize,
    servo: bool,
    /// The estimator and the stabiliser of the dynamic mode, built at the first
    /// [`GazeWalk::step_sensed`].
    sensed: Option<(Estimator, Stabilizer)>,
    /// The joint servos' stiffness per dof (N·m/rad; 0: no deflection compensation), if set.
    stiffness: Option<Vec<f64>>,
    /// Time constant of the deflection compensation's filter, s.
    deflection_time_constant: f64,
    /// The filtered deflection compensation Δq per dof, and the servos' reference q + Δq.
    deflection: Vec<f64>,
    servo_q: Vec<f64>,
    /// The dynamic mode's drift correction, if set ([`GazeWalk::set_localizer`]).
    localizer: Option<Localizer>,
    /// Seconds spent in the estimator, the stabiliser and the localizer so far.
    stage_seconds: DynamicStageSeconds,
}

/// Wall-clock seconds of the dynamic mode's stages in [`GazeWalk::step_sensed`] (the stack of
/// tasks' step is not in them).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DynamicStageSeconds {
    /// The estimator's update.
    pub estimator: f64,
    /// The stabiliser's update and the deflection compensation.
    pub stabilizer: f64,
    /// The localizer's re-anchoring (the sightings' share is in [`GazeWalk::frame`]'s caller).
    pub localizer: f64,
}

/// Heading of the floating base from its quaternion (w, x, y, z) in `q[3..7]` (MuJoCo's order).
fn base_yaw(q: &[f64]) -> f64 {
    let (w, x, y, z) = (q[3], q[4], q[5], q[6]);
    (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
}

impl GazeWalk {
    /// The loop of `stepper` (its gaze slot's camera is the one servoed), `schedule` and
    /// `controller`; the schedule is matched at the stepper's current configuration.
    pub fn new(
        stepper: Stepper,
        schedule: Schedule,
        controller: GazeController,
    ) -> Result<Self, ServoError> {
        let Some(camera) = stepper.gaze_camera() else {
            return Err(ServoError::Count {
                what: "gaze tasks",
                reason: "the stepper has no gaze slot".into(),
            });
        };
        if let Some(s) = schedule
            .samples()
            .iter()
            .find(|s| s.landmark >= controller.landmarks())
        {
            return Err(ServoError::Count {
                what: "landmarks",
                reason: format!(
                    "the schedule names landmark {} and the controller has {}",
                    s.landmark,
                    controller.landmarks()
                ),
            });
        }
        let mut walk = GazeWalk {
            stepper,
            schedule,
            controller,
            camera,
            guiding: 0,
            servo: true,
            sensed: None,
            stiffness: None,
            deflection_time_constant: 0.5,
            deflection: Vec::new(),
            servo_q: Vec::new(),
            localizer: None,
            stage_seconds: DynamicStageSeconds::default(),
        };
        walk.guiding = walk.match_schedule();
        Ok(walk)
    }

    fn match_schedule(&mut self) -> usize {
        let q = self.stepper.q().as_slice();
        let d = self.drift();
        if d == Pose2::identity() {
            return self.schedule.at(q[0], q[1], base_yaw(q));
        }
        let p = d.compose(&planar_base(q));
        self.schedule.at(p.x, p.y, p.theta)
    }

    /// The robot's planar drift from the reference model, `D` (true base = D ∘ reference
    /// base), as the localizer estimates it; identity in kinematic mode, without a localizer
    /// or with the correction off.
    pub fn drift(&self) -> Pose2 {
        match (&self.localizer, &self.sensed) {
            (Some(l), Some((e, _))) => l.drift(
                planar(&e.estimate().base()),
                planar_base(self.stepper.q().as_slice()),
            ),
            _ => Pose2::identity(),
        }
    }

    /// Seconds spent so far in the dynamic mode's estimator, stabiliser and localizer.
    pub fn stage_seconds(&self) -> DynamicStageSeconds {
        self.stage_seconds
    }

    /// Sets the dynamic mode's drift correction (`None`: none, the default).
    pub fn set_localizer(&mut self, localizer: Option<Localizer>) {
        self.localizer = localizer;
    }

    /// The localizer, if any.
    pub fn localizer(&self) -> Option<&Localizer> {
        self.localizer.as_ref()
    }

    /// Whether the controller's commands reach the gaze tasks (default); without, the walk
    /// keeps the posture's gaze while the controller still follows the landmark (a comparison
    /// run).
    pub fn set_servo(&mut self, servo: bool) -> Result<(), ServoError> {
        self.servo = servo;
        if !servo {
            self.stepper.clear_gaze()?;
        }
        Ok(())
    }

    /// The landmark guiding at the current configuration.
    pub fn guiding(&self) -> usize {
        self.guiding
    }

    /// The stepper.
    pub fn stepper(&self) -> &Stepper {
        &self.stepper
    }

    /// The controller.
    pub fn controller(&self) -> &GazeController {
        &self.controller
    }

    /// The schedule.
    pub fn schedule(&self) -> &Schedule {
        &self.schedule
    }

    /// The servoed camera's optical frame in the world at the current configuration: the
    /// reference model's, moved by the estimated [`drift`](GazeWalk::drift) in dynamic mode.
    pub fn camera_pose(&self) -> Isometry3<f64> {
        let reference = self.stepper.data().camera_optical_pose(self.camera);
        let d = self.drift();
        if d == Pose2::identity() {
            reference
        } else {
            lift(d) * reference
        }
    }

    /// The frame taken now (the stepper's time and configuration) of the guiding landmark,
    /// `sighting` when the eye found it: the controller's answer, applied to the gaze tasks.
    pub fn frame(&mut self, sighting: Option<&Sighting>) -> Result<GazeFrame, ServoError> {
        if let (Some(localizer), Some((estimator, _)), Some(seen)) =
            (self.localizer.as_mut(), self.sensed.as_ref(), sighting)
            && let (true, Some(c_m_o), Some(w_m_o)) = (
                seen.confident,
                seen.c_m_o,
                self.controller.map_pose(self.guiding),
            )
        {
            let w_m_c = estimator.data().camera_optical_pose(self.camera);
            localizer.sighting(w_m_o, &c_m_o, &w_m_c, seen.heading);
        }
        let w_m_c = self.camera_pose();
        let out = self
            .controller
            .frame(self.stepper.time(), self.guiding, &w_m_c, sighting)?;
        match out.command {
            _ if !self.servo => {}
            GazeCommand::Centering { interaction, error } => {
                let l: [f64; 12] = std::array::from_fn(|i| interaction[i % 2][i / 2]);
                self.stepper
                    .set_centering(DMatrixView::from_slice(&l, 2, 6), &error)?;
            }
            GazeCommand::Hold => {}
            GazeCommand::Release => self.stepper.clear_gaze()?,
        }
        Ok(out)
    }

    /// The predicted `cMo` of the guiding landmark now ([`GazeController::predicted_pose`]).
    pub fn predicted_pose(&self) -> Option<Isometry3<f64>> {
        self.controller
            .predicted_pose(self.guiding, &self.camera_pose())
    }

    /// The map pose of the guiding landmark seen from the camera now.
    pub fn map_view(&self) -> Option<Isometry3<f64>> {
        self.controller.map_view(self.guiding, &self.camera_pose())
    }

    /// One control tick of the whole body, then the schedule at the new configuration; returns
    /// the guiding landmark.
    pub fn step(&mut self) -> Result<usize, ServoError> {
        self.stepper.step()?;
        self.guiding = self.match_schedule();
        Ok(self.guiding)
    }

    /// One control tick of the dynamic mode: the estimator reads `sensed` (the plant's sensors
    /// after it tracked the current references), the stabiliser corrects the next sample's
    /// targets from the estimate (not when `stabilize` is false: the references are then
    /// [`step`](GazeWalk::step)'s), the stack of tasks steps on the reference model, and the
    /// schedule is matched. Returns the guiding landmark; the references for the joint servos
    /// are the stepper's `q()` and `qdot()`. The estimator starts from the stepper's
    /// configuration at the first call (the known start), with `EstimatorParams::default()`
    /// and `StabilizerParams::default()` unless [`set_dynamics`](GazeWalk::set_dynamics) chose
    /// others.
    pub fn step_sensed(&mut self, sensed: &Sensed, stabilize: bool) -> Result<usize, ServoError> {
        if self.sensed.is_none() {
            self.set_dynamics(EstimatorParams::default(), StabilizerParams::default())?;
        }
        let Some((estimator, stabilizer)) = self.sensed.as_mut() else {
            unreachable!("built above");
        };
        let model = self.stepper.model();
        let t0 = std::time::Instant::now();
        let estimate = estimator.update(model, sensed)?;
        let t1 = std::time::Instant::now();
        let correction = stabilizer.update(estimate, self.stepper.pattern(), self.stepper.sample());
        // Deflection compensation: the servos' reference leads by the static deflection the
        // measured loads cause, Δq = τ/k, filtered over `deflection_time_constant`.
        let nv = model.nv;
        self.deflection.resize(nv, 0.0);
        if let Some(k) = &self.stiffness {
            let a = self.stepper.dt() / (self.deflection_time_constant + self.stepper.dt());
            for ((deflection, &k), &torque) in self.deflection[6..nv]
                .iter_mut()
                .zip(&k[6..nv])
                .zip(&estimate.joint_torque.as_slice()[6..nv])
            {
                let target = if k > 0.0 { torque / k } else { 0.0 };
                *deflection += a * (target - *deflection);
            }
        }
        let t2 = std::time::Instant::now();
        // at a double support's first sample, the remaining footprints re-anchored onto the
        // plan by the estimated drift
        let drift = self.drift();
        if let Some(localizer) = self.localizer.as_mut()
            && let Some(next) =
                localizer.reanchor(self.stepper.pattern(), self.stepper.sample(), drift)
        {
            self.stepper.replace_pattern(next)?;
        }
        let t3 = std::time::Instant::now();
        let seconds = &mut self.stage_seconds;
        seconds.estimator += (t1 - t0).as_secs_f64();
        seconds.stabilizer += (t2 - t1).as_secs_f64();
        seconds.localizer += (t3 - t2).as_secs_f64();
        if stabilize {
            self.stepper.step_with(&correction)?;
        } else {
            self.stepper.step_with(&Correction::default())?;
        }
        // Hinges only (qpos 7.. ↔ dofs 6..).
        self.servo_q.clear();
        self.servo_q.extend_from_slice(self.stepper.q().as_slice());
        for d in 6..nv {
            self.servo_q[d + 1] += self.deflection[d];
        }
        self.guiding = self.match_schedule();
        Ok(self.guiding)
    }

    /// Sets the joint servos' stiffness per dof (nv entries, N·m/rad; 0 or none: no
    /// compensation) for the deflection compensation of [`step_sensed`](GazeWalk::step_sensed),
    /// its estimate of the loads filtered with `time_constant` (s).
    pub fn set_servo_stiffness(
        &mut self,
        stiffness: Option<Vec<f64>>,
        time_constant: f64,
    ) -> Result<(), ServoError> {
        if !(time_constant.is_finite() && time_constant >= 0.0) {
            return Err(ServoError::Count {
                what: "deflection time constant",
                reason: format!("expected a finite value ≥ 0, got {time_constant}"),
            });
        }
        self.deflection_time_constant = time_constant;
        if let Some(k) = &stiffness {
            let nv = self.stepper.model().nv;
            if k.len() != nv || k.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
                return Err(ServoError::Count {
                    what: "servo stiffness",
                    reason: format!("expected {nv} finite non-negative values, got {}", k.len()),
                });
            }
        }
        self.stiffness = stiffness;
        Ok(())
    }

    /// The joint servos' reference configuration of the last
    /// [`step_sensed`](GazeWalk::step_sensed) (nq): the stepper's q plus the deflection
    /// compensation (the stepper's q when there is none).
    pub fn servo_reference(&self) -> &[f64] {
        if self.servo_q.is_empty() {
            self.stepper.q().as_slice()
        } else {
            &self.servo_q
        }
    }

    /// Builds the dynamic mode's estimator (from the stepper's current configuration) and
    /// stabiliser with these parameters.
    pub fn set_dynamics(
        &mut self,
        estimator: EstimatorParams,
        stabilizer: StabilizerParams,
    ) -> Result<(), ServoError> {
        let model = self.stepper.model();
        let sole = model.sole.unwrap_or([0.24, 0.14]);
        let e = Estimator::new(model, estimator, self.stepper.dt(), self.stepper.q())?;
        let s = Stabilizer::new(stabilizer, self.stepper.pattern(), sole)?;
        self.sensed = Some((e, s));
        Ok(())
    }

    /// The dynamic mode's last estimate and stabiliser state (none before the first
    /// [`step_sensed`](GazeWalk::step_sensed)).
    pub fn estimate(&self) -> Option<(&Estimate, &StabilizerState)> {
        self.sensed.as_ref().map(|(e, s)| (e.estimate(), s.state()))
    }
}
