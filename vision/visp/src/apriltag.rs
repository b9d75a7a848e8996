//! AprilTag detection with ViSP's `vpDetectorAprilTag` (a cross-check for vigil-vision's
//! detector over libapriltag).

use crate::error::{Error, Result};
use crate::ffi::bridge;
use crate::image::GrayImage;

/// The AprilTag families `vpDetectorAprilTag` decodes in Debian's ViSP 3.5 (built without
/// `VISP_HAVE_APRILTAG_BIG_FAMILY`, so the 41h12/48h12/49h12/52h13 families are absent).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AprilTagFamily {
    /// tag36h11 (recommended).
    Tag36h11,
    /// tag25h9.
    Tag25h9,
    /// tag16h5.
    Tag16h5,
    /// tagCircle21h7.
    Circle21h7,
}

impl AprilTagFamily {
    /// The value of ViSP's `vpDetectorAprilTag::vpAprilTagFamily`.
    fn visp_code(self) -> u32 {
        match self {
            AprilTagFamily::Tag36h11 => 0,
            AprilTagFamily::Tag25h9 => 3,
            AprilTagFamily::Tag16h5 => 5,
            AprilTagFamily::Circle21h7 => 6,
        }
    }
}

/// One detected tag.
#[derive(Clone, Debug, PartialEq)]
pub struct TagDetection {
    /// The tag id within its family.
    pub id: i32,
    /// Corners (u, v) in pixels, in libapriltag's order (as ViSP returns them).
    pub corners: [[f64; 2]; 4],
}

/// Detects the tags of `family` in `image` with `vpDetectorAprilTag` on one thread, the quads
/// searched at `1/decimate` resolution (`decimate ≥ 1`; 1 for full resolution).
pub fn detect_apriltags_visp(
    image: &GrayImage,
    family: AprilTagFamily,
    decimate: f32,
) -> Result<Vec<TagDetection>> {
    if !(decimate >= 1.0 && decimate.is_finite()) {
        return Err(Error::InvalidInput {
            input: "decimate",
            reason: format!("{decimate} is not a finite number ≥ 1"),
        });
    }
    let tags = bridge::detect_apriltags(&image.to_ffi(), family.visp_code(), decimate)
        .map_err(Error::visp("vpDetectorAprilTag::detect"))?;
    Ok(tags
        .into_iter()
        .map(|t| TagDetection {
            id: t.id,
            corners: std::array::from_fn(|c| [t.corners[2 * c], t.corners[2 * c + 1]]),
        })
        .collect())
}
