//! AprilTag detection over Debian's libapriltag 3.3.
//!
//! [`Detector`] wraps libapriltag's detector for one [`Family`] and runs it zero-copy on a
//! [`crate::GrayView`]; [`estimate_pose`] turns a detection's corners into both planar poses
//! (ViSP's tag frame); [`tag_image`] renders a family's tags. See [`Detection`] for the pixel
//! convention and the corner order.

mod detector;
mod family;
#[cfg(feature = "apriltag")]
mod ffi;
mod pose;
#[cfg(feature = "apriltag")]
mod tag_image;

#[cfg(feature = "apriltag")]
pub use detector::Detector;
pub use detector::{Detection, DetectorOptions, LIBAPRILTAG_TO_PIXEL_CENTRE};
pub use family::{BOARD_QUIET_CELLS, Family, MAX_DECODE_TABLE_BYTES, TagGrid};
pub use pose::{TagPose, TagPoses, estimate_pose, refine_pose, visp_from_apriltag};
#[cfg(feature = "apriltag")]
pub use tag_image::tag_image;
