//! Python bindings: `vigil._core.planner`, planning among obstacles with several landmarks
//! (vigil-planner's `plan` module). The planner is built once per scene; each query answers
//! with the plan as the JSON text of `plan.json`.

use std::time::Duration;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use vigil_planner::plan::{PlanOptions, Planner};
use vigil_planner::scene::Scene;
use vigil_planner::synthesis::Pose;

type Pose3 = (f64, f64, f64);

fn pose(field: &str, p: Pose3) -> PyResult<Pose> {
    if ![p.0, p.1, p.2].iter().all(|v| v.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "{field}: must be finite (x, y, theta), got {p:?}"
        )));
    }
    Ok(Pose::new(p.0, p.1, p.2))
}

/// The roadmaps of one scene, built once; `plan` answers queries on them.
#[pyclass(name = "Planner", module = "vigil._core.planner", frozen)]
pub struct PyPlanner(Planner);

#[pymethods]
impl PyPlanner {
    /// Loads and validates the scene file at `path` and builds its free spaces and roadmaps.
    /// Raises `ValueError` listing every problem of the file.
    #[new]
    fn new(py: Python<'_>, path: &str) -> PyResult<Self> {
        let scene = Scene::from_file(path).map_err(|e| PyValueError::new_err(e.to_string()))?;
        let planner = py
            .detach(|| Planner::new(&scene))
            .map_err(|e| PyValueError::new_err(format!("{path}: {e}")))?;
        Ok(PyPlanner(planner))
    }

    /// The plan from `start` to `goal` (x, y in metres, theta in radians) as the JSON text of
    /// `plan.json`. `seed`, `shortcut_iterations` default to the scene's `[planner]` values,
    /// `time_limit` (seconds) to the planner's. A start or goal that breaks the scene's rules
    /// raises `ValueError`; a query without a path returns status "no_path" with its reason.
    #[pyo3(signature = (start, goal, seed=None, shortcut_iterations=None, time_limit=None))]
    fn plan(
        &self,
        py: Python<'_>,
        start: Pose3,
        goal: Pose3,
        seed: Option<u64>,
        shortcut_iterations: Option<usize>,
        time_limit: Option<f64>,
    ) -> PyResult<String> {
        let (a, b) = (pose("start", start)?, pose("goal", goal)?);
        let mut options = PlanOptions::from_scene(self.0.scene());
        if let Some(s) = seed {
            options.seed = s;
        }
        if let Some(n) = shortcut_iterations {
            options.shortcut_iterations = n;
        }
        if let Some(t) = time_limit {
            if !(t.is_finite() && t > 0.0) {
                return Err(PyValueError::new_err(format!(
                    "time_limit: must be a positive number of seconds, got {t}"
                )));
            }
            options.time_limit = Duration::from_secs_f64(t);
        }
        let plan = py
            .detach(|| self.0.plan(a, b, &options))
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(plan.to_json().to_string())
    }

    /// The scene's `[query]` (start, goal), radians, or None.
    fn scene_query(&self) -> Option<(Pose3, Pose3)> {
        self.0
            .scene_query()
            .map(|(a, b)| ((a.x, a.y, a.theta), (b.x, b.y, b.theta)))
    }

    /// The validated scene as JSON text (as `vigil._core.scene.load_json`).
    fn scene_json(&self) -> PyResult<String> {
        serde_json::to_string(self.0.scene()).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// What was built, for figures: the collision-free set and each landmark's free space and
    /// roadmap, as JSON text.
    fn geometry_json(&self) -> String {
        self.0.geometry_json().to_string()
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyPlanner>()?;
    Ok(())
}
