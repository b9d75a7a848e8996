//! The AprilTag detector: libapriltag's `apriltag_detector_t` for one family, run zero-copy on
//! caller-owned 8-bit images.

#[cfg(feature = "apriltag")]
use std::ptr::NonNull;
#[cfg(feature = "apriltag")]
use std::sync::OnceLock;

use super::Family;
use super::family::MAX_DECODE_TABLE_BYTES;
#[cfg(feature = "apriltag")]
use super::{family::FamilyHandle, ffi};
#[cfg(feature = "apriltag")]
use crate::GrayView;
use crate::VisionError;

/// Tuning of libapriltag's detector (the fields of `apriltag_detector_t`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DetectorOptions {
    /// `quad_decimate`: quads are searched in an image decimated by this factor (≥ 1); decoding
    /// and edge refinement still use the full image. 1 gives the most accurate corners, 2 is
    /// about twice as fast. Default 1 (libapriltag's own default is 2).
    pub decimate: f32,
    /// `quad_sigma`: standard deviation, in pixels, of the Gaussian blur applied to the image
    /// used for quad search; negative values sharpen instead; 0 (default) disables it.
    pub sigma: f32,
    /// `nthreads`: worker threads (≥ 1). Default 1.
    pub threads: usize,
    /// `refine_edges`: snap the quad's edges to strong image gradients. Default `true`.
    pub refine_edges: bool,
    /// `decode_sharpening`: sharpening of the sampled bits before decoding (≥ 0). Default 0.25.
    pub decode_sharpening: f64,
    /// Number of bit errors corrected when decoding (0–3); `None` (default) takes
    /// [`Family::default_max_hamming`]. libapriltag's decode table grows quickly with it (see
    /// [`Family::decode_table_bytes`]); tables above 1 GiB are refused.
    pub max_hamming: Option<u8>,
}

impl Default for DetectorOptions {
    fn default() -> Self {
        Self {
            decimate: 1.0,
            sigma: 0.0,
            threads: 1,
            refine_edges: true,
            decode_sharpening: 0.25,
            max_hamming: None,
        }
    }
}

impl DetectorOptions {
    /// Checks every field's range; the error names the field, its value and the reason.
    pub fn validate(&self, family: Family) -> Result<(), VisionError> {
        let invalid = |field: &'static str, value: String, reason: &str| {
            Err(VisionError::InvalidOption {
                field,
                value,
                reason: reason.to_string(),
            })
        };
        if !(self.decimate.is_finite() && self.decimate >= 1.0) {
            return invalid(
                "decimate",
                self.decimate.to_string(),
                "must be a finite number ≥ 1",
            );
        }
        if !self.sigma.is_finite() {
            return invalid("sigma", self.sigma.to_string(), "must be finite");
        }
        if self.threads == 0 || self.threads > i32::MAX as usize {
            return invalid(
                "threads",
                self.threads.to_string(),
                "must be at least 1 (and fit a C int)",
            );
        }
        if !(self.decode_sharpening.is_finite() && self.decode_sharpening >= 0.0) {
            return invalid(
                "decode_sharpening",
                self.decode_sharpening.to_string(),
                "must be a finite number ≥ 0",
            );
        }
        if let Some(bits) = self.max_hamming {
            if bits > 3 {
                return invalid(
                    "max_hamming",
                    bits.to_string(),
                    "libapriltag corrects at most 3 bits",
                );
            }
            let bytes = family.decode_table_bytes(bits);
            if bytes > MAX_DECODE_TABLE_BYTES {
                return invalid(
                    "max_hamming",
                    bits.to_string(),
                    &format!(
                        "{family}'s decode table would take {:.1} GiB (limit 1 GiB)",
                        bytes as f64 / (1u64 << 30) as f64
                    ),
                );
            }
        }
        Ok(())
    }

    /// The number of corrected bits actually used for `family`.
    pub fn max_hamming_for(&self, family: Family) -> u8 {
        self.max_hamming
            .unwrap_or_else(|| family.default_max_hamming())
    }
}

/// The smallest quad-search image, in pixels, handed to libapriltag (see [`Detector::detect`]).
#[cfg(feature = "apriltag")]
const MIN_SEARCH_SIDE: f32 = 8.0;

/// libapriltag puts the centre of pixel (i, j) at (i + 0.5, j + 0.5) (integer coordinates are
/// pixel boundaries); vigil puts it at (i, j). Adding this to a coordinate in libapriltag's
/// convention converts it to vigil's. [`Detector::detect`] applies it to every coordinate it
/// returns; it is public for data written in libapriltag's convention (the ground-truth corners
/// of ViSP's AprilTag benchmark, the corners of `vpDetectorAprilTag`).
pub const LIBAPRILTAG_TO_PIXEL_CENTRE: f64 = -0.5;

