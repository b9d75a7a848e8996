//! Python bindings: `vigil._core.scene`, the scene format of vigil-planner.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vigil_planner::scene::{FACE_TOLERANCE, Scene};

/// Problems found in the scene file at `path`, one line each as
/// `file:line:column: field: reason`; an empty list when the scene is valid.
#[pyfunction]
fn check(path: &str) -> Vec<String> {
    match Scene::from_file(path) {
        Ok(_) => Vec::new(),
        Err(e) => e.lines(),
    }
}

/// The validated scene at `path` as a JSON string (SI units, radians, world frame).
/// Raises `ValueError` listing every problem when the file is not a valid scene.
#[pyfunction]
fn load_json(path: &str) -> PyResult<String> {
    let scene = Scene::from_file(path).map_err(|e| PyValueError::new_err(e.to_string()))?;
    serde_json::to_string(&scene).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// The obstacle face a landmark at `point` (world x, y, metres) is mounted on, among
/// `polygons` (the obstacles' counter-clockwise vertex lists, as in a validated scene): the
/// nearest boundary edge within `FACE_TOLERANCE` metres, the rule the scene validator resolves
/// a landmark's facing with. `None` for a free-standing landmark, else a dict `obstacle`
/// (index), `edge` (the edge from vertex `edge` to the next), `distance` (metres) and `normal`
/// (heading of the face's outward normal, radians in (−π, π]).
#[pyfunction]
fn mounting<'py>(
    py: Python<'py>,
    point: [f64; 2],
    polygons: Vec<Vec<[f64; 2]>>,
) -> PyResult<Option<Bound<'py, PyDict>>> {
    let Some(m) = vigil_geom::mounting(point, polygons.iter().map(Vec::as_slice)) else {
        return Ok(None);
    };
    let d = PyDict::new(py);
    d.set_item("obstacle", m.obstacle)?;
    d.set_item("edge", m.edge)?;
    d.set_item("distance", m.distance)?;
    d.set_item("normal", m.normal)?;
    Ok(Some(d))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(load_json, m)?)?;
    m.add_function(wrap_pyfunction!(mounting, m)?)?;
    m.add("FACE_TOLERANCE", FACE_TOLERANCE)?;
    Ok(())
}
