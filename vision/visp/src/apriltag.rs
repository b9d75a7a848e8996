//! AprilTag detection with ViSP's `vpDetectorAprilTag` (a cross-check for vigil-vision's
//! detector over libapriltag).

use crate::error::{Error, Result};
use crate::ffi::bridge;
use crate::image::to_ffi;
use vigil_vision::GrayView;
use vigil_vision::apriltag::Family;

const SHIFT: f64 = vigil_vision::apriltag::LIBAPRILTAG_TO_PIXEL_CENTRE;

/// The AprilTag families `vpDetectorAprilTag` decodes in Debian's ViSP 3.5 (built without
/// `VISP_HAVE_APRILTAG_BIG_FAMILY`, so the 41h12/48h12/49h12/52h13 families are absent), as
/// vigil's one family type.
pub const VISP_FAMILIES: [Family; 4] = [
    Family::Tag36h11,
    Family::Tag25h9,
    Family::Tag16h5,
    Family::TagCircle21h7,
];

/// The value of ViSP's `vpDetectorAprilTag::vpAprilTagFamily` for `family`.
fn visp_code(family: Family) -> Result<u32> {
    match family {
        Family::Tag36h11 => Ok(0),
        Family::Tag25h9 => Ok(3),
        Family::Tag16h5 => Ok(5),
        Family::TagCircle21h7 => Ok(6),
        _ => Err(Error::InvalidInput {
            input: "family",
            reason: format!(
                "{family} is not one of {} (the families Debian's ViSP 3.5 decodes)",
                VISP_FAMILIES.map(Family::name).join(", ")
            ),
        }),
    }
}

/// One detected tag.
#[derive(Clone, Debug, PartialEq)]
pub struct TagDetection {
    /// The tag id within its family.
    pub id: i32,
    /// Corners (u, v) in pixels, in libapriltag's order, in vigil's pixel-centre convention
    /// (ViSP returns libapriltag's, converted by
    /// [`vigil_vision::apriltag::LIBAPRILTAG_TO_PIXEL_CENTRE`]).
    pub corners: [[f64; 2]; 4],
}

/// Detects the tags of `family` in `image` with `vpDetectorAprilTag` on one thread, the quads
/// searched at `1/decimate` resolution (`decimate ≥ 1`; 1 for full resolution).
pub fn detect_apriltags_visp(
    image: GrayView<'_>,
    family: Family,
    decimate: f32,
) -> Result<Vec<TagDetection>> {
    if !(decimate >= 1.0 && decimate.is_finite()) {
        return Err(Error::InvalidInput {
            input: "decimate",
            reason: format!("{decimate} is not a finite number ≥ 1"),
        });
    }
    let tags = bridge::detect_apriltags(&to_ffi(&image), visp_code(family)?, decimate)
        .map_err(Error::visp("vpDetectorAprilTag::detect"))?;
    Ok(tags
        .into_iter()
        .map(|t| TagDetection {
            id: t.id,
            corners: std::array::from_fn(|c| {
                [t.corners[2 * c] + SHIFT, t.corners[2 * c + 1] + SHIFT]
            }),
        })
        .collect())
}
