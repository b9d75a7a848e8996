//! The stack of tasks' error type.

use crate::model::ModelError;
use thiserror::Error;

/// What can go wrong while building or solving a stack of tasks.
#[derive(Debug, Error)]
pub enum SotError {
    /// A task's kinematics call failed (unknown frame, wrong sizes).
    #[error("task {task:?}: {source}")]
    Model {
        /// The task's name.
        task: String,
        /// The kinematics error.
        source: ModelError,
    },
    /// A level was built without tasks, or with a negative or non-finite gain or damping.
    #[error("level {level}: {reason}")]
    Level {
        /// Index of the level (0 = highest priority).
        level: usize,
        /// Why it is rejected.
        reason: String,
    },
    /// The eigendecomposition of a level's `J̃J̃ᵀ` did not converge.
    #[error("level {level}: eigendecomposition of J·Jᵀ did not converge")]
    Decomposition {
        /// Index of the level.
        level: usize,
    },
    /// A task's features (set by the caller each step, or computed by the task from its
    /// inputs) have the wrong shape or a non-finite entry, or cannot be formed (an image point
    /// behind the camera).
    #[error("task {task:?}: {field}: {reason}")]
    Features {
        /// The task's name.
        task: String,
        /// The rejected input (`interaction`, `error`, `dim`, `points`).
        field: &'static str,
        /// Why it is rejected.
        reason: String,
    },
    /// The velocity vector has the wrong length.
    #[error("qdot: expected {expected} entries (nv), got {got}")]
    Dimension {
        /// `nv` of the model.
        expected: usize,
        /// Length given.
        got: usize,
    },
}
