//! Python bindings: `vigil._core.visp`, the ViSP bridge (vigil-visp): the model-based tracker,
//! `vpDetectorAprilTag` and one step of `vpServo` on point features.

use std::path::Path;
use std::sync::Mutex;

use nalgebra::Isometry3;
use numpy::ndarray::{Array2, Array3};
use numpy::{PyArray2, PyArray3, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vigil_vision::GrayView;
use vigil_vision::apriltag::Family;
use vigil_visp::{Error, Features, InteractionMatrix, MbtTracker, PointCorrespondence, ServoPoint};

fn to_py(e: Error) -> PyErr {
    match e {
        Error::Io { .. } => PyOSError::new_err(e.to_string()),
        Error::Visp { .. } => PyRuntimeError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// Runs `f` on a view of a 2-D uint8 numpy array (rows = image rows), copying it first only
/// when its rows are not contiguous.
fn with_gray<T>(
    image: &PyReadonlyArray2<'_, u8>,
    f: impl FnOnce(GrayView<'_>) -> vigil_visp::Result<T>,
) -> PyResult<T> {
    let [height, width] = [image.shape()[0], image.shape()[1]];
    let dims = |n: usize, what: &str| {
        u32::try_from(n).map_err(|_| PyValueError::new_err(format!("image {what} {n} too large")))
    };
    let (w, h) = (dims(width, "width")?, dims(height, "height")?);
    let view = image.as_array();
    let owned;
    let pixels = match view.as_slice() {
        Some(pixels) => pixels,
        None => {
            owned = view
                .as_standard_layout()
                .into_owned()
                .into_raw_vec_and_offset()
                .0;
            &owned
        }
    };
    let gray = GrayView::new(pixels, w, h, w).map_err(|e| PyValueError::new_err(e.to_string()))?;
    f(gray).map_err(to_py)
}

pub(crate) fn transform_from_array(
    array: &PyReadonlyArray2<'_, f64>,
    name: &str,
) -> PyResult<Isometry3<f64>> {
    if array.shape() != [4, 4] {
        return Err(PyValueError::new_err(format!(
            "{name} must be a 4x4 array, got shape {:?}",
            array.shape()
        )));
    }
    let a = array.as_array();
    let rows = std::array::from_fn(|r| std::array::from_fn(|c| a[[r, c]]));
    vigil_vision::isometry_from_rows(&rows)
        .map_err(|e| PyValueError::new_err(format!("{name}: {e}")))
}

fn transform_to_array<'py>(py: Python<'py>, t: &Isometry3<f64>) -> Bound<'py, PyArray2<f64>> {
    let rows = vigil_vision::rows_from_isometry(t);
    PyArray2::from_owned_array(py, Array2::from_shape_fn((4, 4), |(r, c)| rows[r][c]))
}

/// How the next frame initialises the tracker, when no image was given to an init method.
enum PendingInit {
    Pose(Isometry3<f64>),
    Points(Vec<PointCorrespondence>),
}

struct State {
    tracker: MbtTracker,
    pending: Option<PendingInit>,
}

/// ViSP's model-based tracker (`vpMbGenericTracker`) for one CAD-modelled object.
///
/// `ModelTracker(settings, model, klt=True)`: `settings` is a ViSP tracker XML (moving edges,
/// KLT, camera intrinsics, clipping), `model` a `.cao` file (object frame, metres); `klt` adds
/// KLT points to the moving edges. Initialise with `init_from_pose_file`, `init_from_pose` or
/// `init_from_points` (on the given image, or on the next image passed to `track`), then call
/// `track(image)` per frame: it returns `{"cMo": 4x4 (object → camera optical frame, metres),
/// "projection_error": degrees, "lost": bool, "failure": ViSP's message or None}`.
#[pyclass(module = "vigil._core.visp")]
struct ModelTracker {
    state: Mutex<State>,
}

impl ModelTracker {
    fn state(&self) -> std::sync::MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    fn init(&self, init: PendingInit, image: Option<PyReadonlyArray2<'_, u8>>) -> PyResult<()> {
        let mut state = self.state();
        match image {
            None => {
                state.pending = Some(init);
                Ok(())
            }
            Some(image) => {
                state.pending = None;
                with_gray(&image, |gray| apply(&mut state.tracker, &init, gray))
            }
        }
    }
}

fn apply(
    tracker: &mut MbtTracker,
    init: &PendingInit,
    gray: GrayView<'_>,
) -> vigil_visp::Result<()> {
    match init {
        PendingInit::Pose(c_m_o) => tracker.init_from_pose(gray, c_m_o),
        PendingInit::Points(points) => tracker.init_from_points(gray, points).map(|_| ()),
    }
}

#[pymethods]
impl ModelTracker {
    #[new]
    #[pyo3(signature = (settings, model, klt = true))]
    fn new(settings: &str, model: &str, klt: bool) -> PyResult<Self> {
        let features = if klt {
            Features::EdgesAndKlt
        } else {
            Features::Edges
        };
        let tracker =
            MbtTracker::new(Path::new(settings), Path::new(model), features).map_err(to_py)?;
        Ok(Self {
            state: Mutex::new(State {
                tracker,
                pending: None,
            }),
        })
    }

    /// Initialises at the pose in a ViSP pose file (`tx ty tz θux θuy θuz`, metres and
    /// radians, e.g. `mbt/cube.0.pos`), on `image` or else on the next tracked frame.
    #[pyo3(signature = (path, image = None))]
    fn init_from_pose_file(
        &self,
        path: &str,
        image: Option<PyReadonlyArray2<'_, u8>>,
    ) -> PyResult<()> {
        let c_m_o = vigil_visp::read_pose_file(Path::new(path)).map_err(to_py)?;
        self.init(PendingInit::Pose(c_m_o), image)
    }

    /// Initialises at `cMo` (4x4, object → camera, metres), on `image` or else on the next
    /// tracked frame.
    #[pyo3(signature = (c_mo, image = None))]
    fn init_from_pose(
        &self,
        c_mo: PyReadonlyArray2<'_, f64>,
        image: Option<PyReadonlyArray2<'_, u8>>,
    ) -> PyResult<()> {
        let c_m_o = transform_from_array(&c_mo, "cMo")?;
        self.init(PendingInit::Pose(c_m_o), image)
    }

    /// Initialises from N ≥ 4 correspondences: `pixels` (N x 2, u v) and `points` (N x 3,
    /// object frame, metres); the pose comes from ViSP's vpPose. On `image` or else on the next
    /// tracked frame.
    #[pyo3(signature = (pixels, points, image = None))]
    fn init_from_points(
        &self,
        pixels: PyReadonlyArray2<'_, f64>,
        points: PyReadonlyArray2<'_, f64>,
        image: Option<PyReadonlyArray2<'_, u8>>,
    ) -> PyResult<()> {
        let n = pixels.shape()[0];
        if pixels.shape() != [n, 2] || points.shape() != [n, 3] {
            return Err(PyValueError::new_err(format!(
                "pixels must be N x 2 and points N x 3, got {:?} and {:?}",
                pixels.shape(),
                points.shape()
            )));
        }
        let (p2, p3) = (pixels.as_array(), points.as_array());
        let correspondences = (0..n)
            .map(|k| PointCorrespondence {
                pixel: [p2[[k, 0]], p2[[k, 1]]],
                object: [p3[[k, 0]], p3[[k, 1]], p3[[k, 2]]],
            })
            .collect();
        self.init(PendingInit::Points(correspondences), image)
    }

    /// Tracks the object in `image` (2-D uint8, the same size as the initialisation image).
    fn track<'py>(
        &self,
        py: Python<'py>,
        image: PyReadonlyArray2<'py, u8>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let mut state = self.state();
        let State { tracker, pending } = &mut *state;
        let result = with_gray(&image, |gray| {
            if let Some(init) = pending.take() {
                apply(tracker, &init, gray)?;
            }
            tracker.track(gray)
        })?;
        let dict = PyDict::new(py);
        dict.set_item("cMo", transform_to_array(py, &result.c_m_o))?;
        dict.set_item("projection_error", result.projection_error)?;
        dict.set_item("lost", result.lost)?;
        dict.set_item("failure", result.failure)?;
        Ok(dict)
    }

    /// The current pose cMo (4x4, object → camera, metres).
    fn pose<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        transform_to_array(py, &self.state().tracker.pose())
    }

    /// The camera intrinsics from the settings file: `{"px", "py", "u0", "v0"}`, pixels.
    fn intrinsics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let i = self.state().tracker.intrinsics();
        let dict = PyDict::new(py);
        for (key, value) in [("px", i.px), ("py", i.py), ("u0", i.u0), ("v0", i.v0)] {
            dict.set_item(key, value)?;
        }
        Ok(dict)
    }

    /// Projection error (degrees) above which a frame is reported lost.
    #[getter]
    fn lost_threshold(&self) -> f64 {
        self.state().tracker.lost_threshold()
    }

    #[setter]
    fn set_lost_threshold(&self, degrees: f64) -> PyResult<()> {
        self.state()
            .tracker
            .set_lost_threshold(degrees)
            .map_err(to_py)
    }
}

