//! Errors of camera files and camera models.

use std::path::PathBuf;

/// Why a camera could not be built or loaded. Messages name the file, the field and the reason.
#[derive(Debug, thiserror::Error)]
pub enum CameraError {
    /// The file could not be read.
    #[error("camera file {}: cannot read: {source}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The file is not well-formed XML or YAML.
    #[error("camera file {}: {reason}", path.display())]
    Syntax { path: PathBuf, reason: String },
    /// A field is missing, not a number, or out of range.
    #[error("camera file {}: {field}: {reason}", path.display())]
    Field {
        path: PathBuf,
        field: String,
        reason: String,
    },
    /// Parameters given in code are invalid.
    #[error("camera parameter {field}: {reason}")]
    Parameter { field: &'static str, reason: String },
    /// A point cannot be projected (behind the camera or at its centre).
    #[error("cannot project a point with z = {z} (it must lie in front of the camera)")]
    BehindCamera { z: f64 },
}
