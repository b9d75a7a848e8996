//! Tag images rendered by libapriltag (`apriltag_to_image`), e.g. for simulator textures.

use super::Family;
use super::family::FamilyHandle;
use super::ffi;
use crate::{GrayImage, VisionError};

/// The image of tag `id` of `family`: one pixel per cell, 0 = black, 255 = white, row 0 at the
/// top, as it should look printed (upright, not mirrored).
///
/// The image is [`super::TagGrid::total_width`] pixels square. The square the detector finds —
/// its corners are [`super::Detection::corners`], and its side is the tag *size* of pose
/// estimation — is the block of `width_at_border` pixels starting at pixel `border_start()` in x
/// and y (see [`Family::grid`]):
///
/// | family | image | detected square | cells around it |
/// |---|---|---|---|
/// | tag16h5, tag25h9, tag36h10, tag36h11 | 8, 9, 10, 10 | 6, 7, 8, 8 (black border) | 1 white cell |
/// | tagCircle21h7, tagStandard41h12 | 9 | 5 (white square, black ring) | 2 cells: ring + data bits |
/// | tagCircle49h12 | 11 | 5 | 3 cells |
/// | tagCustom48h12, tagStandard52h13 | 10 | 6 | 2 cells |
///
/// For the classic families the white cell outside the black border is part of the image; a
/// texture needs nothing else around it. Scale it up with nearest-neighbour sampling: a
/// smoothing filter blurs the cells.
pub fn tag_image(family: Family, id: u32) -> Result<GrayImage, VisionError> {
    let handle = FamilyHandle::new(family)?;
    if id >= handle.raw().ncodes {
        return Err(VisionError::TagIdOutOfRange {
            family: family.name(),
            id,
            count: handle.raw().ncodes,
        });
    }
    // SAFETY: the family is live and `id` is one of its codes (checked above).
    let raw = unsafe { ffi::apriltag_to_image(handle.as_ptr(), id as i32) };
    if raw.is_null() {
        return Err(VisionError::AprilTag {
            what: format!("apriltag_to_image({family}, {id})"),
        });
    }
    // SAFETY: `raw` is an image allocated by libapriltag with `height` rows of `stride` bytes;
    // it is read once and freed once.
    let (width, height, data) = unsafe {
        let im = &*raw;
        let (w, h, stride) = (im.width as usize, im.height as usize, im.stride as usize);
        let pixels = std::slice::from_raw_parts(im.buf, stride * h);
        let data: Vec<u8> = pixels
            .chunks(stride)
            .flat_map(|row| &row[..w])
            .copied()
            .collect();
        ffi::image_u8_destroy(raw);
        (w as u32, h as u32, data)
    };
    GrayImage::new(width, height, data)
}
