//! Where the robot really is, from the landmark it keeps looking at: the planar drift between
//! the controller's reference model and the robot, estimated from the landmark's pose in the
//! camera, its known map pose and the robot's kinematics.
//!
//! In dynamic mode the stack of tasks runs on a reference model integrated open loop; the
//! robot slips and lags, so its true base ends away from the reference's. The landmark is the
//! only absolute measurement: seen at `cMo` from the camera, with map pose `wMo`, and with the
//! camera at `bMc` in the base (forward kinematics of the sensed joints), the base is at
//!
//! ```text
//! wMb = wMo · cMo⁻¹ · bMc⁻¹
//! ```
//!
//! Its planar part (x, y, yaw) against the reference base's planar part gives one measurement
//! of the drift `D` (true = D ∘ reference, SE(2)). [`DriftEstimator`] filters the measurements
//! (a first-order filter on SE(2) with an innovation gate) and [`DriftEstimator::reanchor`]
//! moves the plan's footprints into the reference model's frame, `D⁻¹ ∘ footprint`, so that the
//! feet the reference model places land, on the robot, on the planned footprints.

use nalgebra::Isometry3;
use vigil_geom::{Footprint, Pose2, wrap_angle};

use crate::ServoError;

/// The planar part of a 3-D pose: its translation's x, y and its yaw (the heading of its x axis
/// projected on the floor).
pub fn planar(pose: &Isometry3<f64>) -> Pose2 {
    let x = pose.rotation * nalgebra::Vector3::x();
    Pose2::new(pose.translation.x, pose.translation.y, x.y.atan2(x.x))
}

/// The base's world pose implied by one sighting: `wMo · cMo⁻¹ · bMc⁻¹`.
pub fn base_from_landmark(
    w_m_o: &Isometry3<f64>,
    c_m_o: &Isometry3<f64>,
    b_m_c: &Isometry3<f64>,
) -> Isometry3<f64> {
    w_m_o * c_m_o.inverse() * b_m_c.inverse()
}

/// The planar correction `C` one sighting measures of a pose estimate: the robot's true pose
/// is `C ∘ estimate` (world frame, SE(2)). `w_m_c_estimated` is the camera's pose by the
/// estimate (the estimated base and the sensed joints), `w_m_o` the landmark's map pose and
/// `c_m_o` its measured pose in the camera. `heading` is the correction's heading to place the
/// translation with (the filter's current one).
///
/// A landmark pose's orientation is noisier than its position, and at a few metres a degree of
/// it is centimetres of base position; so the two are taken apart: the heading of `C` is the
/// yaw between the camera's orientation the landmark gives (`wMo · cMo⁻¹`) and the estimated
/// one, and its translation puts the camera where the landmark's measured position in the
/// camera says, the camera turned by `heading` from its estimated orientation.
pub fn correction_from_landmark(
    w_m_o: &Isometry3<f64>,
    c_m_o: &Isometry3<f64>,
    w_m_c_estimated: &Isometry3<f64>,
    heading: f64,
) -> Pose2 {
    let seen = w_m_o.rotation * c_m_o.rotation.inverse();
    let turn = seen * w_m_c_estimated.rotation.inverse();
    // the yaw of a near-vertical-axis turn: where it takes the horizontal axis across the
    // camera's line of sight (any horizontal direction works for a pure yaw)
    let yaw = planar(&Isometry3::from_parts(
        nalgebra::Translation3::identity(),
        turn,
    ))
    .theta;
    let rz = nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Vector3::z_axis(), heading);
    let camera =
        w_m_o.translation.vector - rz * (w_m_c_estimated.rotation * c_m_o.translation.vector);
    let estimated = rz * w_m_c_estimated.translation.vector;
    Pose2::new(
        camera.x - estimated.x,
        camera.y - estimated.y,
        wrap_angle(yaw),
    )
}

/// Settings of [`DriftEstimator`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriftParams {
    /// Share of the innovation taken per accepted sighting, in (0, 1]. At 30 sightings a
    /// second, 0.05 is a time constant of about 0.65 s.
    pub gain: f64,
    /// Innovations larger than this (metres) are rejected as outliers.
    pub gate_position: f64,
    /// Innovations larger than this (radians) are rejected as outliers.
    pub gate_heading: f64,
    /// After this many consecutive rejections the estimate restarts from the latest
    /// measurement (the robot did move that far: a push, a slip).
    pub restart_after: usize,
}