/// The segments of a `.cao` CAD model as ViSP's tracker parses it: an (N, 2, 3) float array,
/// segment k from `[k, 0]` to `[k, 1]` in the object frame (metres): every 3-D line of the
/// model and every side of its polygonal faces, each once (cylinders and circles are not
/// included). Raises `OSError` for a missing file, `ValueError` for one ViSP cannot load.
#[pyfunction]
fn model_lines<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let lines = vigil_visp::model_lines(&path).map_err(to_py)?;
    let array = Array3::from_shape_fn((lines.len(), 2, 3), |(k, e, c)| lines[k][e][c]);
    Ok(PyArray3::from_owned_array(py, array))
}

/// Detects AprilTags with ViSP's `vpDetectorAprilTag` (one thread) in `image` (2-D uint8):
/// a list of `{"id": int, "corners": 4x2 array of (u, v) pixels in libapriltag's order and
/// vigil's pixel-centre convention}`. Raises `ValueError` for a family ViSP does not decode.
#[pyfunction]
#[pyo3(signature = (image, family = "tag36h11", decimate = 1.0))]
fn detect_apriltags_visp<'py>(
    py: Python<'py>,
    image: PyReadonlyArray2<'py, u8>,
    family: &str,
    decimate: f32,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let family: Family = family
        .parse()
        .map_err(|e: vigil_vision::VisionError| PyValueError::new_err(e.to_string()))?;
    let tags = with_gray(&image, |gray| {
        vigil_visp::detect_apriltags_visp(gray, family, decimate)
    })?;
    tags.iter()
        .map(|tag| {
            let dict = PyDict::new(py);
            dict.set_item("id", tag.id)?;
            let corners = Array2::from_shape_fn((4, 2), |(k, c)| tag.corners[k][c]);
            dict.set_item("corners", PyArray2::from_owned_array(py, corners))?;
            Ok(dict)
        })
        .collect()
}

