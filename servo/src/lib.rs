//! # vigil-servo — the gaze of vigil's pipeline
//!
//! Image-based visual servoing: point features from a landmark's corners, their interaction
//! matrices, a centering task and joint-limit avoidance, all projected into the null space of
//! locomotion in `vigil-wholebody`'s stack of tasks.
//!
//! Status: nothing is implemented yet; this crate only fixes its place in the workspace.
