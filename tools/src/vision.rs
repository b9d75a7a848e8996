//! Python bindings: `vigil._core.vision`, AprilTag detection and image loading of vigil-vision.
//!
//! Pixel coordinates are in vigil's pixel-centre convention (pixel (0, 0) is the centre of the
//! top-left pixel; see `vigil_vision::apriltag::Detection`).

use std::sync::Mutex;

use numpy::ndarray::Array2;
use numpy::prelude::*;
use numpy::{PyArray2, PyUntypedArray};
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vigil_vision::apriltag::{self, Detection, Detector, DetectorOptions, Family, TagPose};
use vigil_vision::camera::Camera;
use vigil_vision::{GrayImage, GrayView, VisionError};

/// The Python exception for a vigil-vision error: `FileNotFoundError` for a missing file,
/// `OSError` for an unreadable one, `ValueError` otherwise; the message is the error's.
fn to_py(err: VisionError) -> PyErr {
    let message = err.to_string();
    match err {
        VisionError::ImageNotFound { .. } => PyFileNotFoundError::new_err(message),
        VisionError::ImageRead { .. } => PyOSError::new_err(message),
        _ => PyValueError::new_err(message),
    }
}

/// The last detector used, kept because building one (libapriltag's decode table) costs more
/// than detecting in a small frame.
static LAST_DETECTOR: Mutex<Option<Detector>> = Mutex::new(None);

/// Runs `detect` with a detector for `family` and `options`, reusing the last one when they
/// match.
fn with_detector(
    family: Family,
    options: DetectorOptions,
    image: GrayView<'_>,
) -> Result<Vec<Detection>, VisionError> {
    let mut cached = LAST_DETECTOR.lock().unwrap_or_else(|p| p.into_inner());
    let reusable = cached
        .as_ref()
        .is_some_and(|d| d.family() == family && *d.options() == options);
    if !reusable {
        *cached = None;
        *cached = Some(Detector::new(family, options)?);
    }
    let detector = cached.as_mut().expect("detector was just created");
    Ok(detector.detect(image))
}

/// Borrows `image` as a 2-D C-contiguous uint8 NumPy array; errors say what is wrong with it.
fn gray_array<'py>(image: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<u8>>> {
    let untyped = image.cast::<PyUntypedArray>().map_err(|_| {
        PyTypeError::new_err(format!(
            "image: expected a numpy.ndarray of dtype uint8, got {}",
            image
                .get_type()
                .name()
                .map_or("?".to_string(), |n| n.to_string())
        ))
    })?;
    let py = image.py();
    if !untyped.dtype().is_equiv_to(&numpy::dtype::<u8>(py)) {
        return Err(PyValueError::new_err(format!(
            "image: dtype must be uint8, got {}",
            untyped.dtype()
        )));
    }
    if untyped.ndim() != 2 {
        return Err(PyValueError::new_err(format!(
            "image: must be 2-D (height, width), got {} dimensions with shape {:?}",
            untyped.ndim(),
            untyped.shape()
        )));
    }
    if !untyped.is_c_contiguous() {
        return Err(PyValueError::new_err(
            "image: must be C-contiguous (use numpy.ascontiguousarray)",
        ));
    }
    Ok(image.cast::<PyArray2<u8>>()?.clone())
}

fn detection_dict<'py>(py: Python<'py>, d: &Detection) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    dict.set_item("family", d.family.name())?;
    dict.set_item("id", d.id)?;
    dict.set_item("hamming", d.hamming)?;
    dict.set_item("decision_margin", d.decision_margin)?;
    dict.set_item("center", d.center.to_vec())?;
    dict.set_item("corners", d.corners.map(|c| c.to_vec()).to_vec())?;
    dict.set_item("homography", d.homography.map(|r| r.to_vec()).to_vec())?;
    Ok(dict)
}

/// Detects the AprilTags of `family` in `image`, a 2-D C-contiguous uint8 array (height,
/// width), read in place without copying.
///
/// Returns one dict per tag, sorted by id: `family` (str), `id`, `hamming` (bits corrected),
/// `decision_margin`, `center` `[u, v]`, `corners` `[[u, v]] × 4` in libapriltag's order
/// (bottom-left, bottom-right, top-right, top-left for an upright tag) and `homography` (3×3,
/// row-major, from tag coordinates −1…1 to pixels). Pixels: x right, y down, pixel (0, 0) the
/// centre of the top-left pixel (vigil's convention, converted from libapriltag's). Options are libapriltag's: `decimate` (quad_decimate ≥ 1),
/// `sigma` (quad_sigma, px), `threads`, `refine_edges`, `sharpening` (decode_sharpening).
/// Raises `TypeError` if `image` is not an array, `ValueError` for a wrong dtype, shape,
/// layout, family name or option.
#[pyfunction]
#[pyo3(signature = (image, family = "tag36h11", decimate = 1.0, sigma = 0.0, threads = 1, refine_edges = true, sharpening = 0.25))]
#[allow(clippy::too_many_arguments)]
fn detect_apriltags<'py>(
    py: Python<'py>,
    image: &Bound<'py, PyAny>,
    family: &str,
    decimate: f32,
    sigma: f32,
    threads: usize,
    refine_edges: bool,
    sharpening: f64,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let family: Family = family.parse().map_err(to_py)?;
    let options = DetectorOptions {
        decimate,
        sigma,
        threads,
        refine_edges,
        decode_sharpening: sharpening,
        max_hamming: None,
    };
    let array = gray_array(image)?;
    let readonly = array.try_readonly()?;
    let data = readonly
        .as_slice()
        .map_err(|e| PyValueError::new_err(format!("image: {e}")))?;
    let shape = readonly.shape();
    let (height, width) = (shape[0], shape[1]);
    let as_u32 = |n: usize, what: &str| {
        u32::try_from(n)
            .map_err(|_| PyValueError::new_err(format!("image: {what} {n} is too large")))
    };
    let (width, height) = (as_u32(width, "width")?, as_u32(height, "height")?);
    let view = GrayView::new(data, width, height, width).map_err(to_py)?;
    let found = py
        .detach(|| with_detector(family, options, view))
        .map_err(to_py)?;
    found.iter().map(|d| detection_dict(py, d)).collect()
}

