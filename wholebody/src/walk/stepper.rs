//! [`Stepper`]: the whole-body walk one control tick at a time, with an optional gaze slot
//! (centering and visual [`GazeTask`]s fed from outside) between feet + CoM and joint limits.

use super::WalkError;
use super::tracker::{TrackingParams, mean_yaw};
use crate::kinematics::{com, forward_kinematics, integrate};
use crate::model::{Data, Frame, JointKind, Model};
use crate::pattern::{FootState, Pattern, wrap_angle};
use crate::sot::{
    ComTask, FramePoseTask, GazeTask, JointLimitTask, Level, PoseComponents, PostureTask,
    SolveMode, Stack, Task,
};
use nalgebra::{
    DMatrixView, DVector, Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3,
};

/// The gaze slot of a [`Stepper`]: a visual task of `visual_rows` rows (e.g. 16 for up to 8
/// point features; rows left zero are inactive) and, above it, a 2-row centering task, both on
/// camera `camera`, between feet + CoM and the joint limits (paper §5.2). Their interaction
/// matrices and errors are set from outside before each tick ([`Stepper::visual_task`] for the
/// servo's `GazeFeed`, or [`Stepper::set_visual`]); until then their rows are zero and the
/// walk is the one without a gaze slot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GazeSlot {
    /// Index of the camera in the model (`Model::camera_id`).
    pub camera: usize,
    /// Rows of the visual task.
    pub visual_rows: usize,
    /// Whether there is a centering level above the visual one.
    pub centering: bool,
    /// Rate λ of the visual and centering levels, 1/s.
    pub gain: f64,
    /// Damping of both levels.
    pub damping: f64,
}

impl GazeSlot {
    /// A slot on `camera` with a 16-row visual task, centering, λ = 2 /s and damping 1e-2 (with
    /// 1e-3 the walking loop limit-cycles in single support: docs/walk.md).
    pub fn new(camera: usize) -> GazeSlot {
        GazeSlot {
            camera,
            visual_rows: 16,
            centering: true,
            gain: 2.0,
            damping: 1e-2,
        }
    }
}

/// The level-1 targets of one sample.
pub(super) struct Targets {
    left: Isometry3<f64>,
    right: Isometry3<f64>,
    com: Vector3<f64>,
    attitude: UnitQuaternion<f64>,
}

fn foot_target(state: &FootState) -> Isometry3<f64> {
    let [w, x, y, z] = state.quaternion;
    Isometry3::from_parts(
        Translation3::from(Vector3::from(state.position)),
        UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)),
    )
}

impl Targets {
    fn at(pattern: &Pattern, k: usize) -> Targets {
        let (l, r) = (&pattern.left_foot[k], &pattern.right_foot[k]);
        Targets {
            left: foot_target(l),
            right: foot_target(r),
            com: Vector3::from(pattern.com[k]),
            attitude: UnitQuaternion::from_axis_angle(&Vector3::z_axis(), mean_yaw(l.yaw, r.yaw)),
        }
    }
}

/// A correction of one tick's targets ([`Stepper::step_with`]), world frame: the CoM target
/// moved by `com`; each foot's (left, right) sole-centre target moved by its offset and turned
/// about the sole centre by its rotation (applied on the left of the target's orientation);
/// the pelvis (and chest) attitude target turned by `attitude`. The default corrects nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Correction {
    /// CoM target offset, metres.
    pub com: Vector3<f64>,
    /// (offset m, rotation) of the left and right foot targets.
    pub feet: [(Vector3<f64>, UnitQuaternion<f64>); 2],
    /// Rotation of the attitude targets.
    pub attitude: UnitQuaternion<f64>,
}

impl Default for Correction {
    fn default() -> Self {
        Correction {
            com: Vector3::zeros(),
            feet: [(Vector3::zeros(), UnitQuaternion::identity()); 2],
            attitude: UnitQuaternion::identity(),
        }
    }
}

impl Correction {
    fn validate(&self) -> Result<(), WalkError> {
        let finite = self.com.iter().all(|x| x.is_finite())
            && self.feet.iter().all(|(p, r)| {
                p.iter().all(|x| x.is_finite()) && r.coords.iter().all(|x| x.is_finite())
            })
            && self.attitude.coords.iter().all(|x| x.is_finite());
        if finite {
            Ok(())
        } else {
            Err(WalkError::Parameter {
                name: "correction",
                value: f64::NAN,
                reason: "must be finite",
            })
        }
    }
}