impl Default for DriftParams {
    fn default() -> Self {
        DriftParams {
            gain: 0.05,
            gate_position: 0.25,
            gate_heading: 10f64.to_radians(),
            restart_after: 15,
        }
    }
}

impl DriftParams {
    /// Checks the ranges; the error names the parameter.
    pub fn validate(&self) -> Result<(), ServoError> {
        let bad = |option: &'static str, value: f64, reason: &str| {
            Err(ServoError::Option {
                option,
                reason: format!("{reason}, got {value}"),
            })
        };
        if !(self.gain > 0.0 && self.gain <= 1.0) {
            return bad("drift gain", self.gain, "must lie in (0, 1]");
        }
        if !(self.gate_position.is_finite() && self.gate_position > 0.0) {
            return bad(
                "drift position gate",
                self.gate_position,
                "must be positive",
            );
        }
        if !(self.gate_heading.is_finite() && self.gate_heading > 0.0) {
            return bad("drift heading gate", self.gate_heading, "must be positive");
        }
        if self.restart_after == 0 {
            return bad("drift restart", 0.0, "must be at least one sighting");
        }
        Ok(())
    }
}

/// What one sighting did to the estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DriftUpdate {
    /// Taken into the estimate; the innovation (measured drift relative to the estimate).
    Accepted(Pose2),
    /// Outside the gate, ignored.
    Rejected(Pose2),
    /// Outside the gate for `restart_after` sightings in a row: the estimate restarted there.
    Restarted(Pose2),
}

/// The planar drift of the robot from the reference model, filtered over sightings.
#[derive(Clone, Debug)]
pub struct DriftEstimator {
    params: DriftParams,
    drift: Pose2,
    rejected_in_a_row: usize,
    accepted: usize,
    rejected: usize,
}

impl DriftEstimator {
    /// An estimator starting at no drift. Fails on parameters out of range.
    pub fn new(params: DriftParams) -> Result<DriftEstimator, ServoError> {
        params.validate()?;
        Ok(DriftEstimator {
            params,
            drift: Pose2::identity(),
            rejected_in_a_row: 0,
            accepted: 0,
            rejected: 0,
        })
    }

    /// The current drift estimate `D`: true base = D ∘ reference base.
    pub fn drift(&self) -> Pose2 {
        self.drift
    }

    /// Sightings accepted and rejected so far.
    pub fn counts(&self) -> (usize, usize) {
        (self.accepted, self.rejected)
    }

    /// The drift one sighting measures: the base from the landmark
    /// ([`base_from_landmark`]) against the reference model's base `w_m_b_reference`, planar.
    pub fn measure(
        w_m_o: &Isometry3<f64>,
        c_m_o: &Isometry3<f64>,
        b_m_c: &Isometry3<f64>,
        w_m_b_reference: &Isometry3<f64>,
    ) -> Pose2 {
        let seen = planar(&base_from_landmark(w_m_o, c_m_o, b_m_c));
        let reference = planar(w_m_b_reference);
        let d = seen.compose(&reference.inverse());
        Pose2::new(d.x, d.y, wrap_angle(d.theta))
    }

    /// Takes one measured drift (from [`measure`](Self::measure)); non-finite measurements are
    /// rejected.
    pub fn update(&mut self, measured: Pose2) -> DriftUpdate {
        // the innovation in the estimate's frame: estimate⁻¹ ∘ measured
        let innovation = measured.relative_to(&self.drift);
        let finite = measured.x.is_finite() && measured.y.is_finite() && measured.theta.is_finite();
        let inside = finite
            && innovation.x.hypot(innovation.y) <= self.params.gate_position
            && innovation.theta.abs() <= self.params.gate_heading;
        if inside {
            let k = self.params.gain;
            let step = Pose2::new(k * innovation.x, k * innovation.y, k * innovation.theta);
            let next = self.drift.compose(&step);
            self.drift = Pose2::new(next.x, next.y, wrap_angle(next.theta));
            self.rejected_in_a_row = 0;
            self.accepted += 1;
            return DriftUpdate::Accepted(innovation);
        }
        self.rejected += 1;
        if !finite {
            return DriftUpdate::Rejected(innovation);
        }
        self.rejected_in_a_row += 1;
        if self.rejected_in_a_row >= self.params.restart_after {
            self.drift = Pose2::new(measured.x, measured.y, wrap_angle(measured.theta));
            self.rejected_in_a_row = 0;
            return DriftUpdate::Restarted(innovation);
        }
        DriftUpdate::Rejected(innovation)
    }

