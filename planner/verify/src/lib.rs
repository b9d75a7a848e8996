//! # vigil-planner-verify — the test oracles of `vigil-planner` (dev only, not published)
//!
//! What the planner's tests and benchmarks compare it with. Nothing here is what users plan
//! with, and nothing here imports the planner's algorithms: the oracles use the planner's
//! plain data types (poses, segments, scenes) at most, and re-derive everything else.
//!
//! Modules:
//! - [`oracle`]: brute-force optimisers for the free-space synthesis, in the unit frame
//!   (std only; `docs/oracle.md`).
//! - [`check`]: a checker of sampled single-landmark paths (`docs/oracle.md`, "Checker").
//!
//! Frames and units: world frame, z up, metres and radians; headings counter-clockwise from
//! the world x axis.

pub mod check;
pub mod lattice;
pub mod oracle;
pub mod plan_check;
pub mod random_scene;
