//! [`Stabilizer`]: corrections of the whole-body references from the estimated state
//! (docs/dynamics.md, "Stabiliser"). The stack of tasks keeps running on the reference model,
//! integrated open loop; each tick the stabiliser turns the difference between the estimate
//! and the reference into a [`Correction`] of the next targets:
//!
//! - **DCM feedback** (Englsberger's divergent component of motion ξ = c + ċ/ω, ω = √(g/z_c);
//!   Kajita et al. 2010's LIPM tracking, as lipm_walking_controller uses it): the desired ZMP
//!   `p_d = p_ref + k_ξ (ξ − ξ_ref)`, the error saturated at `dcm_error_limit`. The pattern's
//!   CoM, CoM velocity and ZMP are carried into the estimate's frame by the planar transform
//!   that puts the pattern's contact feet onto the estimated ones (the support frame: a turn
//!   and a shift, weighted by the normal forces), so that balance is regulated against the
//!   support and the walk's drift is left to the landmark.
//! - **CoM compliance** (hrpsys-base's TPCC law, Kajita 2010): the CoM target moves by Δc with
//!   `Δċ = k_x (c_ref − c) − k_p (p_d − p)` (c, p measured), saturated at `com_limit`.
//! - **Foot damping** (hrpsys-base's EEFM damping control): `p_d` is split between the contact
//!   feet (in double support by the projection of `p_d` on the line between the soles, the
//!   remainder shared), each foot's desired centre of pressure kept `sole_margin` inside its
//!   sole; each foot's target turns about its sole's x and y axes by Δθ with
//!   `Δθ̇ = (τ − τ_d)/D − Δθ/T` (τ, τ_d: the measured and desired ground moments about the
//!   sole centre, with the measured normal force), saturated at `foot_rotation_limit`; a foot
//!   in the air returns with `swing_time_constant`.
//! - **Body attitude** (hrpsys-base's body attitude control): the attitude target turns by
//!   Δφ (roll, pitch) with `Δφ̇ = −k_b (φ − φ_ref) − Δφ/T_b`, saturated at `attitude_limit`.

use super::WalkError;
use super::estimator::{Estimate, GRAVITY};
use super::stepper::Correction;
use crate::pattern::{Pattern, Support};
use nalgebra::{UnitQuaternion, Vector2, Vector3};

/// The stabiliser's gains and limits (docs/dynamics.md has their sources).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StabilizerParams {
    /// DCM gain k_ξ (> 1 for the DCM error to converge).
    pub dcm_gain: f64,
    /// Saturation of the DCM error, m.
    pub dcm_error_limit: f64,
    /// CoM position gain k_x of the compliance law, 1/s.
    pub com_gain: f64,
    /// ZMP gain k_p of the compliance law (m/s per m).
    pub zmp_gain: f64,
    /// Saturation of the CoM offset (each horizontal axis), m.
    pub com_limit: f64,
    /// Foot damping D, N·m·s/rad.
    pub foot_damping: f64,
    /// Return time constant of a contact foot's rotation, s.
    pub foot_time_constant: f64,
    /// Return time constant of a foot's rotation in the air, s.
    pub swing_time_constant: f64,
    /// Saturation of a foot's rotation about each axis, rad.
    pub foot_rotation_limit: f64,
    /// The desired centres of pressure stay this far inside the soles, m.
    pub sole_margin: f64,
    /// Body attitude gain k_b, 1/s.
    pub attitude_gain: f64,
    /// Body attitude return time constant T_b, s.
    pub attitude_time_constant: f64,
    /// Saturation of the attitude correction (roll, pitch), rad.
    pub attitude_limit: f64,
}