fn servo_points(array: &PyReadonlyArray2<'_, f64>, name: &str) -> PyResult<Vec<ServoPoint>> {
    let n = array.shape()[0];
    if array.shape() != [n, 3] {
        return Err(PyValueError::new_err(format!(
            "{name} must be N x 3 (x, y, Z), got shape {:?}",
            array.shape()
        )));
    }
    let a = array.as_array();
    Ok((0..n)
        .map(|k| ServoPoint {
            x: a[[k, 0]],
            y: a[[k, 1]],
            z: a[[k, 2]],
        })
        .collect())
}

/// One step of ViSP's `vpServo` (eye-in-hand, pseudo-inverse) on point features.
///
/// `current` and `desired` are N x 3 arrays of (x, y, Z): normalised image coordinates and
/// depth in metres, camera frame. `interaction` is "current", "desired" or "mean" (how L is
/// formed), `gain` λ in 1/s. Returns `{"velocity": (vx, vy, vz, wx, wy, wz) in m/s and rad/s,
/// camera frame, "error": s − s* (2N), "interaction": L (2N x 6)}`.
#[pyfunction]
#[pyo3(signature = (current, desired, interaction = "current", gain = 0.5))]
fn servo_control_law<'py>(
    py: Python<'py>,
    current: PyReadonlyArray2<'py, f64>,
    desired: PyReadonlyArray2<'py, f64>,
    interaction: &str,
    gain: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let kind = match interaction {
        "current" => InteractionMatrix::Current,
        "desired" => InteractionMatrix::Desired,
        "mean" => InteractionMatrix::Mean,
        _ => {
            return Err(PyValueError::new_err(format!(
                "interaction {interaction:?} is not one of \"current\", \"desired\", \"mean\""
            )));
        }
    };
    let step = vigil_visp::servo_control_law(
        &servo_points(&current, "current")?,
        &servo_points(&desired, "desired")?,
        kind,
        gain,
    )
    .map_err(to_py)?;
    let rows = step.error.len();
    let dict = PyDict::new(py);
    dict.set_item("velocity", step.velocity.to_vec())?;
    dict.set_item("error", step.error)?;
    let l = Array2::from_shape_vec((rows, 6), step.interaction)
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    dict.set_item("interaction", PyArray2::from_owned_array(py, l))?;
    Ok(dict)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<ModelTracker>()?;
    m.add_function(wrap_pyfunction!(detect_apriltags_visp, m)?)?;
    m.add_function(wrap_pyfunction!(model_lines, m)?)?;
    m.add_function(wrap_pyfunction!(servo_control_law, m)?)?;
    m.add(
        "DEFAULT_LOST_THRESHOLD_DEG",
        vigil_visp::DEFAULT_LOST_THRESHOLD_DEG,
    )?;
    Ok(())
}
