//! Python bindings: `vigil._core.camera`, the camera models of vigil-vision.

use numpy::ndarray::{Array1, Array2, ArrayViewD};
use numpy::{IntoPyArray, PyReadonlyArrayDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vigil_vision::VisionError;
use vigil_vision::camera::{Camera, Distortion};

pub fn to_py(err: VisionError) -> PyErr {
    PyValueError::new_err(err.to_string())
}

/// A calibrated pinhole camera (pixels: u right, v down, pixel (0, 0) the centre of the
/// top-left pixel; optical frame x right, y down, z forward, metres).
#[pyclass(name = "Camera", module = "vigil._core.camera", frozen)]
#[derive(Clone)]
pub struct PyCamera(pub Camera);

#[pymethods]
impl PyCamera {
    /// Loads a ViSP XML file (tracker settings or vpXmlParserCamera layout; `name` selects a
    /// camera) or, by extension `.yml`/`.yaml`, an OpenCV calibration file.
    #[staticmethod]
    #[pyo3(signature = (path, name = None))]
    fn load(path: std::path::PathBuf, name: Option<&str>) -> PyResult<Self> {
        Camera::from_file(&path, name).map(PyCamera).map_err(to_py)
    }

    /// An ideal camera of `width × height` pixels with vertical field of view `fovy` (radians),
    /// as MuJoCo renders it: square pixels, principal point at the image centre in the
    /// pixel-centre convention (`u0 = width/2 − 0.5`). The one fovy → intrinsics conversion.
    #[staticmethod]
    fn from_fovy(width: u32, height: u32, fovy: f64) -> PyResult<Self> {
        Camera::from_fovy(width, height, fovy)
            .map(PyCamera)
            .map_err(to_py)
    }

    /// ViSP parameters; `kud_kdu` adds ViSP's radial distortion.
    #[staticmethod]
    #[pyo3(signature = (px, py, u0, v0, kud_kdu = None))]
    fn from_visp(
        px: f64,
        py: f64,
        u0: f64,
        v0: f64,
        kud_kdu: Option<(f64, f64)>,
    ) -> PyResult<Self> {
        Camera::from_visp(px, py, u0, v0, kud_kdu)
            .map(PyCamera)
            .map_err(to_py)
    }

    /// OpenCV parameters: fx, fy, cx, cy and [k1, k2, p1, p2, k3] (ROS's plumb_bob), and the
    /// image `size` `(width, height)` when known.
    #[staticmethod]
    #[pyo3(signature = (fx, fy, cx, cy, dist, size = None))]
    fn from_opencv(
        fx: f64,
        fy: f64,
        cx: f64,
        cy: f64,
        dist: [f64; 5],
        size: Option<(u32, u32)>,
    ) -> PyResult<Self> {
        let mut cam = Camera::from_opencv(fx, fy, cx, cy, dist).map_err(to_py)?;
        if let Some((w, h)) = size {
            cam = Camera::new(Some([w, h]), cam.px, cam.py, cam.u0, cam.v0, cam.distortion)
                .map_err(to_py)?;
        }
        Ok(PyCamera(cam))
    }

    /// The same camera without distortion (the camera of undistorted images).
    fn undistorted(&self) -> Self {
        PyCamera(self.0.undistorted())
    }

    /// Pixels of points in the optical frame (x right, y down, z forward, metres), with the
    /// camera's distortion: `points` of shape (N, 3) gives (N, 2), one point (3,) gives (2,).
    /// Raises `ValueError` for another shape, a non-finite coordinate or a point not in front of
    /// the camera (z ≤ 0), naming its index.
    fn project<'py>(
        &self,
        py: Python<'py>,
        points: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let array = float_array(points, "points")?;
        let (rows, single) = rows_of(&array.as_array(), 3, "points")?;
        let mut out = Array2::<f64>::zeros((rows.len(), 2));
        for (k, p) in rows.iter().enumerate() {
            let uv = self
                .0
                .project([p[0], p[1], p[2]])
                .map_err(|e| PyValueError::new_err(format!("points[{k}]: {e}")))?;
            out[[k, 0]] = uv[0];
            out[[k, 1]] = uv[1];
        }
        Ok(shaped(py, out, single))
    }

    /// The rays through pixels (u right, v down, pixel (0, 0) the centre of the top-left pixel),
    /// distortion removed, as the points at depth z = 1 in the optical frame: `pixels` of shape
    /// (N, 2) gives (N, 3), one pixel (2,) gives (3,). Raises `ValueError` for another shape or a
    /// non-finite coordinate, naming its index.
    fn unproject<'py>(
        &self,
        py: Python<'py>,
        pixels: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let array = float_array(pixels, "pixels")?;
        let (rows, single) = rows_of(&array.as_array(), 2, "pixels")?;
        let mut out = Array2::<f64>::zeros((rows.len(), 3));
        for (k, uv) in rows.iter().enumerate() {
            let ray = self.0.unproject([uv[0], uv[1]]);
            for c in 0..3 {
                out[[k, c]] = ray[c];
            }
        }
        Ok(shaped(py, out, single))
    }

    /// Image size `(width, height)` in pixels, or None when the calibration does not record it.
    #[getter]
    fn size(&self) -> Option<(u32, u32)> {
        self.0.size.map(|[w, h]| (w, h))
    }

    /// The 3×3 camera matrix, row-major.
    fn matrix(&self) -> [[f64; 3]; 3] {
        self.0.matrix()
    }

    /// The parameters as a dict (ViSP names; `distortion` is None, `{"kud", "kdu"}` or
    /// `{"k1", "k2", "p1", "p2", "k3"}`).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let c = &self.0;
        d.set_item("width", c.size.map(|s| s[0]))?;
        d.set_item("height", c.size.map(|s| s[1]))?;
        d.set_item("px", c.px)?;
        d.set_item("py", c.py)?;
        d.set_item("u0", c.u0)?;
        d.set_item("v0", c.v0)?;
        let dist = PyDict::new(py);
        match c.distortion {
            Distortion::None => d.set_item("distortion", py.None())?,
            Distortion::Visp { kud, kdu } => {
                dist.set_item("kud", kud)?;
                dist.set_item("kdu", kdu)?;
                d.set_item("distortion", dist)?;
            }
            Distortion::OpenCv { k1, k2, p1, p2, k3 } => {
                for (k, v) in [("k1", k1), ("k2", k2), ("p1", p1), ("p2", p2), ("k3", k3)] {
                    dist.set_item(k, v)?;
                }
                d.set_item("distortion", dist)?;
            }
        }
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let c = &self.0;
        format!(
            "Camera(px={}, py={}, u0={}, v0={}, size={:?}, distortion={:?})",
            c.px, c.py, c.u0, c.v0, c.size, c.distortion
        )
    }
}