impl Default for StabilizerParams {
    /// k_ξ 1.5; |ξ − ξ_ref| ≤ 0.1 m; k_x 0, k_p 0.2 m/s per m, |Δc| ≤ 0.05 m; D 100 N·m·s/rad,
    /// T 1.5 s (0.1 s in the air), |Δθ| ≤ 10°, 1 cm sole margin; k_b 0 (off), T_b 10 s,
    /// |Δφ| ≤ 10°. docs/dynamics.md has the sources and the measurements behind them (k_x > 0
    /// and k_b > 0 made the harness's walk fall or tilt more).
    fn default() -> Self {
        StabilizerParams {
            dcm_gain: 1.5,
            dcm_error_limit: 0.1,
            com_gain: 0.0,
            zmp_gain: 0.2,
            com_limit: 0.05,
            foot_damping: 100.0,
            foot_time_constant: 1.5,
            swing_time_constant: 0.1,
            foot_rotation_limit: 10f64.to_radians(),
            sole_margin: 0.01,
            attitude_gain: 0.0,
            attitude_time_constant: 10.0,
            attitude_limit: 10f64.to_radians(),
        }
    }
}

impl StabilizerParams {
    fn validate(&self) -> Result<(), WalkError> {
        for (name, value) in [
            ("dcm_gain", self.dcm_gain),
            ("dcm_error_limit", self.dcm_error_limit),
            ("com_gain", self.com_gain),
            ("zmp_gain", self.zmp_gain),
            ("com_limit", self.com_limit),
            ("foot_damping", self.foot_damping),
            ("foot_time_constant", self.foot_time_constant),
            ("swing_time_constant", self.swing_time_constant),
            ("foot_rotation_limit", self.foot_rotation_limit),
            ("sole_margin", self.sole_margin),
            ("attitude_gain", self.attitude_gain),
            ("attitude_time_constant", self.attitude_time_constant),
            ("attitude_limit", self.attitude_limit),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(WalkError::Sensed(format!(
                    "stabiliser parameter {name} = {value}: must be finite and non-negative"
                )));
            }
        }
        for (name, value) in [
            ("foot_damping", self.foot_damping),
            ("foot_time_constant", self.foot_time_constant),
            ("swing_time_constant", self.swing_time_constant),
            ("attitude_time_constant", self.attitude_time_constant),
        ] {
            if value == 0.0 {
                return Err(WalkError::Sensed(format!(
                    "stabiliser parameter {name} must be positive"
                )));
            }
        }
        Ok(())
    }
}

/// What the stabiliser computed at its last tick (world frame).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StabilizerState {
    /// ξ − ξ_ref (before saturation), m.
    pub dcm_error: [f64; 2],
    /// The desired ZMP (world frame of the estimate), m.
    pub zmp_desired: [f64; 2],
    /// The drift of the contact feet from the pattern's (the support frame's shift of the
    /// pattern's feet onto the estimated ones), m.
    pub drift: [f64; 2],
    /// The support frame's turn, rad.
    pub drift_yaw: f64,
    /// The CoM target offset Δc, m.
    pub com_offset: [f64; 2],
    /// Each foot's rotation (about its sole x, y axes), rad.
    pub foot_rotation: [[f64; 2]; 2],
    /// The attitude correction (roll, pitch), rad.
    pub attitude: [f64; 2],
}

/// The stabiliser (module documentation).
pub struct Stabilizer {
    params: StabilizerParams,
    dt: f64,
    omega: f64,
    half: [f64; 2],
    com_offset: Vector2<f64>,
    foot_rotation: [Vector2<f64>; 2],
    attitude: Vector2<f64>,
    /// The support frame (ψ, pivot, shift) of the last tick with a contact.
    frame: (f64, Vector2<f64>, Vector2<f64>),
    state: StabilizerState,
}

fn clamp2(v: Vector2<f64>, limit: f64) -> Vector2<f64> {
    v.map(|x| x.clamp(-limit, limit))
}

