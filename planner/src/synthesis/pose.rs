//! The query types: poses, the field of view and the synthesis query.

use super::SynthesisError;
use std::f64::consts::FRAC_PI_2;

/// World-frame pose of the reduced robot: position in metres, heading in radians
/// counter-clockwise from the world x axis (vigil-geom's planar pose).
pub use vigil_geom::Pose2 as Pose;

/// Bearing limits of the landmark in the robot frame, radians, counter-clockwise from the
/// heading (`docs/synthesis.md` §1: φ = wrap(ψ + π − θ) with the landmark at the origin):
/// `min ≤ φ ≤ max` with −π/2 < min < 0 < max < π/2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fov {
    /// Lower bound φ−, radians (negative: landmark on the robot's right).
    pub min: f64,
    /// Upper bound φ+, radians (positive: landmark on the robot's left).
    pub max: f64,
}

impl Fov {
    /// The symmetric field of view |φ| ≤ `half_angle` (radians, in (0, π/2)).
    ///
    /// The value is not checked here; [`crate::synthesis::shortest`] rejects an invalid one.
    pub fn symmetric(half_angle: f64) -> Fov {
        Fov {
            min: -half_angle,
            max: half_angle,
        }
    }

    /// The field of view `min ≤ φ ≤ max` (radians), checked: −π/2 < min < 0 < max < π/2.
    pub fn new(min: f64, max: f64) -> Result<Fov, SynthesisError> {
        let fov = Fov { min, max };
        fov.validate()?;
        Ok(fov)
    }

    /// Checks −π/2 < min < 0 < max < π/2 (and finiteness).
    pub(crate) fn validate(&self) -> Result<(), SynthesisError> {
        for (field, value) in [("fov.min", self.min), ("fov.max", self.max)] {
            if !value.is_finite() {
                return Err(SynthesisError::NotFinite { field, value });
            }
        }
        let ok = -FRAC_PI_2 < self.min && self.min < 0.0 && 0.0 < self.max && self.max < FRAC_PI_2;
        if ok {
            Ok(())
        } else {
            Err(SynthesisError::InvalidFov {
                min_deg: self.min.to_degrees(),
                max_deg: self.max.to_degrees(),
            })
        }
    }

    /// The bearing bound of a spiral of the given sign: `max` for S+, `min` for S−.
    pub fn bound(&self, sign: super::Sign) -> f64 {
        match sign {
            super::Sign::Plus => self.max,
            super::Sign::Minus => self.min,
        }
    }
}

/// One synthesis query, world frame (metres, radians).
#[derive(Clone, Copy, Debug)]
pub struct Query {
    /// Start pose; its heading must keep the landmark in the field of view.
    pub start: Pose,
    /// Goal pose; its heading must keep the landmark in the field of view.
    pub goal: Pose,
    /// Landmark position (x, y), metres.
    pub landmark: [f64; 2],
    /// Bearing limits of the landmark in the robot frame.
    pub fov: Fov,
    /// Backward penalty Q ≥ 1: a backward metre costs Q (paper eq. 4).
    pub q: f64,
    /// Sensor minimum range, metres; `None` means 1 % of the smaller of the start's and the
    /// goal's distances to the landmark.
    pub r_min: Option<f64>,
    /// Sensor maximum range, metres; `None` means unlimited.
    pub r_max: Option<f64>,
}

impl Query {
    /// A query with the default range limits (`r_min` = 1 % of the smaller start/goal
    /// distance, no `r_max`).
    pub fn new(start: Pose, goal: Pose, landmark: [f64; 2], fov: Fov, q: f64) -> Query {
        Query {
            start,
            goal,
            landmark,
            fov,
            q,
            r_min: None,
            r_max: None,
        }
    }
}
