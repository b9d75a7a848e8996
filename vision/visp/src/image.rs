//! vigil's image type, [`vigil_vision::GrayView`], handed to the C++ shim without a copy.

use vigil_vision::GrayView;

use crate::ffi::bridge;

/// The bridge's description of `image`: the same buffer, size and stride (`GrayView`
/// guarantees that the buffer holds every row).
pub(crate) fn to_ffi<'a>(image: &GrayView<'a>) -> bridge::GrayImage<'a> {
    bridge::GrayImage {
        pixels: image.data(),
        width: image.width(),
        height: image.height(),
        stride: image.stride(),
    }
}
