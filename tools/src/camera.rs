//! Python bindings: `vigil._core.camera`, the camera models of vigil-vision.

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
    /// as MuJoCo renders it.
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

    /// OpenCV parameters: fx, fy, cx, cy and [k1, k2, p1, p2, k3].
    #[staticmethod]
    fn from_opencv(fx: f64, fy: f64, cx: f64, cy: f64, dist: [f64; 5]) -> PyResult<Self> {
        Camera::from_opencv(fx, fy, cx, cy, dist)
            .map(PyCamera)
            .map_err(to_py)
    }

    /// Pixel of a point in the optical frame; raises ValueError behind the camera.
    fn project(&self, point: [f64; 3]) -> PyResult<[f64; 2]> {
        self.0.project(point).map_err(to_py)
    }

    /// The ray through a pixel as the point at depth 1.
    fn unproject(&self, uv: [f64; 2]) -> [f64; 3] {
        self.0.unproject(uv)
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

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyCamera>()
}