/// The achieved level-1 errors at a sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TickErrors {
    /// (position m, rotation rad) of the left and right foot against the sample's targets.
    pub feet: [(f64, f64); 2],
    /// CoM error over the tracked coordinates, metres.
    pub com: f64,
}

/// What one tick did and reached (world frame, SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct Tick {
    /// Pattern sample index k.
    pub sample: usize,
    /// Its time, seconds.
    pub time: f64,
    /// Achieved level-1 errors after the tick.
    pub errors: TickErrors,
    /// Largest joint speed the stack asked for before the speed limit (0 at sample 0).
    pub speed: f64,
    /// Whether q̇ was scaled down to `max_joint_speed`.
    pub speed_limited: bool,
    /// Largest distance a joint went beyond its range before it was clamped (0 if none).
    pub clamp_excess: f64,
}

/// `target` moved towards `from` so that it is at most `step` away.
fn towards(from: &Vector3<f64>, target: &Vector3<f64>, step: f64) -> Vector3<f64> {
    let d = target - from;
    let n = d.norm();
    if n > step {
        from + d * (step / n)
    } else {
        *target
    }
}

/// The keyframe the walk starts from and holds the joints near (the posture level): `walk`
/// when the model has one (hrp2c's: the half-sitting legs with the arms kept within the
/// shoulders' width), otherwise `home`.
pub fn walking_keyframe(model: &Model) -> Result<&DVector<f64>, WalkError> {
    match model.keyframe("walk") {
        Ok(q) => Ok(q),
        Err(_) => Ok(model.keyframe("home")?),
    }
}

/// The walking keyframe moved rigidly (translation + turn about z) so that the midpoint and
/// mean yaw of its feet match the pattern's first sample.
fn placed_home(
    model: &Model,
    data: &mut Data,
    pattern: &Pattern,
    left: usize,
    right: usize,
) -> Result<DVector<f64>, WalkError> {
    let mut q = walking_keyframe(model)?.clone();
    forward_kinematics(model, data, q.as_slice())?;
    let (hl, hr) = (data.site_pose(left), data.site_pose(right));
    let yaw_of = |pose: &Isometry3<f64>| {
        let x = pose.rotation * Vector3::x();
        x.y.atan2(x.x)
    };
    let home_mid = 0.5 * (hl.translation.vector + hr.translation.vector);
    let home_yaw = mean_yaw(yaw_of(hl), yaw_of(hr));
    let (l, r) = (&pattern.left_foot[0], &pattern.right_foot[0]);
    let mid = 0.5 * (Vector3::from(l.position) + Vector3::from(r.position));
    let turn = UnitQuaternion::from_axis_angle(
        &Vector3::z_axis(),
        wrap_angle(mean_yaw(l.yaw, r.yaw) - home_yaw),
    );
    let root = model
        .joints
        .iter()
        .find(|j| j.kind == JointKind::Free)
        .map(|j| j.qpos_adr);
    if let Some(a) = root {
        let position = Vector3::new(q[a], q[a + 1], q[a + 2]);
        let moved = mid + turn * (position - home_mid);
        let attitude = turn
            * UnitQuaternion::from_quaternion(Quaternion::new(
                q[a + 3],
                q[a + 4],
                q[a + 5],
                q[a + 6],
            ));
        q.rows_mut(a, 7).copy_from_slice(&[
            moved.x, moved.y, moved.z, attitude.w, attitude.i, attitude.j, attitude.k,
        ]);
    }
    Ok(q)
}

/// Scales `qdot` down so that no entry exceeds `limit` in magnitude; returns the largest entry
/// before scaling.
fn limit_speed(qdot: &mut DVector<f64>, limit: f64) -> f64 {
    let fastest = qdot.amax();
    if fastest > limit {
        *qdot *= limit / fastest;
    }
    fastest
}

