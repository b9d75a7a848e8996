//! Python bindings: `vigil._core.scene`, the scene format of vigil-planner.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use vigil_planner::scene::Scene;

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

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(load_json, m)?)?;
    Ok(())
}
