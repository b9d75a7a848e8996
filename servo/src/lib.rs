//! # vigil-servo — the gaze of vigil's pipeline
//!
//! Image-based visual servoing: point features from a landmark's points (a tag's corners, chosen
//! points of a CAD model) at its tracked pose, their interaction matrices, the control law
//! `v = −λ L̂⁺ (s − s*)` with ViSP's options, and the feeds of the visual and centering tasks of
//! `vigil-wholebody`'s stack of tasks, below locomotion. `docs/servo.md` has the formulas,
//! frames and what was verified. [`localize`] estimates the robot's planar drift from the
//! reference model from the landmark it looks at (dynamic mode, `docs/dynamics.md`).
//!
//! Frames and units: the camera's optical frame (x right, y down, z forward), metres, radians,
//! seconds; normalised image coordinates `(X/Z, Y/Z)`; poses as `nalgebra::Isometry3<f64>`
//! (`cMo`: landmark frame → optical frame).

#![warn(missing_docs)]

pub mod controller;
mod error;
pub mod feature;
pub mod gaze;
pub mod law;
pub mod localize;

/// The landmark prediction (`vigil_vision::track`'s, the one of the tree).
pub mod predict {
    pub use vigil_vision::track::{LandmarkPrediction, PoseSource};
}

pub use error::ServoError;