fn gray_to_numpy<'py>(py: Python<'py>, image: GrayImage) -> PyResult<Bound<'py, PyArray2<u8>>> {
    let shape = (image.height() as usize, image.width() as usize);
    let array = Array2::from_shape_vec(shape, image.into_data())
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(array.into_pyarray(py))
}

/// Loads a PNG, PGM/PPM or JPEG file as a uint8 array of shape (height, width); colour is
/// converted to luma. Raises `FileNotFoundError` (missing file), `OSError` (unreadable) or
/// `ValueError` (empty, corrupt, truncated or zero-size image), the message naming the file
/// and the reason.
#[pyfunction]
fn load_gray<'py>(py: Python<'py>, path: std::path::PathBuf) -> PyResult<Bound<'py, PyArray2<u8>>> {
    let image = py.detach(|| GrayImage::load(&path)).map_err(to_py)?;
    gray_to_numpy(py, image)
}

/// The image of tag `id` of `family` rendered by libapriltag: a square uint8 array, one pixel
/// per cell (0 black, 255 white), upright as printed. The detected square (the tag size of pose
/// estimation) is the `family_grid(family)["width_at_border"]`-cell block starting at cell
/// `border_start`. Raises `ValueError` for an unknown family or an id out of range.
#[pyfunction]
fn tag_image<'py>(py: Python<'py>, family: &str, id: u32) -> PyResult<Bound<'py, PyArray2<u8>>> {
    let family: Family = family.parse().map_err(to_py)?;
    let image = apriltag::tag_image(family, id).map_err(to_py)?;
    gray_to_numpy(py, image)
}

/// The layout of `family`'s tag image: `total_width`, `width_at_border`, `border_start`
/// (cells) and `reversed_border`, plus `name` (canonical) and `codes` (number of ids).
#[pyfunction]
fn family_grid<'py>(py: Python<'py>, family: &str) -> PyResult<Bound<'py, PyDict>> {
    let family: Family = family.parse().map_err(to_py)?;
    let grid = family.grid();
    let dict = PyDict::new(py);
    dict.set_item("name", family.name())?;
    dict.set_item("codes", family.code_count())?;
    dict.set_item("total_width", grid.total_width)?;
    dict.set_item("width_at_border", grid.width_at_border)?;
    dict.set_item("border_start", grid.border_start())?;
    dict.set_item("reversed_border", grid.reversed_border)?;
    dict.set_item(
        "board_cells",
        grid.total_width + 2 * vigil_vision::apriltag::BOARD_QUIET_CELLS,
    )?;
    Ok(dict)
}

fn pose_dict<'py>(py: Python<'py>, pose: &TagPose) -> PyResult<Bound<'py, PyDict>> {
    let m = pose.c_m_o.to_homogeneous();
    let rows: Vec<Vec<f64>> = (0..4)
        .map(|i| (0..4).map(|j| m[(i, j)]).collect())
        .collect();
    let dict = PyDict::new(py);
    dict.set_item("cMo", rows)?;
    dict.set_item("error", pose.error)?;
    Ok(dict)
}

/// Both planar poses of a square tag from its four `corners` (pixels, libapriltag's order,
/// vigil's pixel-centre convention), its `tag_size` (metres, side of the detected square) and an
/// ideal pinhole camera `px, py, u0, v0` (pixels).
///
/// Returns two dicts, the lower reprojection error first: `cMo` (4×4 row-major, the tag in the
/// camera's optical frame, ViSP's tag frame: x right, y up, z out of the tag; metres) and
/// `error` (RMS reprojection error, pixels). Raises `ValueError` for a bad size or degenerate
/// corners.
#[pyfunction]
fn estimate_tag_pose<'py>(
    python: Python<'py>,
    corners: [[f64; 2]; 4],
    tag_size: f64,
    px: f64,
    py: f64,
    u0: f64,
    v0: f64,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let camera = Camera::from_visp(px, py, u0, v0, None)
        .map_err(|e| PyValueError::new_err(format!("camera: {e}")))?;
    let poses = apriltag::estimate_pose(&corners, tag_size, &camera).map_err(to_py)?;
    poses
        .solutions
        .iter()
        .map(|p| pose_dict(python, p))
        .collect()
}

/// The canonical names of every tag family libapriltag 3.3 ships.
#[pyfunction]
fn families() -> Vec<&'static str> {
    Family::ALL.map(Family::name).to_vec()
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(detect_apriltags, m)?)?;
    m.add_function(wrap_pyfunction!(load_gray, m)?)?;
    m.add_function(wrap_pyfunction!(tag_image, m)?)?;
    m.add_function(wrap_pyfunction!(family_grid, m)?)?;
    m.add_function(wrap_pyfunction!(families, m)?)?;
    m.add_function(wrap_pyfunction!(estimate_tag_pose, m)?)?;
    m.add(
        "LIBAPRILTAG_TO_PIXEL_CENTRE",
        apriltag::LIBAPRILTAG_TO_PIXEL_CENTRE,
    )?;
    Ok(())
}