impl Stabilizer {
    /// A stabiliser for a robot walking `pattern` (its sample period is the
    /// tick; its CoM height gives ω) on soles of `sole` = [length, width] (m).
    pub fn new(
        params: StabilizerParams,
        pattern: &Pattern,
        sole: [f64; 2],
    ) -> Result<Stabilizer, WalkError> {
        params.validate()?;
        let height = pattern.com.first().map_or(0.0, |c| c[2]);
        if !(height.is_finite() && height > 0.0) {
            return Err(WalkError::Sensed(
                "the stabiliser needs a positive CoM height".into(),
            ));
        }
        Ok(Stabilizer {
            params,
            dt: pattern.sample_period,
            omega: (GRAVITY / height).sqrt(),
            half: [0.5 * sole[0], 0.5 * sole[1]],
            com_offset: Vector2::zeros(),
            foot_rotation: [Vector2::zeros(); 2],
            attitude: Vector2::zeros(),
            frame: (0.0, Vector2::zeros(), Vector2::zeros()),
            state: StabilizerState::default(),
        })
    }

    /// ω = √(g/z_c), 1/s.
    pub fn omega(&self) -> f64 {
        self.omega
    }

    /// The last tick's quantities.
    pub fn state(&self) -> &StabilizerState {
        &self.state
    }

