//! 8-bit grayscale images: an owned [`GrayImage`] and a borrowed [`GrayView`].
//!
//! Pixel (x, y) is column x, row y, row 0 at the top; the byte of pixel (x, y) is
//! `data[y * stride + x]`.

#[cfg(feature = "io")]
use std::path::Path;

use crate::VisionError;

/// An owned 8-bit grayscale image, rows stored top to bottom without padding
/// (`stride == width`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GrayImage {
    width: u32,
    height: u32,
    data: Vec<u8>,
}

/// A borrowed 8-bit grayscale image: `height` rows of `width` pixels, row `y` starting at byte
/// `y * stride` of `data`. Constructed only through [`GrayView::new`], which checks that the
/// buffer holds every row, so the view is safe to hand to C.
#[derive(Debug, Clone, Copy)]
pub struct GrayView<'a> {
    data: &'a [u8],
    width: u32,
    height: u32,
    stride: u32,
}

impl GrayImage {
    /// An image from row-major pixels (`data.len() == width * height`, both non-zero).
    pub fn new(width: u32, height: u32, data: Vec<u8>) -> Result<Self, VisionError> {
        if data.len() as u64 != u64::from(width) * u64::from(height) {
            return Err(VisionError::ImageBuffer {
                field: "data",
                reason: format!(
                    "has {} bytes, expected width × height = {}",
                    data.len(),
                    u64::from(width) * u64::from(height)
                ),
            });
        }
        GrayView::new(&data, width, height, width)?;
        Ok(Self {
            width,
            height,
            data,
        })
    }

    #[cfg(feature = "io")]
    /// Loads a PNG, PGM/PPM (PNM) or JPEG file, the format guessed from the file's content.
    /// Colour images are converted to luma (the `image` crate's Rec. 709 weights), alpha is
    /// dropped and 16-bit samples are scaled to 8 bits.
    ///
    /// Errors name the file and the reason: [`VisionError::ImageNotFound`],
    /// [`VisionError::ImageRead`], [`VisionError::ImageEmptyFile`],
    /// [`VisionError::ImageDecode`] (unknown format, corrupt or truncated data) and
    /// [`VisionError::ImageZeroSize`].
    pub fn load(path: impl AsRef<Path>) -> Result<Self, VisionError> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|source| match source.kind() {
            std::io::ErrorKind::NotFound => VisionError::ImageNotFound {
                path: path.to_path_buf(),
            },
            _ => VisionError::ImageRead {
                path: path.to_path_buf(),
                source,
            },
        })?;
        if bytes.is_empty() {
            return Err(VisionError::ImageEmptyFile {
                path: path.to_path_buf(),
            });
        }
        let decode_error = |reason: String| VisionError::ImageDecode {
            path: path.to_path_buf(),
            reason,
        };
        let decoded = image::ImageReader::new(std::io::Cursor::new(&bytes))
            .with_guessed_format()
            .map_err(|e| decode_error(e.to_string()))?
            .decode()
            .map_err(|e| decode_error(e.to_string()))?;
        let luma = decoded.into_luma8();
        let (width, height) = luma.dimensions();
        if width == 0 || height == 0 {
            return Err(VisionError::ImageZeroSize {
                path: path.to_path_buf(),
                width,
                height,
            });
        }
        Self::new(width, height, luma.into_raw())
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The pixels, row-major, top row first.
    pub fn data(&self) -> &[u8] {
        &self.data
    }

    /// The pixel at column `x`, row `y`, or `None` outside the image.
    pub fn get(&self, x: u32, y: u32) -> Option<u8> {
        (x < self.width && y < self.height)
            .then(|| self.data[y as usize * self.width as usize + x as usize])
    }

    /// A borrowed view of the whole image.
    pub fn view(&self) -> GrayView<'_> {
        GrayView {
            data: &self.data,
            width: self.width,
            height: self.height,
            stride: self.width,
        }
    }

    /// The pixels as a `Vec`, row-major, top row first.
    pub fn into_data(self) -> Vec<u8> {
        self.data
    }
}

