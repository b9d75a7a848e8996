//! # vigil-visp — the bridge to ViSP
//!
//! A `cxx` bridge to Debian's ViSP 3.5: `vpMbGenericTracker` for CAD-modelled landmarks, and
//! `vpDetectorAprilTag` and `vpServo` as cross-checks in tests. GPL-2.0-or-later like ViSP;
//! the other vigil crates build without it.
//!
//! In vigil's pipeline this crate sits beside `vigil-vision`: it turns camera frames into the
//! pose `ᶜMₒ` of a CAD-modelled landmark (object frame → camera optical frame, metres), with a
//! "lost" verdict, for the servo task.
//!
//! ```no_run
//! use std::path::Path;
//! use vigil_visp::{Features, GrayImage, MbtTracker};
//!
//! let data = Path::new("/usr/share/visp-images-data/ViSP-images/mbt");
//! let mut tracker =
//!     MbtTracker::new(&data.join("cube.xml"), &data.join("cube.cao"), Features::Edges)?;
//! let (width, height) = (640, 480);
//! let pixels = vec![0u8; width * height]; // a frame from the camera
//! let image = GrayImage::packed(&pixels, width as u32, height as u32)?;
//! tracker.init_from_pose_file(&image, &data.join("cube.0.pos"))?;
//! let result = tracker.track(&image)?;
//! println!("cMo = {:?}, error {:.1}°, lost: {}", result.c_m_o, result.projection_error, result.lost);
//! # Ok::<(), vigil_visp::Error>(())
//! ```

mod apriltag;
mod error;
mod ffi;
mod image;
mod pose;
mod servo;
mod tracker;

pub use apriltag::{AprilTagFamily, TagDetection, detect_apriltags_visp};
pub use error::{Error, Result};
pub use image::GrayImage;
pub use pose::{Transform, read_pose_file, transform_from_pose_vector};
pub use servo::{InteractionMatrix, ServoPoint, ServoStep, servo_control_law};
pub use tracker::{
    DEFAULT_LOST_THRESHOLD_DEG, Features, Intrinsics, MbtTracker, PointCorrespondence, TrackResult,
};
