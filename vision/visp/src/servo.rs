//! One step of ViSP's image-based visual servoing on point features (`vpServo`), as an oracle
//! for vigil-servo.

use crate::error::{Error, Result};
use crate::ffi::bridge;

/// A point feature in the camera frame: normalised coordinates (x, y) = (X/Z, Y/Z) and depth
/// `z` = Z in metres (used by the interaction matrix).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServoPoint {
    /// X/Z.
    pub x: f64,
    /// Y/Z.
    pub y: f64,
    /// Depth, metres (> 0).
    pub z: f64,
}

/// How `vpServo` forms the interaction matrix L.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InteractionMatrix {
    /// L at the current features, L(s).
    Current,
    /// L at the desired features, L(s*).
    Desired,
    /// (L(s) + L(s*)) / 2.
    Mean,
}

/// One step of the control law.
#[derive(Clone, Debug, PartialEq)]
pub struct ServoStep {
    /// Camera velocity v = −λ L⁺ e: (vx, vy, vz) in m/s and (ωx, ωy, ωz) in rad/s, camera frame.
    pub velocity: [f64; 6],
    /// The error e = s − s*, (x, y) per point.
    pub error: Vec<f64>,
    /// The interaction matrix used, row-major, 2n × 6.
    pub interaction: Vec<f64>,
}

/// `vpServo` (eye-in-hand, camera-frame velocity, pseudo-inverse) on point features: the
/// velocity that drives `current` to `desired` with gain `gain` (1/s).
pub fn servo_control_law(
    current: &[ServoPoint],
    desired: &[ServoPoint],
    interaction: InteractionMatrix,
    gain: f64,
) -> Result<ServoStep> {
    let invalid = |input, reason: String| Err(Error::InvalidInput { input, reason });
    if current.is_empty() || current.len() != desired.len() {
        return invalid(
            "points",
            format!(
                "need as many current as desired points, at least one (got {} and {})",
                current.len(),
                desired.len()
            ),
        );
    }
    if current
        .iter()
        .chain(desired)
        .any(|p| !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite() && p.z > 0.0))
    {
        return invalid(
            "points",
            "a point has a non-finite coordinate or a depth ≤ 0".into(),
        );
    }
    if !(gain.is_finite() && gain > 0.0) {
        return invalid("gain", format!("{gain} is not a finite positive number"));
    }
    let to_ffi = |points: &[ServoPoint]| -> Vec<bridge::PointFeature> {
        points
            .iter()
            .map(|p| bridge::PointFeature {
                x: p.x,
                y: p.y,
                z: p.z,
            })
            .collect()
    };
    let code = match interaction {
        InteractionMatrix::Current => 0,
        InteractionMatrix::Desired => 1,
        InteractionMatrix::Mean => 2,
    };
    let out = bridge::servo_control_law(&to_ffi(current), &to_ffi(desired), code, gain)
        .map_err(Error::visp("vpServo::computeControlLaw"))?;
    Ok(ServoStep {
        velocity: out.velocity,
        error: out.error,
        interaction: out.interaction,
    })
}

/// How `vpServo` inverts the interaction matrix.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Inversion {
    /// `vpServo::PSEUDO_INVERSE` (singular values below 1e-6 σ_max dropped).
    PseudoInverse,
    /// `vpServo::TRANSPOSE`.
    Transpose,
}

/// `vpServo`'s gain: constant, or `vpAdaptiveGain(λ0, λ∞, λ′0)` (evaluated by vpServo at the
/// infinity norm of `L⁺e`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ServoGain {
    /// `setLambda(λ)`.
    Constant(f64),
    /// `setLambda(λ0, λ∞, λ′0)`.
    Adaptive {
        /// λ0.
        at_zero: f64,
        /// λ∞.
        at_infinity: f64,
        /// λ′0.
        slope_at_zero: f64,
    },
}

/// The continuity term of `vpServo::computeControlLaw(t)`: the task is first computed at
/// `initial` with t = 0 (which stores `L⁺e(0)`), then at the current features at `t`.
#[derive(Clone, Debug, PartialEq)]
pub struct Continuity {
    /// The features at the switch.
    pub initial: Vec<ServoPoint>,
    /// Seconds since the switch.
    pub t: f64,
    /// μ (1/s), `setMu`.
    pub mu: f64,
}

/// One `vpServo` step (eye-in-hand, camera-frame velocity) with every option: interaction
/// matrix type, inversion, gain and, optionally, the continuity term.
pub fn servo_step(
    current: &[ServoPoint],
    desired: &[ServoPoint],
    interaction: InteractionMatrix,
    inversion: Inversion,
    gain: ServoGain,
    continuity: Option<&Continuity>,
) -> Result<ServoStep> {
    let invalid = |input, reason: String| Err(Error::InvalidInput { input, reason });
    let initial = continuity.map(|c| c.initial.as_slice()).unwrap_or(&[]);
    if current.is_empty() || current.len() != desired.len() {
        return invalid(
            "points",
            format!(
                "need as many current as desired points, at least one (got {} and {})",
                current.len(),
                desired.len()
            ),
        );
    }
    if continuity.is_some() && initial.len() != current.len() {
        return invalid(
            "continuity.initial",
            format!(
                "need as many initial as current points (got {} and {})",
                initial.len(),
                current.len()
            ),
        );
    }
    if current
        .iter()
        .chain(desired)
        .chain(initial)
        .any(|p| !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite() && p.z > 0.0))
    {
        return invalid(
            "points",
            "a point has a non-finite coordinate or a depth ≤ 0".into(),
        );
    }
    let positive = |g: f64| g.is_finite() && g > 0.0;
    let (constant, adaptive, a0, ainf, slope) = match gain {
        ServoGain::Constant(g) if positive(g) => (g, false, 0.0, 0.0, 0.0),
        ServoGain::Adaptive {
            at_zero,
            at_infinity,
            slope_at_zero,
        } if positive(at_zero) && positive(at_infinity) && slope_at_zero.is_finite() => {
            (0.0, true, at_zero, at_infinity, slope_at_zero)
        }
        g => return invalid("gain", format!("{g:?} is not finite and positive")),
    };
    let to_ffi = |points: &[ServoPoint]| -> Vec<bridge::PointFeature> {
        points
            .iter()
            .map(|p| bridge::PointFeature {
                x: p.x,
                y: p.y,
                z: p.z,
            })
            .collect()
    };
    let options = bridge::ServoOptions {
        interaction: match interaction {
            InteractionMatrix::Current => 0,
            InteractionMatrix::Desired => 1,
            InteractionMatrix::Mean => 2,
        },
        inversion: match inversion {
            Inversion::PseudoInverse => 0,
            Inversion::Transpose => 1,
        },
        gain: constant,
        adaptive,
        gain_at_zero: a0,
        gain_at_infinity: ainf,
        slope_at_zero: slope,
        continuity: continuity.is_some(),
        t: continuity.map_or(0.0, |c| c.t),
        mu: continuity.map_or(4.0, |c| c.mu),
    };
    let out = bridge::servo_step(
        &to_ffi(initial),
        &to_ffi(current),
        &to_ffi(desired),
        &options,
    )
    .map_err(Error::visp("vpServo::computeControlLaw"))?;
    Ok(ServoStep {
        velocity: out.velocity,
        error: out.error,
        interaction: out.interaction,
    })
}
