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
//! velocity itself uses the damped inverse (bounded near singularities). Both come from one
//! eigendecomposition `J̃ᵢJ̃ᵢᵀ = V Σ² Vᵀ` (faer's self-adjoint EVD of the small m×m Gram matrix)
//! per level, i.e. the SVD `J̃ᵢᵀ = U Σ Vᵀ` with `U = J̃ᵢᵀ V Σ⁻¹`:
//! `J̃ᵢᵀ(J̃ᵢJ̃ᵢᵀ + k²I)⁻¹ = U diag(σ/(σ² + k²)) Vᵀ` and `J̃ᵢ⁺J̃ᵢ = U_r U_rᵀ` over the singular
//! values above a relative 1e-6. Each level's update is multiplied by `Pᵢ₋₁` once more, so that
//! rounding in near-null directions cannot leak into higher levels. [`Stack::solve`] does
//! not allocate: every buffer is sized when the stack is built.
//!
//! Visual tasks use [`GazeTask`]: the caller (the servo crate) sets the interaction matrix
//! `L_s` and the feature error each step, the task's Jacobian is `L_s · J_c`, where `J_c` is
//! the camera velocity screw in its optical frame from
//! [`camera_jacobian`](crate::kinematics::camera_jacobian).

mod error;
mod factor;
mod gaze;
mod stack;
mod task;
mod tasks;
#[cfg(test)]
mod tests;

pub use error::SotError;
pub use gaze::GazeTask;
pub use stack::{Level, SolveMode, Stack};
pub use task::Task;
pub use tasks::{ComTask, FramePoseTask, JointLimitTask, PostureTask};
