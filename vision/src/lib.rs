//! # vigil-vision — what the camera sees
//!
//! Camera models, AprilTag detection over Debian's libapriltag, per-landmark tracking state and
//! readers for recorded image sequences. Its observations (corners, pose, id) feed `vigil-servo`.
//!
//! Today it provides 8-bit grayscale images ([`GrayImage`], [`GrayView`]) and the AprilTag
//! detector ([`apriltag`]):
//!
//! ```
//! use vigil_vision::GrayImage;
//! use vigil_vision::apriltag::{Detector, DetectorOptions, Family};
//!
//! let image = GrayImage::load(
//!     "/usr/share/visp-images-data/ViSP-images/AprilTag/benchmark/640x480/tag36_11_640x480.png",
//! )?;
//! let mut detector = Detector::new(Family::Tag36h11, DetectorOptions::default())?;
//! let tags = detector.detect(image.view());
//! assert_eq!(tags.iter().map(|t| t.id).collect::<Vec<_>>(), [0, 1, 2, 3, 4]);
//! # Ok::<(), vigil_vision::VisionError>(())
//! ```

//!
//! Features: `apriltag` (default) links Debian's libapriltag for [`apriltag::Detector`],
//! [`apriltag::tag_image`] and [`track::TagTracker`]; `io` (default) adds the file readers
//! (images, camera calibrations, sequences). Without them the crate is pure Rust (cameras,
//! families, tag poses, track state, images in memory), for crates that must not link C.

pub mod apriltag;
pub mod camera;
mod error;
mod image;
mod rigid;
#[cfg(feature = "io")]
pub mod sequence;
pub mod track;

pub use error::VisionError;
pub use image::{GrayImage, GrayView};
pub use rigid::{ORTHONORMALITY_TOLERANCE, isometry_from_rows, rows_from_isometry};
