//! The robot model's error type: every message names the input (file, field, frame name) and
//! the reason.

use thiserror::Error;

/// What can go wrong while loading a robot model or calling kinematics on it.
#[derive(Debug, Error)]
pub enum ModelError {
    /// The model file could not be read.
    #[error("{path}: cannot read robot model: {source}")]
    Io {
        /// The file, as given.
        path: String,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// The text is not JSON of the expected shape (a missing or mistyped field).
    #[error("{origin}: not a robot model JSON: {source}")]
    Json {
        /// The file (or `<string>`) the text came from.
        origin: String,
        /// serde's reason, with line and column.
        source: serde_json::Error,
    },
    /// A field has a value the model cannot use.
    #[error("{origin}: {field}: {reason}")]
    Invalid {
        /// The file (or `<string>`) the model came from.
        origin: String,
        /// The offending field, as a JSON path (`joints[3].qposadr`).
        field: String,
        /// Why it is rejected.
        reason: String,
    },
    /// No body, joint, site or camera has this name.
    #[error("robot model has no {kind} named {name:?}")]
    UnknownName {
        /// `body`, `joint`, `site` or `camera`.
        kind: &'static str,
        /// The name asked for.
        name: String,
    },
    /// A frame index is out of range.
    #[error("{kind} index {index} out of range: the model has {count}")]
    UnknownIndex {
        /// `body`, `site` or `camera`.
        kind: &'static str,
        /// The index asked for.
        index: usize,
        /// How many the model has.
        count: usize,
    },
    /// A vector or matrix argument has the wrong size.
    #[error("{what}: expected {expected}, got {got}")]
    Dimension {
        /// The argument (`q`, `jacobian columns`).
        what: &'static str,
        /// The size the model needs.
        expected: usize,
        /// The size given.
        got: usize,
    },
}
