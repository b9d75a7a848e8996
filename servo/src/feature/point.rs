//! [`ImagePoint`]: a point feature in normalised image coordinates with its depth, and its
//! 2×6 interaction matrix.

use crate::ServoError;
use nalgebra::Point3;

/// A point feature in a camera's optical frame (x right, y down, z forward): normalised
/// coordinates `x = X/Z`, `y = Y/Z` (dimensionless) and the depth `z = Z` (metres, > 0) that its
/// interaction matrix uses. `z` need not be the point's true depth: [`DepthChoice`] says which
/// one is used.
///
/// [`DepthChoice`]: super::DepthChoice
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImagePoint {
    /// X/Z.
    pub x: f64,
    /// Y/Z.
    pub y: f64,
    /// Depth Z, metres.
    pub z: f64,
}

impl ImagePoint {
    /// The feature of a point given in the optical frame (metres). Rejects a point that is not
    /// finite or not in front of the camera, naming `feature` and the field.
    pub fn from_camera_point(
        p: &Point3<f64>,
        feature: impl Fn() -> String,
    ) -> Result<Self, ServoError> {
        if let Some((field, v)) = [("X", p.x), ("Y", p.y), ("Z", p.z)]
            .into_iter()
            .find(|(_, v)| !v.is_finite())
        {
            return Err(ServoError::Feature {
                feature: feature(),
                field,
                reason: format!("{v} is not finite (optical frame, m)"),
            });
        }
        if p.z <= 0.0 {
            return Err(ServoError::Feature {
                feature: feature(),
                field: "Z",
                reason: format!("the point is behind the camera: Z = {} m ≤ 0", p.z),
            });
        }
        Ok(ImagePoint {
            x: p.x / p.z,
            y: p.y / p.z,
            z: p.z,
        })
    }

    /// Checks that `x`, `y` are finite and `z` finite and > 0, naming `feature` and the field.
    pub fn check(&self, feature: impl Fn() -> String) -> Result<(), ServoError> {
        for (field, v) in [("x", self.x), ("y", self.y), ("z", self.z)] {
            if !v.is_finite() {
                return Err(ServoError::Feature {
                    feature: feature(),
                    field,
                    reason: format!("{v} is not finite"),
                });
            }
        }
        if self.z <= 0.0 {
            return Err(ServoError::Feature {
                feature: feature(),
                field: "z",
                reason: format!("depth {} m ≤ 0 (behind the camera)", self.z),
            });
        }
        Ok(())
    }

    /// The interaction matrix of the point: `ṡ = L (v, ω)` for the camera velocity screw in the
    /// optical frame (v m/s then ω rad/s, ViSP's column order), rows `ẋ`, `ẏ`:
    ///
    /// ```text
    /// [ −1/Z    0   x/Z   xy      −(1+x²)   y ]
    /// [   0   −1/Z  y/Z   1+y²    −xy      −x ]
    /// ```
    pub fn interaction(&self) -> [[f64; 6]; 2] {
        let (x, y, iz) = (self.x, self.y, 1.0 / self.z);
        [
            [-iz, 0.0, x * iz, x * y, -(1.0 + x * x), y],
            [0.0, -iz, y * iz, 1.0 + y * y, -x * y, -x],
        ]
    }
}