/// One decoded tag.
///
/// Pixel coordinates are in pixels of the full-resolution image, x to the right, y down, in
/// **vigil's pixel-centre convention**: pixel (0, 0) is the centre of the top-left pixel (so the
/// image spans [−0.5, width − 0.5] × [−0.5, height − 0.5]), as in vigil's cameras, OpenCV and
/// ViSP's image points. libapriltag's own output (pixel centres at (i + 0.5, j + 0.5)) is
/// converted on the way out by [`LIBAPRILTAG_TO_PIXEL_CENTRE`]. Measured on rendered tags whose
/// true edges are known (tests/tag_image.rs, `apriltag_pixel_convention`): without edge
/// refinement, corners of pixel-aligned edges land on the boundary within 0.02 px; with
/// refinement (the default), corners of anti-aliased edges at any sub-pixel position land within
/// 0.27 px of it, mean bias −0.09 px.
#[derive(Debug, Clone, PartialEq)]
pub struct Detection {
    /// The family the tag belongs to.
    pub family: Family,
    /// The decoded id, in `0..family.code_count()`.
    pub id: u32,
    /// Number of bit errors corrected.
    pub hamming: u32,
    /// libapriltag's decision margin: the average difference between a bit's intensity and the
    /// threshold, in grey levels. Higher is more confident.
    pub decision_margin: f32,
    /// The tag's centre (the image of the tag-frame origin), pixels.
    pub center: [f64; 2],
    /// The detected square's corners, pixels, in libapriltag's order: the images of the tag
    /// points (−1, 1), (1, 1), (1, −1), (−1, −1) of [`Detection::homography`]; for an upright
    /// tag that is bottom-left, bottom-right, top-right, top-left (counter-clockwise on screen).
    pub corners: [[f64; 2]; 4],
    /// Row-major 3×3 homography from tag coordinates (the detected square spanning −1…1, x
    /// right, y up on the printed tag) to pixels (the same convention as `corners`):
    /// `[u, v, 1] ∝ H · [x, y, 1]`.
    pub homography: [[f64; 3]; 3],
}

/// An AprilTag detector for one family. Owns libapriltag's detector and family objects (freed
/// on drop). `Send`: it can move to another thread; not `Sync`: [`Detector::detect`] mutates
/// libapriltag's state and needs `&mut self`.
#[cfg(feature = "apriltag")]
pub struct Detector {
    raw: NonNull<ffi::apriltag_detector_t>,
    family: FamilyHandle,
    options: DetectorOptions,
    /// A copy of the input when libapriltag would blur it in place (see [`Detector::detect`]).
    scratch: Vec<u8>,
}

// SAFETY: the detector and family objects are heap data owned by this value; libapriltag's
// worker threads live only inside `apriltag_detector_detect`, which needs `&mut self`.
#[cfg(feature = "apriltag")]
unsafe impl Send for Detector {}

#[cfg(feature = "apriltag")]
fn check_abi() -> Result<(), VisionError> {
    static MISMATCHES: OnceLock<Vec<String>> = OnceLock::new();
    let mismatches = MISMATCHES.get_or_init(ffi::layout_mismatches);
    if mismatches.is_empty() {
        Ok(())
    } else {
        Err(VisionError::AbiMismatch {
            mismatches: mismatches.clone(),
        })
    }
}

#[cfg(feature = "apriltag")]
impl Detector {
    /// A detector for `family` with `options` (checked by [`DetectorOptions::validate`]).
    /// Building the family's decode table takes from microseconds (tag16h5) to about a second
    /// (tagCircle49h12): create the detector once and reuse it.
    pub fn new(family: Family, options: DetectorOptions) -> Result<Self, VisionError> {
        check_abi()?;
        options.validate(family)?;
        let family_handle = FamilyHandle::new(family)?;
        // SAFETY: no arguments; returns an owned detector or NULL.
        let raw = NonNull::new(unsafe { ffi::apriltag_detector_create() }).ok_or_else(|| {
            VisionError::AprilTag {
                what: "apriltag_detector_create()".to_string(),
            }
        })?;
        let detector = Self {
            raw,
            family: family_handle,
            options,
            scratch: Vec::new(),
        };
        // SAFETY: both pointers are live and owned by `detector`; the family outlives the
        // detector object (Drop destroys the detector first).
        unsafe {
            let td = detector.raw.as_ptr();
            (*td).nthreads = options.threads as i32;
            (*td).quad_decimate = options.decimate;
            (*td).quad_sigma = options.sigma;
            (*td).refine_edges = options.refine_edges;
            (*td).decode_sharpening = options.decode_sharpening;
            (*td).debug = false;
            ffi::apriltag_detector_add_family_bits(
                td,
                detector.family.as_ptr(),
                i32::from(options.max_hamming_for(family)),
            );
        }
        // libapriltag leaves the decode table NULL (and decoding would crash) when it cannot
        // allocate it.
        if detector.family.raw().impl_.is_null() {
            return Err(VisionError::AprilTag {
                what: format!(
                    "apriltag_detector_add_family_bits({family}, {}) (decode table allocation)",
                    options.max_hamming_for(family)
                ),
            });
        }
        Ok(detector)
    }

