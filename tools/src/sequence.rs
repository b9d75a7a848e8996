//! Python bindings: `vigil._core.sequence`, recorded image sequences of vigil-vision.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use vigil_vision::sequence::Sequence;

use crate::camera::PyCamera;

fn to_dict<'py>(py: Python<'py>, seq: &Sequence) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("source", &seq.source)?;
    d.set_item("camera", seq.camera.map(PyCamera))?;
    let frames = PyList::empty(py);
    for f in &seq.frames {
        let fd = PyDict::new(py);
        fd.set_item("index", f.index)?;
        fd.set_item("path", f.path.to_string_lossy())?;
        fd.set_item("stamp", f.stamp)?;
        fd.set_item("ground_truth", f.ground_truth)?;
        frames.append(fd)?;
    }
    d.set_item("frames", frames)?;
    Ok(d)
}

/// Opens a folder, a `%0Nd` pattern or a glob of images: a dict `{source, camera (Camera or
/// None), frames: [{index, path, stamp, ground_truth}]}`. `camera` (a file) overrides a camera
/// file found beside the images. Raises ValueError naming the file and the reason.
#[pyfunction]
#[pyo3(signature = (spec, camera = None))]
fn open<'py>(
    py: Python<'py>,
    spec: &str,
    camera: Option<std::path::PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let err = |e: vigil_vision::VisionError| PyValueError::new_err(e.to_string());
    let mut seq = Sequence::open(spec).map_err(err)?;
    if let Some(c) = camera {
        seq = seq.with_camera_file(c).map_err(err)?;
    }
    to_dict(py, &seq)
}

/// ViSP's `mbt/cube` sequence with its camera.
#[pyfunction]
fn visp_mbt_cube(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let seq = Sequence::visp_mbt_cube().map_err(|e| PyValueError::new_err(e.to_string()))?;
    to_dict(py, &seq)
}

/// ViSP's `mbt-depth/Castle-simu` sequence with its camera and ground-truth poses.
#[pyfunction]
fn visp_castle_simu(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let seq = Sequence::visp_castle_simu().map_err(|e| PyValueError::new_err(e.to_string()))?;
    to_dict(py, &seq)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(open, m)?)?;
    m.add_function(wrap_pyfunction!(visp_mbt_cube, m)?)?;
    m.add_function(wrap_pyfunction!(visp_castle_simu, m)?)?;
    Ok(())
}