/// Clamps every limited joint of `q` onto its range; returns the largest distance a joint was
/// beyond its range (0 when none was).
fn clamp_to_limits(model: &Model, q: &mut DVector<f64>) -> f64 {
    let mut excess = 0.0_f64;
    for j in model.joints.iter().filter(|j| j.kind != JointKind::Free) {
        if let Some([lo, hi]) = j.range {
            let x = q[j.qpos_adr];
            excess = excess.max(lo - x).max(x - hi);
            q[j.qpos_adr] = x.clamp(lo, hi);
        }
    }
    excess
}

/// The smallest distance of a limited joint of `q` to its range, and that joint's index.
pub(super) fn clearance(model: &Model, q: &[f64]) -> Option<(f64, usize)> {
    model
        .joints
        .iter()
        .enumerate()
        .filter(|(_, j)| j.kind != JointKind::Free)
        .filter_map(|(i, j)| {
            j.range
                .map(|[lo, hi]| ((q[j.qpos_adr] - lo).min(hi - q[j.qpos_adr]), i))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
}

/// The whole-body walk of a [`Pattern`], one control tick (one pattern sample, `dt` =
/// the pattern's sample period) per [`step`](Stepper::step).
///
/// [`Stepper::new`] places the robot's home pose on the pattern's first stance and settles it
/// there (as [`track`](super::track) does), leaving the stepper at sample 0. Each
/// [`step`](Stepper::step) sets the stack's targets from the next sample, solves for q̇, limits
/// its speed, integrates q, clamps it into the joint ranges and measures the level-1 errors.
/// The stack is the one of the module documentation, with the optional [`GazeSlot`] levels
/// after feet + CoM: feet + CoM / centering / visual / joint limits / attitudes / posture.
pub struct Stepper {
    model: Model,
    pattern: Pattern,
    params: TrackingParams,
    data: Data,
    stack: Stack,
    left: usize,
    right: usize,
    /// Levels of the centering and visual tasks and of the attitudes.
    centering_level: Option<usize>,
    visual_level: Option<usize>,
    /// The gaze slot's camera.
    gaze_camera: Option<usize>,
    attitude_level: usize,
    q: DVector<f64>,
    next: DVector<f64>,
    qdot: DVector<f64>,
    sample: usize,
    tick: Tick,
    settle_iterations: usize,
    /// Zeros for clearing the gaze tasks (visual rows × 6).
    zeros: Vec<f64>,
}

impl Stepper {
    /// A stepper for `pattern` with `model` (which needs `left_foot`/`right_foot` sites, a
    /// `chest` body and a `home` keyframe, which a `walk` keyframe replaces: [`walking_keyframe`]),
    /// the tracking `params` and an optional gaze slot.
    /// Settles onto the pattern's first sample; fails as [`track`](super::track) does (bad
    /// parameters, an empty pattern, an unreachable initial stance) or on a bad gaze slot.
    pub fn new(
        model: Model,
        pattern: Pattern,
        params: TrackingParams,
        gaze: Option<GazeSlot>,
    ) -> Result<Stepper, WalkError> {
        params.validate()?;
        if pattern.is_empty() {
            return Err(WalkError::EmptyPattern);
        }
        if let Some(slot) = &gaze {
            for (name, value) in [("gaze gain", slot.gain), ("gaze damping", slot.damping)] {
                if !(value.is_finite() && value >= 0.0) {
                    return Err(WalkError::Parameter {
                        name,
                        value,
                        reason: "must be finite and non-negative",
                    });
                }
            }
        }
        let left = model.site_id("left_foot")?;
        let right = model.site_id("right_foot")?;
        let home = walking_keyframe(&model)?.clone();
        let mut data = Data::new(&model);
        let q = placed_home(&model, &mut data, &pattern, left, right)?;

        let first = Targets::at(&pattern, 0);
        let feet: Vec<Box<dyn Task>> = vec![
            Box::new(FramePoseTask::new(
                &model,
                "left foot",
                Frame::Site(left),
                first.left,
            )),
            Box::new(FramePoseTask::new(
                &model,
                "right foot",
                Frame::Site(right),
                first.right,
            )),
            Box::new(ComTask::new(&model, first.com, params.planar_com)),
        ];
        let upright = |name: &str, body: usize| -> Box<dyn Task> {
            Box::new(FramePoseTask::with_components(
                &model,
                name,
                Frame::Body(body),
                Isometry3::from_parts(Translation3::identity(), first.attitude),
                PoseComponents::orientation(),
            ))
        };
        let posture: Vec<Box<dyn Task>> = vec![Box::new(PostureTask::new(&model, home))];
        let period = pattern.sample_period;
        let mut levels = vec![Level::new(feet, 1.0 / period, params.damping)];
        let limits = Level::new(
            vec![Box::new(JointLimitTask::new(
                &model,
                params.joint_limit_margin,
            ))],
            params.joint_limit_gain,
            1e-3,
        );
        let (mut centering_level, mut visual_level) = (None, None);
        let attitude_level;
        if let Some(slot) = &gaze {
            // With a gaze slot the pelvis attitude goes above the gaze (the legs are the
            // walk's: a gaze allowed to turn the pelvis drives the hips into their limits) and
            // the chest is left to the gaze (a chest attitude below it chases the remnant of
            // what the gaze fixed). docs/walk.md has the measurements.
            attitude_level = levels.len();
            levels.push(Level::new(
                vec![upright("pelvis attitude", model.root_body)],
                params.attitude_gain,
                1e-2,
            ));
            if slot.centering {
                centering_level = Some(levels.len());
                let task = GazeTask::new(&model, "centering", slot.camera, 2)?;
                levels.push(Level::new(vec![Box::new(task)], slot.gain, slot.damping));
            }
            visual_level = Some(levels.len());
            let task = GazeTask::new(&model, "visual", slot.camera, slot.visual_rows)?;
            levels.push(Level::new(vec![Box::new(task)], slot.gain, slot.damping));
            levels.push(limits);
        } else {
            let attitude = vec![
                upright("pelvis attitude", model.root_body),
                upright("chest attitude", model.body_id("chest")?),
            ];
            levels.push(limits);
            attitude_level = levels.len();
            levels.push(Level::new(attitude, params.attitude_gain, 1e-2));
        }
        levels.push(Level::new(posture, params.posture_gain, 1e-2));
        let stack = Stack::new(&model, levels)?;
        let (nq, nv) = (model.nq, model.nv);
        let rows = gaze.map_or(2, |g| g.visual_rows.max(2));
        let mut stepper = Stepper {
            model,
            pattern,
            params,
            data,
            stack,
            left,
            right,
            centering_level,
            visual_level,
            gaze_camera: gaze.map(|g| g.camera),
            attitude_level,
            q,
            next: DVector::zeros(nq),
            qdot: DVector::zeros(nv),
            sample: 0,
            tick: Tick {
                sample: 0,
                time: 0.0,
                errors: TickErrors {
                    feet: [(0.0, 0.0); 2],
                    com: 0.0,
                },
                speed: 0.0,
                speed_limited: false,
                clamp_excess: 0.0,
            },
            settle_iterations: 0,
            zeros: vec![0.0; 6 * rows],
        };
        stepper.settle(&first)?;
        let errors = stepper.errors(&first);
        stepper.tick = Tick {
            sample: 0,
            time: stepper.pattern.t[0],
            errors,
            speed: 0.0,
            speed_limited: false,
            clamp_excess: 0.0,
        };
        Ok(stepper)
    }

    /// Newton steps onto the first stance until its errors are 1 % of the tolerances.
    fn settle(&mut self, first: &Targets) -> Result<(), WalkError> {
        let params = self.params;
        let within = |e: &TickErrors, scale: f64| {
            e.feet.iter().all(|&(p, r)| {
                p <= scale * params.position_tolerance && r <= scale * params.rotation_tolerance
            }) && e.com <= scale * params.com_tolerance
        };
        let mut settle = 0;
        loop {
            forward_kinematics(&self.model, &mut self.data, self.q.as_slice())?;
            let errors = self.errors(first);
            if within(&errors, 0.01) {
                break;
            }
            if settle == params.settle_iterations {
                return Err(WalkError::InitialStance {
                    iterations: settle,
                    position: errors.feet[0].0.max(errors.feet[1].0),
                    rotation: errors.feet[0].1.max(errors.feet[1].1),
                    com: errors.com,
                });
            }
            self.set_targets(first);
            self.stack.solve(&self.model, &self.data, &mut self.qdot)?;
            limit_speed(&mut self.qdot, params.max_joint_speed);
            integrate(
                &self.model,
                self.q.as_slice(),
                self.qdot.as_slice(),
                self.pattern.sample_period,
                self.next.as_mut_slice(),
            )?;
            std::mem::swap(&mut self.q, &mut self.next);
            clamp_to_limits(&self.model, &mut self.q);
            settle += 1;
        }
        self.settle_iterations = settle;
        self.qdot.fill(0.0);
        Ok(())
    }

    /// Sets the stack's targets from `targets`, each at most `max_target_step` /
    /// `max_target_turn` from the current kinematics.
    fn set_targets(&mut self, targets: &Targets) {
        let params = &self.params;
        let data = &self.data;
        for (index, site, target) in [(0, self.left, targets.left), (1, self.right, targets.right)]
        {
            let pose = data.site_pose(site);
            let turn = target.rotation * pose.rotation.inverse();
            let angle = turn.angle();
            let turn = if angle > params.max_target_turn {
                UnitQuaternion::from_scaled_axis(
                    turn.scaled_axis() * (params.max_target_turn / angle),
                )
            } else {
                turn
            };
            let bounded = Isometry3::from_parts(
                Translation3::from(towards(
                    &pose.translation.vector,
                    &target.translation.vector,
                    params.max_target_step,
                )),
                turn * pose.rotation,
            );
            if let Some(task) = self.stack.task_mut::<FramePoseTask>(0, index) {
                task.target = bounded;
            }
        }
        let c = com(&self.model, data);
        let mut wanted = targets.com;
        if params.planar_com {
            wanted.z = c.z;
        }
        let step = params.max_target_step;
        if let Some(task) = self.stack.task_mut::<ComTask>(0, 2) {
            task.target = towards(&c, &wanted, step);
        }
        for index in 0..2 {
            if let Some(task) = self
                .stack
                .task_mut::<FramePoseTask>(self.attitude_level, index)
            {
                task.target.rotation = targets.attitude;
            }
        }
    }

    fn errors(&self, targets: &Targets) -> TickErrors {
        let data = &self.data;
        let foot = |site: usize, target: &Isometry3<f64>| {
            let pose = data.site_pose(site);
            let dp = (pose.translation.vector - target.translation.vector).norm();
            let dr = (pose.rotation * target.rotation.inverse()).angle();
            (dp, dr)
        };
        let dc = com(&self.model, data) - targets.com;
        TickErrors {
            feet: [
                foot(self.left, &targets.left),
                foot(self.right, &targets.right),
            ],
            com: if self.params.planar_com {
                dc.xy().norm()
            } else {
                dc.norm()
            },
        }
    }

    /// Advances one control tick, to the next pattern sample: targets, solve, speed limit,
    /// integration over the sample period, clamping into the joint ranges, forward kinematics
    /// and the achieved errors. Fails once the pattern is done, on a solver failure or a
    /// non-finite configuration (the stepper should not be stepped further then).
    pub fn step(&mut self) -> Result<&Tick, WalkError> {
        if self.done() {
            return Err(WalkError::Finished {
                samples: self.pattern.len(),
            });
        }
        let targets = Targets::at(&self.pattern, self.sample + 1);
        self.advance(targets)
    }

    /// [`step`](Stepper::step) with the next sample's level-1 and attitude targets corrected
    /// by `correction` (a stabiliser's: [`Correction`]); the errors of the tick are measured
    /// against the corrected targets. `step_with(&Correction::default())` is `step()`.
    pub fn step_with(&mut self, correction: &Correction) -> Result<&Tick, WalkError> {
        if self.done() {
            return Err(WalkError::Finished {
                samples: self.pattern.len(),
            });
        }
        correction.validate()?;
        let mut targets = Targets::at(&self.pattern, self.sample + 1);
        if *correction != Correction::default() {
            targets.com += correction.com;
            for (target, (offset, turn)) in [&mut targets.left, &mut targets.right]
                .into_iter()
                .zip(correction.feet)
            {
                target.translation.vector += offset;
                target.rotation = turn * target.rotation;
            }
            targets.attitude = correction.attitude * targets.attitude;
        }
        self.advance(targets)
    }

    fn advance(&mut self, targets: Targets) -> Result<&Tick, WalkError> {
        let k = self.sample + 1;
        self.set_targets(&targets);
        self.stack.solve(&self.model, &self.data, &mut self.qdot)?;
        let speed = limit_speed(&mut self.qdot, self.params.max_joint_speed);
        integrate(
            &self.model,
            self.q.as_slice(),
            self.qdot.as_slice(),
            self.pattern.sample_period,
            self.next.as_mut_slice(),
        )?;
        std::mem::swap(&mut self.q, &mut self.next);
        let excess = clamp_to_limits(&self.model, &mut self.q);
        if self.q.iter().any(|x| !x.is_finite()) {
            return Err(WalkError::NonFinite {
                sample: k,
                time: self.pattern.t[k],
            });
        }
        forward_kinematics(&self.model, &mut self.data, self.q.as_slice())?;
        self.sample = k;
        self.tick = Tick {
            sample: k,
            time: self.pattern.t[k],
            errors: self.errors(&targets),
            speed,
            speed_limited: speed > self.params.max_joint_speed,
            clamp_excess: excess,
        };
        Ok(&self.tick)
    }

    /// Replaces the pattern walked from the current sample on by `pattern`, a continuation of
    /// the current one (e.g. [`PatternGenerator::regenerate`](crate::pattern::PatternGenerator::regenerate)
    /// from [`sample`](Stepper::sample), with re-anchored footprints). Refused, the current
    /// pattern kept, when `pattern` has another length, sample period or phase schedule, or
    /// differs from the current one at the current sample (the targets would jump).
    pub fn replace_pattern(&mut self, pattern: Pattern) -> Result<(), WalkError> {
        let old = &self.pattern;
        let k = self.sample;
        let reason = if pattern.len() != old.len() {
            Some(format!(
                "{} samples, the walk has {}",
                pattern.len(),
                old.len()
            ))
        } else if pattern.sample_period != old.sample_period || pattern.phases != old.phases {
            Some("another sample period or phase schedule".to_string())
        } else if pattern.com[k] != old.com[k]
            || pattern.left_foot[k] != old.left_foot[k]
            || pattern.right_foot[k] != old.right_foot[k]
        {
            Some(format!(
                "it differs from the walk's at the current sample {k}"
            ))
        } else {
            None
        };
        if let Some(reason) = reason {
            return Err(WalkError::Replace(reason));
        }
        self.pattern = pattern;
        Ok(())
    }

    /// The last tick (sample 0 right after [`new`](Stepper::new)).
    pub fn tick(&self) -> &Tick {
        &self.tick
    }

    /// Whether the stepper is at the pattern's last sample.
    pub fn done(&self) -> bool {
        self.sample + 1 >= self.pattern.len()
    }

    /// The current pattern sample index.
    pub fn sample(&self) -> usize {
        self.sample
    }

    /// The current time, seconds (the pattern's time of the current sample).
    pub fn time(&self) -> f64 {
        self.pattern.t[self.sample]
    }

    /// The control period, seconds (the pattern's sample period).
    pub fn dt(&self) -> f64 {
        self.pattern.sample_period
    }

    /// The configuration (nq, MuJoCo qpos order).
    pub fn q(&self) -> &DVector<f64> {
        &self.q
    }

    /// The joint velocity of the last tick (nv; zero at sample 0), after the speed limit.
    pub fn qdot(&self) -> &DVector<f64> {
        &self.qdot
    }

    /// The achieved CoM at the current configuration, metres.
    pub fn com(&self) -> Vector3<f64> {
        com(&self.model, &self.data)
    }

    /// The pattern's cart-table ZMP at the current sample, metres (ground plane). The
    /// multibody ZMP needs the motion's accelerations and is computed from the trajectory
    /// (`vigil.walk.multibody_zmp`).
    pub fn zmp(&self) -> [f64; 2] {
        self.pattern.zmp[self.sample]
    }

    /// Newton steps spent settling onto the first stance.
    pub fn settle_iterations(&self) -> usize {
        self.settle_iterations
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The pattern.
    pub fn pattern(&self) -> &Pattern {
        &self.pattern
    }

    /// The kinematics at the current configuration (e.g. the head camera's pose, to project a
    /// landmark).
    pub fn data(&self) -> &Data {
        &self.data
    }

    /// The `left_foot` and `right_foot` site indices.
    pub fn feet_sites(&self) -> (usize, usize) {
        (self.left, self.right)
    }

    /// The stack of tasks.
    pub fn stack(&self) -> &Stack {
        &self.stack
    }

    /// Chooses how the stack factors its levels (default [`SolveMode::Fast`]).
    pub fn set_solve_mode(&mut self, mode: SolveMode) {
        self.stack.set_mode(mode);
    }

    /// Whether the stepper has a gaze slot.
    pub fn has_gaze(&self) -> bool {
        self.visual_level.is_some()
    }

    /// The gaze slot's camera (a model camera index), or `None` without a gaze slot.
    pub fn gaze_camera(&self) -> Option<usize> {
        self.gaze_camera
    }

    /// The visual task of the gaze slot (to feed with the servo's `GazeFeed::feed_visual`), or
    /// `None` without a gaze slot.
    pub fn visual_task(&mut self) -> Option<&mut GazeTask> {
        let level = self.visual_level?;
        self.stack.task_mut::<GazeTask>(level, 0)
    }

    /// The centering task of the gaze slot, or `None` without one.
    pub fn centering_task(&mut self) -> Option<&mut GazeTask> {
        let level = self.centering_level?;
        self.stack.task_mut::<GazeTask>(level, 0)
    }

    /// Sets the visual task's interaction matrix `interaction` (k×6, k ≤ the slot's rows,
    /// optical-frame screw `(v, ω)`) and error `error` (k) for the next ticks; the rows beyond k
    /// are zero (inactive). Rejects a missing slot, a wrong shape or a non-finite entry.
    pub fn set_visual(
        &mut self,
        interaction: DMatrixView<'_, f64>,
        error: &[f64],
    ) -> Result<(), WalkError> {
        let level = self.visual_level.ok_or(WalkError::NoGazeSlot)?;
        set_padded(&mut self.stack, level, interaction, error)
    }

    /// The same for the centering task (k ≤ 2 rows).
    pub fn set_centering(
        &mut self,
        interaction: DMatrixView<'_, f64>,
        error: &[f64],
    ) -> Result<(), WalkError> {
        let level = self.centering_level.ok_or(WalkError::NoGazeSlot)?;
        set_padded(&mut self.stack, level, interaction, error)
    }

    /// Makes the visual and centering tasks inactive (all rows zero): no landmark to servo on.
    pub fn clear_gaze(&mut self) -> Result<(), WalkError> {
        for level in [self.visual_level, self.centering_level]
            .into_iter()
            .flatten()
        {
            let task = self
                .stack
                .task_mut::<GazeTask>(level, 0)
                .ok_or(WalkError::NoGazeSlot)?;
            let k = task.dim();
            let zeros = DMatrixView::from_slice(&self.zeros[..6 * k], k, 6);
            task.set_features(zeros, &self.zeros[..k])?;
        }
        Ok(())
    }
}

/// Writes `interaction` (k×6) and `error` (k) into the first k rows of the gaze task of
/// `level`, zeroing the others.
fn set_padded(
    stack: &mut Stack,
    level: usize,
    interaction: DMatrixView<'_, f64>,
    error: &[f64],
) -> Result<(), WalkError> {
    let task = stack
        .task_mut::<GazeTask>(level, 0)
        .ok_or(WalkError::NoGazeSlot)?;
    let rows = task.dim();
    let k = interaction.nrows();
    if k > rows || interaction.ncols() != 6 || error.len() != k {
        return Err(WalkError::Gaze {
            task: task.name().to_string(),
            reason: format!(
                "expected an interaction matrix of at most {rows}×6 and as many errors, got {}×{} and {}",
                interaction.nrows(),
                interaction.ncols(),
                error.len()
            ),
        });
    }
    let mut l = nalgebra::DMatrix::zeros(rows, 6);
    l.rows_mut(0, k).copy_from(&interaction);
    let mut e = vec![0.0; rows];
    e[..k].copy_from_slice(error);
    task.set_features(l.as_view(), &e)?;
    Ok(())
}
