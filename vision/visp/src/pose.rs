//! Rigid transforms and ViSP pose files.

use std::path::Path;

use crate::error::{Error, Result};
use crate::ffi::bridge;

/// A homogeneous transform `ᵃMᵦ`, row-major (`m[row][col]`), translation in metres: it maps
/// points from frame b to frame a. [`crate::MbtTracker`] returns `ᶜMₒ`, object frame (the CAD
/// model's) to camera frame (ViSP/OpenCV optical: x right, y down, z forward).
pub type Transform = [[f64; 4]; 4];

/// The transform of ViSP's pose vector `(tx, ty, tz, θux, θuy, θuz)`: translation in metres and
/// rotation as a θu axis-angle vector in radians (converted by `vpHomogeneousMatrix(vpPoseVector)`).
pub fn transform_from_pose_vector(pose: [f64; 6]) -> Transform {
    rows(bridge::matrix_from_pose_vector(&pose))
}

/// Reads a ViSP pose file such as `mbt/cube.0.pos`: six whitespace-separated numbers
/// `tx ty tz θux θuy θuz` (metres, radians; the format `vpMbTracker::initFromPose` reads), giving
/// `ᶜMₒ`.
pub fn read_pose_file(path: &Path) -> Result<Transform> {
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
    Ok(transform_from_pose_vector(pose))
}

pub(crate) fn rows(m: bridge::Matrix4) -> Transform {
    std::array::from_fn(|r| std::array::from_fn(|c| m.m[4 * r + c]))
}

pub(crate) fn flat(t: &Transform) -> bridge::Matrix4 {
    bridge::Matrix4 {
        m: std::array::from_fn(|k| t[k / 4][k % 4]),
    }
}