    /// The correction of the targets after `sample` of `pattern`, from `estimate` (the state
    /// the plant reached tracking the references of `sample`).
    pub fn update(&mut self, estimate: &Estimate, pattern: &Pattern, sample: usize) -> Correction {
        let p = self.params;
        let dt = self.dt;
        let k = sample.min(pattern.len() - 1);
        let feet_ref = [&pattern.left_foot[k], &pattern.right_foot[k]];
        let ref_support = pattern.support[k];
        let ref_contact = [ref_support != Support::Right, ref_support != Support::Left];
        // The support frame: the planar transform T (turn ψ, then shift) that carries the
        // pattern's contact feet onto the estimated ones (weighted by the normal forces).
        let forces = estimate.normal_force;
        let (mut shift, mut turn, mut weight) = (Vector2::zeros(), 0.0, 0.0);
        let mut pivot = Vector2::zeros();
        for i in 0..2 {
            if estimate.contacts[i] && ref_contact[i] {
                let w = forces[i].max(1.0);
                pivot += w * Vector2::new(feet_ref[i].position[0], feet_ref[i].position[1]);
                weight += w;
            }
        }
        if weight > 0.0 {
            pivot /= weight;
            for i in 0..2 {
                if estimate.contacts[i] && ref_contact[i] {
                    let w = forces[i].max(1.0) / weight;
                    let here = estimate.feet[i].translation.vector.xy();
                    let x = estimate.feet[i].rotation * Vector3::x();
                    turn += w * crate::pattern::wrap_angle(x.y.atan2(x.x) - feet_ref[i].yaw);
                    shift += w * here;
                }
            }
            // T(x) = R(ψ)(x − pivot) + shift: the pivot (the pattern's weighted feet) lands on
            // the estimated weighted feet.
            self.frame = (turn, pivot, shift);
        }
        let (psi, pivot, shift) = self.frame;
        let rot = nalgebra::Rotation2::new(psi);
        let to_est = |x: Vector2<f64>| rot * (x - pivot) + shift;
        let c = estimate.com.xy();
        let cdot = estimate.com_velocity.xy();
        let c_ref = to_est(Vector2::new(pattern.com[k][0], pattern.com[k][1]));
        let cdot_ref = rot * Vector2::new(pattern.com_velocity[k][0], pattern.com_velocity[k][1]);
        let p_ref = to_est(Vector2::from(pattern.zmp[k]));
        let xi = c + cdot / self.omega;
        let xi_ref = c_ref + cdot_ref / self.omega;
        let dcm_error = xi - xi_ref;
        let p_d = p_ref + p.dcm_gain * clamp2(dcm_error, p.dcm_error_limit);
        let p_m = estimate.zmp.map(|z| Vector2::new(z[0], z[1]));
        let d = shift - pivot;

        // CoM compliance: c_ref + Δc is the command; the position term pulls the measured
        // CoM onto the reference (it takes up the joints' sag), the ZMP term moves the CoM
        // against the ZMP error.
        let mut rate = p.com_gain * (c_ref - c);
        if let Some(p_m) = p_m {
            rate -= p.zmp_gain * (p_d - p_m);
        }
        self.com_offset = clamp2(self.com_offset + dt * rate, p.com_limit);

        // Foot damping.
        let contact: [bool; 2] = std::array::from_fn(|i| estimate.contacts[i]);
        let p_d_world = p_d;
        let centres: [Vector2<f64>; 2] =
            std::array::from_fn(|i| estimate.feet[i].translation.vector.xy());
        let desired: [Vector2<f64>; 2] = if contact[0] && contact[1] {
            let axis = centres[1] - centres[0];
            let len2 = axis.norm_squared().max(1e-9);
            let s = ((p_d_world - centres[0]).dot(&axis) / len2).clamp(0.0, 1.0);
            let rest = p_d_world - (centres[0] + s * axis);
            [centres[0] + rest, centres[1] + rest]
        } else {
            [p_d_world; 2]
        };
        let mut turns = [UnitQuaternion::identity(); 2];
        for i in 0..2 {
            let r = &mut self.foot_rotation[i];
            let foot = &estimate.feet[i];
            if contact[i]
                && let Some(cop) = estimate.cop[i]
            {
                let f = forces[i];
                // Desired and measured centres of pressure in the sole frame.
                let to_local = |w: Vector2<f64>| {
                    let v = foot.rotation.inverse()
                        * (Vector3::new(w.x, w.y, 0.0) - foot.translation.vector);
                    Vector2::new(v.x, v.y)
                };
                let m = to_local(cop.xy());
                let mut want = to_local(desired[i]);
                want.x = want.x.clamp(
                    -(self.half[0] - p.sole_margin),
                    self.half[0] - p.sole_margin,
                );
                want.y = want.y.clamp(
                    -(self.half[1] - p.sole_margin),
                    self.half[1] - p.sole_margin,
                );
                // τ = (r_y f, −r_x f) about the sole centre.
                let torque_error = Vector2::new((m.y - want.y) * f, -(m.x - want.x) * f);
                *r += dt * (torque_error / p.foot_damping - *r / p.foot_time_constant);
            } else {
                *r -= dt * *r / p.swing_time_constant;
            }
            *r = clamp2(*r, p.foot_rotation_limit);
            let yaw = feet_ref[i].yaw;
            let zr = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw);
            let local = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), r.x)
                * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), r.y);
            turns[i] = zr * local * zr.inverse();
        }

        // Body attitude (roll, pitch of the estimated base in its yaw frame).
        let base = estimate.base();
        let yaw = {
            let x = base.rotation * Vector3::x();
            x.y.atan2(x.x)
        };
        let level = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -yaw) * base.rotation;
        let (roll, pitch, _) = level.euler_angles();
        let tilt = Vector2::new(roll, pitch);
        self.attitude = clamp2(
            self.attitude
                + dt * (-p.attitude_gain * tilt - self.attitude / p.attitude_time_constant),
            p.attitude_limit,
        );
        let attitude = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw)
            * UnitQuaternion::from_euler_angles(self.attitude.x, self.attitude.y, 0.0)
            * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -yaw);

        self.state = StabilizerState {
            dcm_error: dcm_error.into(),
            zmp_desired: p_d_world.into(),
            drift: d.into(),
            drift_yaw: psi,
            com_offset: self.com_offset.into(),
            foot_rotation: self.foot_rotation.map(|r| r.into()),
            attitude: self.attitude.into(),
        };
        let back = rot.inverse() * self.com_offset;
        Correction {
            com: Vector3::new(back.x, back.y, 0.0),
            feet: [(Vector3::zeros(), turns[0]), (Vector3::zeros(), turns[1])],
            attitude,
        }
    }
}
