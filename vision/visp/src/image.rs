//! A borrowed 8-bit grayscale image.

use crate::error::{Error, Result};
use crate::ffi::bridge;

/// A borrowed 8-bit grayscale image: `height` rows of `width` pixels, row `r` starting at byte
/// `r * stride` of `pixels`. Pixel (u, v) = (column, row); (0, 0) is the top-left pixel.
#[derive(Clone, Copy, Debug)]
pub struct GrayImage<'a> {
    pixels: &'a [u8],
    width: u32,
    height: u32,
    stride: u32,
}

impl<'a> GrayImage<'a> {
    /// Wraps `pixels`, checking that the buffer holds `height` rows of `stride ≥ width` bytes
    /// (the last row may be just `width` bytes long) and that the image is not empty.
    pub fn new(pixels: &'a [u8], width: u32, height: u32, stride: u32) -> Result<Self> {
        let invalid = |reason: String| Error::InvalidInput {
            input: "image",
            reason,
        };
        if width == 0 || height == 0 {
            return Err(invalid(format!("image is empty ({width}x{height})")));
        }
        if stride < width {
            return Err(invalid(format!(
                "stride {stride} is less than the width {width}"
            )));
        }
        let needed = stride as usize * (height as usize - 1) + width as usize;
        if pixels.len() < needed {
            return Err(invalid(format!(
                "{} bytes cannot hold {width}x{height} pixels with stride {stride} (need {needed})",
                pixels.len()
            )));
        }
        Ok(Self {
            pixels,
            width,
            height,
            stride,
        })
    }

    /// Wraps a tightly packed buffer (`stride == width`).
    pub fn packed(pixels: &'a [u8], width: u32, height: u32) -> Result<Self> {
        Self::new(pixels, width, height, width)
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    pub(crate) fn to_ffi(self) -> bridge::GrayImage<'a> {
        bridge::GrayImage {
            pixels: self.pixels,
            width: self.width,
            height: self.height,
            stride: self.stride,
        }
    }
}
