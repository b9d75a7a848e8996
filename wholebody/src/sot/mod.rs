//! The strict-priority stack of tasks (paper eq. 5–7): levels of [`Task`]s solved by successive
//! null-space projection, each with a singularity-robust (damped) inverse.
//!
//! For levels `i = 1…L` with stacked Jacobian `Jᵢ`, error `eᵢ`, gain `λᵢ` and damping `kᵢ`:
//!
//! ```text
//! q̇₀ = 0,  P₀ = I
//! J̃ᵢ = Jᵢ Pᵢ₋₁
//! q̇ᵢ = q̇ᵢ₋₁ + J̃ᵢᵀ (J̃ᵢ J̃ᵢᵀ + kᵢ² I)⁻¹ (−λᵢ eᵢ − Jᵢ q̇ᵢ₋₁)
//! Pᵢ = Pᵢ₋₁ − J̃ᵢ⁺ J̃ᵢ
//! ```
//!
//! The projector uses the exact (rank-truncated) pseudo-inverse, so that a lower level never
//! changes the velocity of a higher one (`J₁ q̇` is the same with and without level 2), while the
//! velocity itself uses the damped inverse (bounded near singularities); singular values below
//! a relative 1e-6 count as zero. Both come from one factorisation of the small m×m Gram matrix
//! `J̃ᵢJ̃ᵢᵀ` per level, chosen by [`SolveMode`]: by default a pivoted Cholesky whose rank
//! decision is certified to be the eigendecomposition's (falling back to it otherwise), with
//! `J̃ᵢ⁺J̃ᵢ = UUᵀ` for an orthonormal basis U of the pivot rows; or, as the reference, faer's
//! self-adjoint EVD `J̃ᵢJ̃ᵢᵀ = V Σ² Vᵀ`, i.e. the SVD `J̃ᵢᵀ = U Σ Vᵀ`, with
//! `J̃ᵢᵀ(J̃ᵢJ̃ᵢᵀ + k²I)⁻¹ = U diag(σ/(σ² + k²)) Vᵀ`. A damped last level needs no projector
//! and is solved by one Cholesky factorisation of `J̃J̃ᵀ + k²I`. The default path also uses
//! the levels' structure: a full-rank level is factored once, unpivoted, as `G + k²I`; the
//! rows of a posture or joint-limit task ([`Task::selection`]) are read off the projector; a
//! damped posture as last level is solved through the closed-form inverse of `P + k²I`; P is
//! kept as `I − UUᵀ` with the levels' bases, never formed (`docs/sot.md`, "Structure the fast
//! path exploits"). Each level's update is
//! multiplied by `Pᵢ₋₁` once more, so that rounding in near-null directions cannot leak into
//! higher levels. [`Stack::solve`] does not allocate: every buffer is sized when the stack is
//! built. `docs/sot.md` has the derivations and the measured accuracy.
//!
//! Visual tasks use [`GazeTask`]: the caller (the servo crate) sets the interaction matrix
//! `L_s` and the feature error each step, the task's Jacobian is `L_s · J_c`, where `J_c` is
//! the camera velocity screw in its optical frame from
//! [`camera_jacobian`](crate::kinematics::camera_jacobian).

mod camera_space;
mod dense;
mod error;
mod factor;
mod gaze;
mod projector;
mod stack;
mod task;
mod tasks;
#[cfg(test)]
mod tests;

pub use error::SotError;
pub use gaze::GazeTask;
pub use stack::{Level, SolveMode, Stack};
pub use task::Task;
pub use tasks::{ComTask, FramePoseTask, JointLimitTask, PoseComponents, PostureTask};
