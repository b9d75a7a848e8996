//! ViSP pose files and the conversion of ViSP's homogeneous matrices to vigil's pose type,
//! [`nalgebra::Isometry3<f64>`] (`ᵃMᵦ` maps points from frame b to frame a, metres).

use std::path::Path;

use nalgebra::Isometry3;

use crate::error::{Error, Result};
use crate::ffi::bridge;

/// The pose of ViSP's pose vector `(tx, ty, tz, θux, θuy, θuz)`: translation in metres and
/// rotation as a θu axis-angle vector in radians (converted by `vpHomogeneousMatrix(vpPoseVector)`).
pub fn transform_from_pose_vector(pose: [f64; 6]) -> Result<Isometry3<f64>> {
    from_ffi(bridge::matrix_from_pose_vector(&pose))
}

/// Reads a ViSP pose file such as `mbt/cube.0.pos`: six whitespace-separated numbers
/// `tx ty tz θux θuy θuz` (metres, radians; the format `vpMbTracker::initFromPose` reads), giving
/// `ᶜMₒ`.
pub fn read_pose_file(path: &Path) -> Result<Isometry3<f64>> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_owned(),
        source,
    })?;
    let bad = |reason: String| Error::PoseFile {
        path: path.to_owned(),
        reason,
    };
    let values = text
        .split_whitespace()
        .enumerate()
        .map(|(k, word)| {
            word.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(format!("value {} is {word:?}, not a finite number", k + 1)))
        })
        .collect::<Result<Vec<f64>>>()?;
    let pose: [f64; 6] = values.as_slice().try_into().map_err(|_| {
        bad(format!(
            "expected 6 numbers (tx ty tz θux θuy θuz), found {}",
            values.len()
        ))
    })?;
    transform_from_pose_vector(pose)
}

/// A pose from ViSP's row-major matrix (checked: ViSP hands back NaN after a failed pose).
pub(crate) fn from_ffi(m: bridge::Matrix4) -> Result<Isometry3<f64>> {
    let rows = std::array::from_fn(|r| std::array::from_fn(|c| m.m[4 * r + c]));
    Ok(vigil_vision::isometry_from_rows(&rows)?)
}

pub(crate) fn to_ffi(pose: &Isometry3<f64>) -> bridge::Matrix4 {
    let rows = vigil_vision::rows_from_isometry(pose);
    bridge::Matrix4 {
        m: std::array::from_fn(|k| rows[k / 4][k % 4]),
    }
}
