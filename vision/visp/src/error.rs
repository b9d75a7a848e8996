//! The crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong in vigil-visp. ViSP's C++ exceptions arrive here as
/// [`Error::Visp`] (or a file-specific variant) carrying ViSP's own message.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be opened or read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// ViSP rejected a tracker settings file (`vpMbGenericTracker::loadConfigFile`).
    #[error("tracker settings {path}: ViSP could not load it: {reason}")]
    Settings {
        /// The settings file.
        path: PathBuf,
        /// ViSP's message.
        reason: String,
    },
    /// ViSP rejected a CAD model file (`vpMbGenericTracker::loadModel`).
    #[error("CAD model {path}: ViSP could not load it: {reason}")]
    Model {
        /// The model file.
        path: PathBuf,
        /// ViSP's message.
        reason: String,
    },
    /// A pose file is not six numbers `tx ty tz θux θuy θuz`.
    #[error("pose file {path}: {reason}")]
    PoseFile {
        /// The pose file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// An argument is out of its domain (image size, stride, point count, …).
    #[error("invalid {input}: {reason}")]
    InvalidInput {
        /// Which argument.
        input: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// An error of vigil-vision (e.g. ViSP returned a matrix that is not a rigid transform).
    #[error(transparent)]
    Vision(#[from] vigil_vision::VisionError),
    /// A ViSP call threw.
    #[error("ViSP {operation} failed: {reason}")]
    Visp {
        /// The operation, e.g. `vpMbGenericTracker::initFromPose`.
        operation: &'static str,
        /// ViSP's message.
        reason: String,
    },
}

/// `Result` with this crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// Wraps a C++ exception thrown by `operation`.
    pub(crate) fn visp(operation: &'static str) -> impl FnOnce(cxx::Exception) -> Error {
        move |e| Error::Visp {
            operation,
            reason: e.what().to_owned(),
        }
    }
}