    /// The family this detector decodes.
    pub fn family(&self) -> Family {
        self.family.family()
    }

    /// The options it was created with.
    pub fn options(&self) -> &DetectorOptions {
        &self.options
    }

    /// Detects the tags in `image`, sorted by id (then by centre, x then y).
    ///
    /// Zero-copy: libapriltag reads the caller's buffer through an `image_u8_t` header built on
    /// the stack. One exception: with `sigma ≠ 0` and `decimate == 1`, libapriltag 3.3 blurs
    /// (or sharpens) the image it is given *in place*, so the detector first copies the image
    /// into a buffer it owns and reuses; the caller's pixels are never modified.
    ///
    /// Images whose quad-search image (after decimation) is under 8 pixels wide or high hold no
    /// detectable tag and return no detections without calling libapriltag, which crashes on
    /// search images of fewer than 3 rows.
    pub fn detect(&mut self, image: GrayView<'_>) -> Vec<Detection> {
        let min_side = MIN_SEARCH_SIDE * self.options.decimate;
        if (image.width() as f32) < min_side || (image.height() as f32) < min_side {
            return Vec::new();
        }
        let len = image.stride() as usize * image.height() as usize;
        let blurs_in_place = self.options.sigma != 0.0 && self.options.decimate <= 1.0;
        let buf = if blurs_in_place {
            self.scratch.clear();
            self.scratch.extend_from_slice(&image.data()[..len]);
            self.scratch.as_mut_ptr()
        } else {
            // libapriltag only reads through this pointer in this configuration.
            image.data().as_ptr().cast_mut()
        };
        // GrayView guarantees width, height and stride fit an i32 and `len` bytes exist.
        let mut header = ffi::image_u8_t {
            width: image.width() as i32,
            height: image.height() as i32,
            stride: image.stride() as i32,
            buf,
        };
        // SAFETY: `raw` is a live detector with one family; `header` describes `len` readable
        // bytes (writable when libapriltag writes, see above) that outlive the call.
        let found = unsafe { ffi::apriltag_detector_detect(self.raw.as_ptr(), &mut header) };
        if found.is_null() {
            return Vec::new();
        }
        let family = self.family();
        // SAFETY: `found` is a zarray of `apriltag_detection_t*` owned by us until destroyed.
        let mut detections: Vec<Detection> = unsafe {
            let array = &*found;
            // An empty zarray has no storage (`data` is NULL).
            let pointers: &[*const ffi::apriltag_detection_t] =
                if array.size <= 0 || array.data.is_null() {
                    &[]
                } else {
                    std::slice::from_raw_parts(array.data.cast(), array.size as usize)
                };
            let out = pointers.iter().map(|&d| convert(family, &*d)).collect();
            ffi::apriltag_detections_destroy(found);
            out
        };
        detections.sort_by(|a, b| {
            a.id.cmp(&b.id)
                .then(a.center[0].total_cmp(&b.center[0]))
                .then(a.center[1].total_cmp(&b.center[1]))
        });
        detections
    }
}

/// Copies one C detection into a [`Detection`].
///
/// # Safety
/// `det.H` must point to a live 3×3 `matd_t` (libapriltag always sets it).
#[cfg(feature = "apriltag")]
unsafe fn convert(family: Family, det: &ffi::apriltag_detection_t) -> Detection {
    let mut homography = [[f64::NAN; 3]; 3];
    // SAFETY: see the function's contract; the size is checked before reading.
    unsafe {
        let h = det.H;
        if !h.is_null() && (*h).nrows == 3 && (*h).ncols == 3 {
            // Derived from the raw pointer (not a `&matd_t`), so it may read past the header.
            let data = (&raw const (*h).data).cast::<f64>();
            for (k, value) in homography.as_flattened_mut().iter_mut().enumerate() {
                *value = *data.add(k);
            }
        }
    }
    // To the pixel-centre convention: u' = u + d, v' = v + d, i.e. H' = T(d) · H.
    let d = LIBAPRILTAG_TO_PIXEL_CENTRE;
    let last = homography[2];
    for row in &mut homography[..2] {
        for (h, l) in row.iter_mut().zip(last) {
            *h += d * l;
        }
    }
    let shift = |p: [f64; 2]| [p[0] + d, p[1] + d];
    Detection {
        family,
        id: det.id as u32,
        hamming: det.hamming as u32,
        decision_margin: det.decision_margin,
        center: shift(det.c),
        corners: det.p.map(shift),
        homography,
    }
}

#[cfg(feature = "apriltag")]
impl Drop for Detector {
    fn drop(&mut self) {
        // SAFETY: `raw` is live and freed once; this also frees the family's decode table.
        // The family object itself is freed afterwards, when the `family` field drops.
        unsafe { ffi::apriltag_detector_destroy(self.raw.as_ptr()) }
    }
}
