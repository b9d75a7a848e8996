//! The control law: `e = s − s*`, `v = −λ L̂⁺ e`, with a choice of `L̂` (current, desired,
//! mean), of inverse (pseudo-inverse, transpose), of gain (constant, adaptive) and the
//! continuity term at a task switch — the options of ViSP's `vpServo`, checked against it.

mod control;
mod interaction;
mod options;
mod pinv;

pub use control::Law;
pub use interaction::form;
pub use options::{Gain, GainArgument, InteractionChoice, Inversion, LawOptions};
pub use pinv::{SINGULAR_THRESHOLD, pinv_apply};
