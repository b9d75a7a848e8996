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
