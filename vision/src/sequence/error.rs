//! Errors of image sequences.

use std::path::PathBuf;

use crate::VisionError;
use crate::camera::CameraError;

/// Why a sequence could not be opened or a frame read. Messages name the file and the reason.
#[derive(Debug, thiserror::Error)]
pub enum SequenceError {
    /// The folder, pattern or glob matched no image file.
    #[error("image sequence {source_spec:?}: no image files found")]
    Empty { source_spec: String },
    /// The folder does not exist or cannot be listed.
    #[error("image sequence {}: cannot list: {source}", path.display())]
    List {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A `%d` pattern or glob is malformed.
    #[error("image sequence {spec:?}: {reason}")]
    Pattern { spec: String, reason: String },
    /// A metadata file could not be read.
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The timestamps file is malformed (line 0: the file as a whole).
    #[error("{}:{line}: {reason}", path.display())]
    Timestamps {
        path: PathBuf,
        line: usize,
        reason: String,
    },
    /// A ground-truth pose file is malformed.
    #[error("pose file {}: {reason}", path.display())]
    Pose { path: PathBuf, reason: String },
    /// The camera file is invalid.
    #[error(transparent)]
    Camera(#[from] CameraError),
    /// A frame could not be decoded.
    #[error(transparent)]
    Image(#[from] VisionError),
    /// A frame index past the end.
    #[error("frame {index} requested from a sequence of {len} frames")]
    NoSuchFrame { index: usize, len: usize },
}