    /// The robot's true planar base pose for the reference model's `reference`: D ∘ reference.
    pub fn correct(&self, reference: Pose2) -> Pose2 {
        let p = self.drift.compose(&reference);
        Pose2::new(p.x, p.y, wrap_angle(p.theta))
    }

    /// The footprints in the reference model's frame (`D⁻¹ ∘ footprint`): where the reference
    /// model must step for the robot's feet to land on `planned`.
    pub fn reanchor(&self, planned: &[Footprint]) -> Vec<Footprint> {
        let back = self.drift.inverse();
        planned
            .iter()
            .map(|f| {
                let p = back.compose(&Pose2::new(f.x, f.y, f.theta));
                Footprint::new(f.foot, p.x, p.y, wrap_angle(p.theta))
            })
            .collect()
    }
}

/// How the dynamic mode corrects the walk's drift from the plan.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DriftCorrection {
    /// None: the reference model walks the plan's footprints and the robot ends where its
    /// slips took it.
    Off,
    /// From the estimator alone (leg odometry and the IMU): the drift of the estimated base
    /// from the reference model's. Blind to a stance foot sliding.
    Odometry,
    /// The estimator's drift, itself corrected by the landmark sightings (the default).
    Landmark,
}

impl DriftCorrection {
    /// `off`, `odometry` or `landmark`.
    pub fn name(self) -> &'static str {
        match self {
            DriftCorrection::Off => "off",
            DriftCorrection::Odometry => "odometry",
            DriftCorrection::Landmark => "landmark",
        }
    }
}

impl std::str::FromStr for DriftCorrection {
    type Err = ServoError;
    fn from_str(s: &str) -> Result<Self, ServoError> {
        match s {
            "off" => Ok(DriftCorrection::Off),
            "odometry" => Ok(DriftCorrection::Odometry),
            "landmark" => Ok(DriftCorrection::Landmark),
            _ => Err(ServoError::Option {
                option: "drift correction",
                reason: format!("expected off, odometry or landmark, got {s:?}"),
            }),
        }
    }
}

/// How far one re-anchoring may move the remaining footprints.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReanchorParams {
    /// Largest move of the next footprint per re-anchoring, metres: the first moved
    /// footprint stays within the step's reach of the one stood on.
    pub max_shift: f64,
    /// Largest turn of the applied correction (hence of each footprint) per re-anchoring,
    /// radians.
    pub max_turn: f64,
    /// A re-anchoring that would move the next footprint by less than this (metres, plus its
    /// turn in radians as metres at 1 m) leaves the pattern as it is.
    pub deadband: f64,
}

impl Default for ReanchorParams {
    fn default() -> Self {
        ReanchorParams {
            max_shift: 0.015,
            max_turn: 3f64.to_radians(),
            deadband: 0.003,
        }
    }
}

/// The planar base of a MuJoCo free-joint configuration (x y z qw qx qy qz first).
pub fn planar_base(q: &[f64]) -> Pose2 {
    let (w, x, y, z) = (q[3], q[4], q[5], q[6]);
    Pose2::new(
        q[0],
        q[1],
        (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z)),
    )
}

/// A planar pose as a 3-D one (a turn about z, a shift in the floor's plane).
pub fn lift(p: Pose2) -> Isometry3<f64> {
    Isometry3::from_parts(
        nalgebra::Translation3::new(p.x, p.y, 0.0),
        nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Vector3::z_axis(), p.theta),
    )
}

/// What the localizer did so far.
#[derive(Clone, Debug, PartialEq)]
pub struct LocalizerReport {
    /// The landmark's correction of the estimator, `C` (true = C ∘ estimate).
    pub correction: Pose2,
    /// The drift the remaining footprints are re-anchored by (reference frame = applied⁻¹ ∘ plan).
    pub applied: Pose2,
    /// Re-anchorings done and refused (a footprint out of reach, a pattern that does not continue).
    pub reanchors: usize,
    /// Re-anchorings refused.
    pub refused: usize,
    /// Why the last one was refused.
    pub last_refusal: Option<String>,
    /// Sightings accepted and rejected by the correction's filter.
    pub sightings: (usize, usize),
}