impl<'a> GrayView<'a> {
    /// A view of `height` rows of `width` pixels, row `y` starting at `data[y * stride]`.
    ///
    /// `data` must hold `height * stride` bytes, including the padding after the last row:
    /// libapriltag copies whole strides. Width, height and stride must be non-zero,
    /// `stride >= width`, and all of them at most `i32::MAX` (libapriltag's limit).
    pub fn new(data: &'a [u8], width: u32, height: u32, stride: u32) -> Result<Self, VisionError> {
        let bad = |field: &'static str, reason: String| VisionError::ImageBuffer { field, reason };
        let limit = i32::MAX as u32;
        for (field, value) in [("width", width), ("height", height), ("stride", stride)] {
            if value == 0 {
                return Err(bad(field, "is 0: zero-size image".to_string()));
            }
            if value > limit {
                return Err(bad(
                    field,
                    format!("{value} exceeds libapriltag's limit {limit}"),
                ));
            }
        }
        if stride < width {
            return Err(bad(
                "stride",
                format!("{stride} is smaller than width {width}"),
            ));
        }
        let needed = u64::from(stride) * u64::from(height);
        if needed > limit as u64 {
            return Err(bad(
                "data",
                format!("stride × height = {needed} exceeds libapriltag's limit {limit}"),
            ));
        }
        if (data.len() as u64) < needed {
            return Err(bad(
                "data",
                format!(
                    "has {} bytes, expected at least stride × height = {needed}",
                    data.len()
                ),
            ));
        }
        Ok(Self {
            data,
            width,
            height,
            stride,
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Bytes from the start of one row to the start of the next.
    pub fn stride(&self) -> u32 {
        self.stride
    }

    /// The underlying bytes (`height * stride` of them, at least).
    pub fn data(&self) -> &'a [u8] {
        self.data
    }

    /// Row `y`'s `width` pixels.
    pub fn row(&self, y: u32) -> Option<&'a [u8]> {
        (y < self.height).then(|| {
            let start = y as usize * self.stride as usize;
            &self.data[start..start + self.width as usize]
        })
    }

    /// An owned, unpadded copy.
    pub fn to_image(&self) -> GrayImage {
        let mut data = Vec::with_capacity(self.width as usize * self.height as usize);
        for y in 0..self.height {
            data.extend_from_slice(self.row(y).unwrap_or_default());
        }
        GrayImage {
            width: self.width,
            height: self.height,
            data,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn view_rejects_a_stride_smaller_than_the_width() {
        let data = [0u8; 100];
        let err = GrayView::new(&data, 10, 5, 8).unwrap_err();
        assert_eq!(
            err.to_string(),
            "image buffer: stride 8 is smaller than width 10"
        );
    }

    #[test]
    fn view_rejects_a_buffer_without_the_last_rows_padding() {
        let data = [0u8; 4 * 12 + 10];
        let err = GrayView::new(&data, 10, 5, 12).unwrap_err();
        assert!(
            err.to_string()
                .contains("expected at least stride × height = 60")
        );
    }

    #[test]
    fn view_rejects_zero_sizes() {
        for (w, h) in [(0, 5), (5, 0)] {
            let err = GrayView::new(&[0u8; 25], w, h, 5).unwrap_err();
            assert!(err.to_string().contains("zero-size image"), "{err}");
        }
    }

    #[test]
    fn padded_view_copies_to_an_unpadded_image() {
        let data: Vec<u8> = (0..12).collect();
        let view = GrayView::new(&data, 3, 3, 4).unwrap();
        let image = view.to_image();
        assert_eq!(image.data(), &[0, 1, 2, 4, 5, 6, 8, 9, 10]);
        assert_eq!(image.get(2, 1), Some(6));
        assert_eq!(image.get(3, 1), None);
    }

    #[test]
    fn new_image_checks_the_pixel_count() {
        let err = GrayImage::new(3, 3, vec![0; 8]).unwrap_err();
        assert!(
            err.to_string()
                .contains("has 8 bytes, expected width × height = 9")
        );
    }
}
