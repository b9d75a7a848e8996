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
