//! # vigil-visp — the bridge to ViSP
//!
//! A `cxx` bridge to Debian's ViSP 3.5: `vpMbGenericTracker` for CAD-modelled landmarks, and
//! `vpDetectorAprilTag` and `vpServo` as cross-checks in tests. GPL-2.0-or-later like ViSP;
//! the other vigil crates build without it.
//!
//! In vigil's pipeline this crate sits beside `vigil-vision`: it turns camera frames into the
//! pose `ᶜMₒ` of a CAD-modelled landmark (object frame → camera optical frame, metres), with a
//! "lost" verdict, for the servo task. It shares vigil-vision's types: images are
//! [`vigil_vision::GrayView`]s, AprilTag families [`vigil_vision::apriltag::Family`], poses
//! [`nalgebra::Isometry3<f64>`], corners in vigil's pixel-centre convention.
//!
//! ```
//! use std::path::Path;
//! use vigil_vision::GrayImage;
//! use vigil_visp::{Features, MbtTracker};
//!
//! let data = Path::new("/usr/share/visp-images-data/ViSP-images/mbt");
//! let mut tracker =
//!     MbtTracker::new(&data.join("cube.xml"), &data.join("cube.cao"), Features::EdgesAndKlt)?;
//! // The first frame of Debian's cube sequence.
//! let image = GrayImage::load(data.join("cube/image0000.pgm"))?;
//! tracker.init_from_pose_file(image.view(), &data.join("cube.0.pos"))?;
//! let result = tracker.track(image.view())?;
//! assert!(!result.lost);
//! println!("cMo = {}, error {:.1}°", result.c_m_o, result.projection_error);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

mod apriltag;
mod error;
mod ffi;
mod image;
mod pose;
mod servo;
mod tracker;

pub use apriltag::{TagDetection, VISP_FAMILIES, detect_apriltags_visp};
pub use error::{Error, Result};
pub use pose::{read_pose_file, transform_from_pose_vector};
pub use servo::{
    Continuity, InteractionMatrix, Inversion, ServoGain, ServoPoint, ServoStep, servo_control_law,
    servo_step,
};
pub use tracker::{
    DEFAULT_LOST_THRESHOLD_DEG, Features, Intrinsics, MbtTracker, PointCorrespondence, TrackResult,
    klt_available, model_lines,
};