/// `value` as a float64 NumPy array (lists and other sequences are converted).
fn float_array<'py>(
    value: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<PyReadonlyArrayDyn<'py, f64>> {
    let py = value.py();
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", "float64")?;
    let converted = py
        .import("numpy")?
        .call_method("asarray", (value,), Some(&kwargs))
        .map_err(|e| PyValueError::new_err(format!("{name}: not an array of numbers ({e})")))?;
    let array: PyReadonlyArrayDyn<'py, f64> = converted.extract()?;
    Ok(array)
}

/// The rows of an (N, `width`) or (`width`,) array, checked finite; `true` for a single row.
fn rows_of(
    array: &ArrayViewD<'_, f64>,
    width: usize,
    name: &str,
) -> PyResult<(Vec<Vec<f64>>, bool)> {
    let shape = array.shape();
    // `iter` walks the array in logical (row-major) order whatever its memory layout.
    let flat: Vec<f64> = array.iter().copied().collect();
    let rows: Vec<Vec<f64>> = flat.chunks(width).map(<[f64]>::to_vec).collect();
    let single = match shape {
        [w] if *w == width => true,
        [_, w] if *w == width => false,
        _ => {
            return Err(PyValueError::new_err(format!(
                "{name}: expected shape (N, {width}) or ({width},), got {shape:?}"
            )));
        }
    };
    if let Some(k) = rows.iter().position(|r| r.iter().any(|v| !v.is_finite())) {
        return Err(PyValueError::new_err(format!(
            "{name}[{k}]: non-finite coordinate {:?}",
            rows[k]
        )));
    }
    Ok((rows, single))
}

/// `out` as a NumPy array, its one row alone when the input was a single point.
fn shaped<'py>(py: Python<'py>, out: Array2<f64>, single: bool) -> Bound<'py, PyAny> {
    if single {
        Array1::from_iter(out.row(0).iter().copied())
            .into_pyarray(py)
            .into_any()
    } else {
        out.into_pyarray(py).into_any()
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyCamera>()
}