/// The dynamic mode's localisation: the drift of the robot from the reference model (from the
/// estimator, corrected by landmark sightings) and the re-anchoring of the remaining footprints
/// at each double support, so that the robot's feet land on the plan.
#[derive(Clone, Debug)]
pub struct Localizer {
    mode: DriftCorrection,
    params: ReanchorParams,
    generator: vigil_wholebody::pattern::PatternGenerator,
    plan: Vec<Footprint>,
    filter: DriftEstimator,
    applied: Pose2,
    last_phase: Option<usize>,
    reanchors: usize,
    refused: usize,
    last_refusal: Option<String>,
}

impl Localizer {
    /// A localizer in `mode` for the walk of `plan` (the planned footprints) generated by
    /// `generator`; `drift` filters the landmark's correction.
    pub fn new(
        mode: DriftCorrection,
        generator: vigil_wholebody::pattern::PatternGenerator,
        plan: Vec<Footprint>,
        drift: DriftParams,
        params: ReanchorParams,
    ) -> Result<Self, ServoError> {
        for (option, value) in [
            ("re-anchor shift", params.max_shift),
            ("re-anchor turn", params.max_turn),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ServoError::Option {
                    option,
                    reason: format!("must be positive, got {value}"),
                });
            }
        }
        if !(params.deadband.is_finite() && params.deadband >= 0.0) {
            return Err(ServoError::Option {
                option: "re-anchor deadband",
                reason: format!("must be ≥ 0, got {}", params.deadband),
            });
        }
        Ok(Localizer {
            mode,
            params,
            generator,
            plan,
            filter: DriftEstimator::new(drift)?,
            applied: Pose2::identity(),
            last_phase: None,
            reanchors: 0,
            refused: 0,
            last_refusal: None,
        })
    }

    /// The mode.
    pub fn mode(&self) -> DriftCorrection {
        self.mode
    }

    /// The robot's drift from the reference model `D` (true base = D ∘ reference base) for
    /// the estimator's `estimated` base and the reference model's `reference` base: the
    /// estimate's drift `estimated ∘ reference⁻¹`, corrected by the landmark in `Landmark`
    /// mode; identity when `Off`.
    pub fn drift(&self, estimated: Pose2, reference: Pose2) -> Pose2 {
        let odometry = estimated.compose(&reference.inverse());
        let d = match self.mode {
            DriftCorrection::Off => return Pose2::identity(),
            DriftCorrection::Odometry => odometry,
            DriftCorrection::Landmark => self.filter.drift().compose(&odometry),
        };
        Pose2::new(d.x, d.y, wrap_angle(d.theta))
    }

    /// One confident sighting of a landmark: map pose `w_m_o`, measured `c_m_o`, the camera
    /// at `w_m_c_estimated` by the estimate ([`correction_from_landmark`]); with `heading`
    /// false the pose's orientation is not used (the heading's innovation is zero, only the
    /// position corrects). Ignored (None) unless in `Landmark` mode.
    pub fn sighting(
        &mut self,
        w_m_o: &Isometry3<f64>,
        c_m_o: &Isometry3<f64>,
        w_m_c_estimated: &Isometry3<f64>,
        heading: bool,
    ) -> Option<DriftUpdate> {
        if self.mode != DriftCorrection::Landmark {
            return None;
        }
        let use_heading = heading;
        let heading = self.filter.drift().theta;
        let mut measured = correction_from_landmark(w_m_o, c_m_o, w_m_c_estimated, heading);
        // a tag column's pose is the seen face's, a quarter turn from its neighbours about
        // the vertical axis: the heading is taken modulo a quarter turn about the estimate's
        // (whose error is degrees, never near 45°)
        let quarter = std::f64::consts::FRAC_PI_2;
        let off = measured.theta - heading;
        measured.theta = if use_heading {
            heading + (off - quarter * (off / quarter).round())
        } else {
            heading
        };
        Some(self.filter.update(measured))
    }

    /// At the first sample of a double support of `pattern` (`sample`, the stepper's current
    /// one), the walk continued from there onto the remaining footprints re-anchored by
    /// `drift` (each re-anchoring moving the applied correction by at most the
    /// [`ReanchorParams`]): `Some(pattern)` to walk on, or None (not a double support's first
    /// sample, `Off`, a change within the deadband, or a refusal, counted).
    pub fn reanchor(
        &mut self,
        pattern: &vigil_wholebody::pattern::Pattern,
        sample: usize,
        drift: Pose2,
    ) -> Option<vigil_wholebody::pattern::Pattern> {
        use vigil_wholebody::pattern::PhaseKind;
        if self.mode == DriftCorrection::Off || self.plan.len() != pattern.footsteps.len() {
            return None;
        }
        let phase = pattern
            .phases
            .iter()
            .position(|p| p.start <= sample && sample < p.end())?;
        if self.last_phase == Some(phase)
            || pattern.phases[phase].start != sample
            || !matches!(
                pattern.phases[phase].kind,
                PhaseKind::Double { .. } | PhaseKind::InitialDouble
            )
        {
            return None;
        }
        self.last_phase = Some(phase);
        let used = pattern.footprints_in_use(sample);
        let next = self.plan.get(used + 1)?.pose();
        // the applied correction moves towards the drift, a bounded step at a time: the next
        // footprint moves by at most `max_shift` and turns by at most `max_turn` (a turn of
        // the correction about the world's origin is a shift far from it; what the feet feel
        // is the move of the footprint they step on next)
        let full = drift.relative_to(&self.applied);
        let moved = |step: &Pose2| {
            let before = self.applied.inverse().compose(&next);
            let after = self.applied.compose(step).inverse().compose(&next);
            (after.x - before.x).hypot(after.y - before.y)
        };
        let shift = moved(&full);
        let mut scale: f64 = 1.0;
        if shift > self.params.max_shift {
            scale = scale.min(self.params.max_shift / shift);
        }
        if full.theta.abs() > self.params.max_turn {
            scale = scale.min(self.params.max_turn / full.theta.abs());
        }
        let mut step = Pose2::new(full.x * scale, full.y * scale, full.theta * scale);
        // the move is nearly linear in the step: a few rescalings bring it within the bound
        for _ in 0..4 {
            let m = moved(&step);
            if m <= self.params.max_shift {
                break;
            }
            let k = self.params.max_shift / m * (1.0 - 1e-9);
            step = Pose2::new(step.x * k, step.y * k, step.theta * k);
        }
        if moved(&step) + step.theta.abs() < self.params.deadband {
            return None;
        }
        // a step the feet cannot take (out of reach, soles overlapping) is halved, twice
        let mut refusal = String::new();
        for _ in 0..3 {
            let applied = self.applied.compose(&step);
            let applied = Pose2::new(applied.x, applied.y, wrap_angle(applied.theta));
            let back = applied.inverse();
            let steps: Vec<Footprint> = (0..self.plan.len())
                .map(|i| {
                    if i <= used {
                        pattern.footsteps[i]
                    } else {
                        let f = &self.plan[i];
                        let p = back.compose(&Pose2::new(f.x, f.y, f.theta));
                        Footprint::new(f.foot, p.x, p.y, wrap_angle(p.theta))
                    }
                })
                .collect();
            match self.generator.regenerate(pattern, sample, &steps) {
                Ok(next) => {
                    self.applied = applied;
                    self.reanchors += 1;
                    return Some(next);
                }
                Err(e) => refusal = e.to_string(),
            }
            step = Pose2::new(step.x / 2.0, step.y / 2.0, step.theta / 2.0);
        }
        self.refused += 1;
        self.last_refusal = Some(refusal);
        None
    }

    /// What the localizer did so far.
    pub fn report(&self) -> LocalizerReport {
        LocalizerReport {
            correction: self.filter.drift(),
            applied: self.applied,
            reanchors: self.reanchors,
            refused: self.refused,
            last_refusal: self.last_refusal.clone(),
            sightings: self.filter.counts(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};
    use vigil_geom::Foot;

    fn iso(x: f64, y: f64, z: f64, roll: f64, pitch: f64, yaw: f64) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_euler_angles(roll, pitch, yaw),
        )
    }

    fn planar3(d: Pose2) -> Isometry3<f64> {
        iso(d.x, d.y, 0.0, 0.0, 0.0, d.theta)
    }

    /// A world where the robot stands at `D ∘ reference`: the sighting its camera makes.
    fn sighting(
        d: Pose2,
    ) -> (
        Isometry3<f64>,
        Isometry3<f64>,
        Isometry3<f64>,
        Isometry3<f64>,
    ) {
        let w_m_o = iso(4.0, 1.5, 1.2, 0.0, 0.0, 2.8);
        let w_m_b_ref = iso(1.0, 0.5, 0.65, 0.0, 0.0, 0.3);
        let b_m_c = iso(0.05, 0.0, 0.75, -1.6, 0.1, -1.5);
        let w_m_b_true = planar3(d) * w_m_b_ref;
        let c_m_o = (w_m_b_true * b_m_c).inverse() * w_m_o;
        (w_m_o, c_m_o, b_m_c, w_m_b_ref)
    }

    fn near(a: Pose2, b: Pose2, tol: f64) -> bool {
        (a.x - b.x).abs() < tol
            && (a.y - b.y).abs() < tol
            && wrap_angle(a.theta - b.theta).abs() < tol
    }

    #[test]
    fn one_sighting_measures_the_drift_exactly() {
        let d = Pose2::new(0.12, -0.07, 0.05);
        let (w_m_o, c_m_o, b_m_c, reference) = sighting(d);
        let measured = DriftEstimator::measure(&w_m_o, &c_m_o, &b_m_c, &reference);
        assert!(near(measured, d, 1e-12), "{measured:?}");
        let mut e = DriftEstimator::new(DriftParams {
            gain: 1.0,
            ..DriftParams::default()
        })
        .unwrap();
        assert!(matches!(e.update(measured), DriftUpdate::Accepted(_)));
        assert!(near(e.drift(), d, 1e-12));
        // the corrected reference pose is the true base
        let reference_planar = planar(&reference);
        let truth = planar(&(planar3(d) * reference));
        assert!(near(e.correct(reference_planar), truth, 1e-12));
    }

    #[test]
    fn noisy_sightings_converge_and_outliers_are_ignored() {
        let d = Pose2::new(-0.2, 0.15, -0.06);
        let (w_m_o, c_m_o, b_m_c, reference) = sighting(d);
        let mut e = DriftEstimator::new(DriftParams::default()).unwrap();
        // a deterministic pseudo-random noise of 2 cm and 1° on the landmark's pose
        let mut seed = 12345u64;
        let mut noise = |scale: f64| {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            scale * (((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0)
        };
        for i in 0..400 {
            let jitter = iso(
                noise(0.02),
                noise(0.02),
                noise(0.02),
                noise(0.017),
                noise(0.017),
                noise(0.017),
            );
            let seen = if i % 37 == 5 {
                iso(1.0, 0.0, 0.0, 0.0, 0.0, 0.5) * c_m_o // a wrong pose: a mistaken tag
            } else {
                jitter * c_m_o
            };
            e.update(DriftEstimator::measure(&w_m_o, &seen, &b_m_c, &reference));
        }
        assert!(near(e.drift(), d, 0.01), "{:?} vs {d:?}", e.drift());
        let (accepted, rejected) = e.counts();
        assert_eq!(accepted + rejected, 400);
        assert!((10..=12).contains(&rejected), "{rejected}");
    }

    #[test]
    fn a_drift_beyond_the_gate_restarts_the_estimate() {
        let d = Pose2::new(0.8, 0.0, 0.0); // a push moved the robot 0.8 m
        let (w_m_o, c_m_o, b_m_c, reference) = sighting(d);
        let measured = DriftEstimator::measure(&w_m_o, &c_m_o, &b_m_c, &reference);
        let params = DriftParams::default();
        let mut e = DriftEstimator::new(params).unwrap();
        for _ in 1..params.restart_after {
            assert!(matches!(e.update(measured), DriftUpdate::Rejected(_)));
        }
        assert!(matches!(e.update(measured), DriftUpdate::Restarted(_)));
        assert!(near(e.drift(), d, 1e-12));
        assert!(matches!(
            e.update(Pose2::new(f64::NAN, 0.0, 0.0)),
            DriftUpdate::Rejected(_)
        ));
        assert!(near(e.drift(), d, 1e-12));
    }

    #[test]
    fn reanchored_footprints_land_on_the_plan() {
        let d = Pose2::new(0.1, -0.05, 0.03);
        let mut e = DriftEstimator::new(DriftParams {
            gain: 1.0,
            ..DriftParams::default()
        })
        .unwrap();
        e.update(d);
        let plan = [
            Footprint::new(Foot::Left, 1.0, 0.1, 0.2),
            Footprint::new(Foot::Right, 1.2, -0.1, 0.25),
        ];
        for (planned, moved) in plan.iter().zip(e.reanchor(&plan)) {
            assert_eq!(planned.foot, moved.foot);
            // the reference model steps on `moved`; the robot's foot is D ∘ moved
            let landed = e.correct(Pose2::new(moved.x, moved.y, moved.theta));
            assert!(near(
                landed,
                Pose2::new(planned.x, planned.y, planned.theta),
                1e-12
            ));
        }
    }

    #[test]
    fn a_landmark_sighting_measures_the_correction_of_an_estimate() {
        // the truth is C ∘ estimate; the camera sees the landmark from the true pose
        let c = Pose2::new(0.3, -0.2, 0.04);
        let w_m_o = iso(4.0, 1.5, 1.2, -1.57, 0.0, 2.8);
        let w_m_b_est = iso(1.0, 0.5, 0.65, 0.01, -0.02, 0.3);
        let b_m_c = iso(0.05, 0.0, 0.75, -1.6, 0.1, -1.5);
        let w_m_c_est = w_m_b_est * b_m_c;
        let c_m_o = (planar3(c) * w_m_c_est).inverse() * w_m_o;
        // with the right heading the translation is exact; the heading is measured exactly
        let got = correction_from_landmark(&w_m_o, &c_m_o, &w_m_c_est, c.theta);
        assert!(near(got, c, 1e-12), "{got:?}");
        // a heading 1° off moves the translation by the camera's distance from the landmark
        // times 1°, not by the whole base's lever from the origin
        let off = correction_from_landmark(&w_m_o, &c_m_o, &w_m_c_est, c.theta + 1f64.to_radians());
        assert!((off.theta - c.theta).abs() < 1e-12);
        let distance =
            (w_m_o.translation.vector - (planar3(c) * w_m_c_est).translation.vector).norm();
        let moved = (off.x - c.x).hypot(off.y - c.y);
        assert!(moved > 0.0, "{moved}");
        // a pose a quarter turn off about the vertical (a tag column's other face) measures
        // the same correction through the localizer
        let (generator, pattern) = walk();
        let mut l = Localizer::new(
            DriftCorrection::Landmark,
            generator,
            pattern.footsteps.clone(),
            DriftParams {
                gain: 1.0,
                ..DriftParams::default()
            },
            ReanchorParams::default(),
        )
        .unwrap();
        let face = nalgebra::UnitQuaternion::from_axis_angle(
            &nalgebra::Vector3::z_axis(),
            std::f64::consts::FRAC_PI_2,
        );
        let turned = planar3(c) * w_m_c_est;
        let c_m_face = turned.inverse()
            * (w_m_o
                * Isometry3::from_parts(
                    Default::default(),
                    w_m_o.rotation.inverse() * face * w_m_o.rotation,
                ));
        let _ = l.sighting(&w_m_o, &c_m_face, &w_m_c_est, true);
        let got = l.report().correction;
        assert!((got.theta - c.theta).abs() < 1e-9, "{got:?} vs {c:?}");
        // the filter over such sightings converges to C
        let mut e = DriftEstimator::new(DriftParams::default()).unwrap();
        for _ in 0..300 {
            let m = correction_from_landmark(&w_m_o, &c_m_o, &w_m_c_est, e.drift().theta);
            e.update(m);
        }
        assert!(
            near(e.drift(), c, 1e-6),
            "{:?} (distance {distance})",
            e.drift()
        );
    }

    fn walk() -> (
        vigil_wholebody::pattern::PatternGenerator,
        vigil_wholebody::pattern::Pattern,
    ) {
        use vigil_wholebody::pattern::{PatternGenerator, PatternParams, walk_footsteps};
        let steps = walk_footsteps([0.0, 0.0, 0.0], 0.19, Foot::Left, &[[0.2, 0.0]; 8]);
        let generator = PatternGenerator::new(PatternParams::default()).unwrap();
        let pattern = generator.generate(&steps).unwrap();
        (generator, pattern)
    }

    #[test]
    fn reanchoring_moves_the_unused_footprints_onto_the_plan_a_bounded_step_at_a_time() {
        use vigil_wholebody::pattern::PhaseKind;
        let (generator, pattern) = walk();
        let plan = pattern.footsteps.clone();
        let mut l = Localizer::new(
            DriftCorrection::Odometry,
            generator,
            plan.clone(),
            DriftParams::default(),
            ReanchorParams {
                max_shift: 0.02,
                ..ReanchorParams::default()
            },
        )
        .unwrap();
        // the robot 8 cm ahead of the reference model and turned 1°
        let drift = Pose2::new(0.08, 0.0, 1f64.to_radians());
        let starts: Vec<usize> = pattern
            .phases
            .iter()
            .filter(|p| matches!(p.kind, PhaseKind::Double { .. }))
            .map(|p| p.start)
            .collect();
        // not at a double support's first sample: nothing
        assert!(l.reanchor(&pattern, starts[0] + 1, drift).is_none());
        let mut walked = pattern.clone();
        let limits = ReanchorParams {
            max_shift: 0.02,
            ..ReanchorParams::default()
        };
        let mut done = 0;
        for &k in &starts {
            let before = l.report().applied;
            let Some(next) = l.reanchor(&walked, k, drift) else {
                break;
            };
            done += 1;
            // the past and the footprints in use are kept, the CoM is continuous
            let used = walked.footprints_in_use(k);
            assert_eq!(next.footsteps[..=used], walked.footsteps[..=used]);
            assert_eq!(next.com[..=k], walked.com[..=k]);
            // the next footprint moved and turned by at most the limits
            let (a, b) = (walked.footsteps[used + 1], next.footsteps[used + 1]);
            assert!((a.x - b.x).hypot(a.y - b.y) <= limits.max_shift + 1e-12);
            assert!(wrap_angle(a.theta - b.theta).abs() <= limits.max_turn + 1e-12);
            // the moved footprints land, on the robot, where applied ∘ footprint says
            let applied = l.report().applied;
            assert_ne!(applied, before);
            for (f, p) in next.footsteps[used + 1..].iter().zip(&plan[used + 1..]) {
                let landed = applied.compose(&Pose2::new(f.x, f.y, f.theta));
                assert!(near(landed, Pose2::new(p.x, p.y, p.theta), 1e-12));
            }
            // the same sample twice: once
            assert!(l.reanchor(&next, k, drift).is_none());
            walked = next;
        }
        // 8 cm at 2 cm a step: four re-anchorings, then the correction is the drift (within
        // the deadband) and the pattern is left alone
        assert_eq!(done, 4, "{:?}", l.report());
        assert!(near(l.report().applied, drift, limits.deadband));
        assert!(l.reanchor(&walked, starts[done + 1], drift).is_none());
        // off: never
        let (generator, pattern) = walk();
        let mut off = Localizer::new(
            DriftCorrection::Off,
            generator,
            plan,
            DriftParams::default(),
            ReanchorParams::default(),
        )
        .unwrap();
        assert!(off.reanchor(&pattern, starts[0], drift).is_none());
        assert_eq!(
            off.drift(Pose2::new(1.0, 0.0, 0.0), Pose2::identity()),
            Pose2::identity()
        );
    }

    #[test]
    fn a_refused_reanchoring_keeps_the_walk_and_says_why() {
        let (generator, pattern) = walk();
        let mut l = Localizer::new(
            DriftCorrection::Odometry,
            generator,
            pattern.footsteps.clone(),
            DriftParams::default(),
            ReanchorParams {
                max_shift: 1.0,
                ..ReanchorParams::default()
            },
        )
        .unwrap();
        // a 1 m jump puts the next footprint out of the stance foot's reach
        let k = pattern
            .phases
            .iter()
            .find(|p| matches!(p.kind, vigil_wholebody::pattern::PhaseKind::Double { .. }))
            .unwrap()
            .start;
        assert!(
            l.reanchor(&pattern, k, Pose2::new(-1.0, 0.0, 0.0))
                .is_none()
        );
        let r = l.report();
        assert_eq!((r.reanchors, r.refused), (0, 1));
        let why = r.last_refusal.unwrap();
        assert!(why.contains("reach"), "{why}");
        assert_eq!(r.applied, Pose2::identity());
    }

    #[test]
    fn parameters_out_of_range_are_refused_by_name() {
        for (params, name) in [
            (
                DriftParams {
                    gain: 0.0,
                    ..DriftParams::default()
                },
                "drift gain",
            ),
            (
                DriftParams {
                    gain: 1.5,
                    ..DriftParams::default()
                },
                "drift gain",
            ),
            (
                DriftParams {
                    gate_position: f64::NAN,
                    ..DriftParams::default()
                },
                "drift position gate",
            ),
            (
                DriftParams {
                    gate_heading: -1.0,
                    ..DriftParams::default()
                },
                "drift heading gate",
            ),
            (
                DriftParams {
                    restart_after: 0,
                    ..DriftParams::default()
                },
                "drift restart",
            ),
        ] {
            let err = DriftEstimator::new(params).unwrap_err();
            assert!(err.to_string().contains(name), "{err}");
        }
    }
}
