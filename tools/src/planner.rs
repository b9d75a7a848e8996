//! Python bindings: `vigil._core.planner`, planning among obstacles with several landmarks
//! (vigil-planner's `plan` module). The planner is built once per scene; each query answers
//! with a typed `Plan` (its path, samples, gaze schedule and footprints), whose `to_json()` is
//! the document `plan.json` holds.

use std::sync::OnceLock;
use std::time::Duration;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::Value;
use vigil_planner::plan::{Plan, PlanOptions, Planner, Status};
use vigil_planner::scene::Scene;
use vigil_planner::synthesis::Pose;

use crate::geom::PyFootprint;
use crate::pyjson;
use crate::scene::PyScene;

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

    /// The plan from `start` to `goal` (x, y in metres, theta in radians). `seed`,
    /// `shortcut_iterations` default to the scene's `[planner]` values, `time_limit` (seconds)
    /// to the planner's. A start or goal that breaks the scene's rules raises `ValueError`; a
    /// query without a path gives a plan with `ok` False and its `reason`.
    #[pyo3(signature = (start, goal, seed=None, shortcut_iterations=None, time_limit=None))]
    fn plan(
        &self,
        py: Python<'_>,
        start: Pose3,
        goal: Pose3,
        seed: Option<u64>,
        shortcut_iterations: Option<usize>,
        time_limit: Option<f64>,
    ) -> PyResult<PyPlan> {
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
        Ok(PyPlan {
            plan,
            json: OnceLock::new(),
        })
    }

    /// The scene's `[query]` (start, goal), radians, or None.
    fn scene_query(&self) -> Option<(Pose3, Pose3)> {
        self.0
            .scene_query()
            .map(|(a, b)| ((a.x, a.y, a.theta), (b.x, b.y, b.theta)))
    }

    /// The validated scene the planner was built for.
    #[getter]
    fn scene(&self) -> PyScene {
        PyScene(self.0.scene().clone())
    }

    /// What was built, for figures: the collision-free set and each landmark's free space and
    /// roadmap, as JSON text.
    fn geometry_json(&self) -> String {
        self.0.geometry_json().to_string()
    }
}

/// One answer of `Planner.plan`: the path (`segments`), its `samples`, the gaze schedule
/// (`gaze`, `switches()`), the `footprints` and the statistics; `to_json()` is the document
/// `vigil plan` writes (`docs/planner.md`). Without a path, `ok` is False, `reason` says why
/// and `cost`, `length`, `backward_fraction` are None.
#[pyclass(name = "Plan", module = "vigil._core.planner", frozen)]
pub struct PyPlan {
    plan: Plan,
    json: OnceLock<Value>,
}

impl PyPlan {
    fn json(&self) -> &Value {
        self.json.get_or_init(|| self.plan.to_json())
    }

    fn name(&self, k: usize) -> String {
        self.plan.landmark_names[k].clone()
    }

    fn when_ok(&self, v: f64) -> Option<f64> {
        (self.plan.status == Status::Ok).then_some(v)
    }
}

#[pymethods]
impl PyPlan {
    /// Whether a path was found (`status == "ok"`).
    #[getter]
    fn ok(&self) -> bool {
        self.plan.status == Status::Ok
    }

    /// `"ok"` or `"no_path"`.
    #[getter]
    fn status(&self) -> &'static str {
        if self.ok() { "ok" } else { "no_path" }
    }

    /// Why there is no path (None when there is one).
    #[getter]
    fn reason(&self) -> Option<String> {
        match &self.plan.status {
            Status::Ok => None,
            Status::NoPath { reason } => Some(reason.clone()),
        }
    }

    /// Σ length × (Q when backward), metres.
    #[getter]
    fn cost(&self) -> Option<f64> {
        self.when_ok(self.plan.cost)
    }

    /// Distance travelled, metres.
    #[getter]
    fn length(&self) -> Option<f64> {
        self.when_ok(self.plan.length)
    }

    /// Backward length / length.
    #[getter]
    fn backward_fraction(&self) -> Option<f64> {
        self.when_ok(self.plan.backward_fraction)
    }

    /// The landmarks' names, scene order.
    #[getter]
    fn landmarks(&self) -> Vec<String> {
        self.plan.landmark_names.clone()
    }

    /// The primitives of the path, start to goal.
    #[getter]
    fn segments(&self) -> Vec<PlanSegment> {
        self.plan
            .pieces
            .iter()
            .map(|p| {
                let s = &p.segment;
                PlanSegment {
                    primitive: p.primitive(),
                    direction: p.direction(),
                    landmark: self.name(p.landmark),
                    length: s.length,
                    start: (s.start.x, s.start.y, s.start.theta),
                    end: (s.end.x, s.end.y, s.end.theta),
                }
            })
            .collect()
    }

    /// The path sampled every centimetre and degree at most, start to goal (`plan.json`'s
    /// `samples`).
    #[getter]
    fn samples(&self, py: Python<'_>) -> Vec<PlanSample> {
        py.detach(|| self.plan.samples())
            .into_iter()
            .map(|(s, k)| PlanSample {
                x: s.x,
                y: s.y,
                theta: s.theta,
                phi: s.phi,
                landmark: self.name(k),
                direction: s.dir,
            })
            .collect()
    }

    /// The landmark schedule: which landmark is looked at over which stretch of travelled
    /// length, consecutive intervals from 0 to `length`.
    #[getter]
    fn gaze(&self) -> Vec<GazeInterval> {
        self.plan
            .gaze
            .iter()
            .map(|g| GazeInterval {
                s_from: g.s_from,
                s_to: g.s_to,
                landmark: self.name(g.landmark),
            })
            .collect()
    }

    /// Where the guiding landmark changes: the start of the first segment guided by the next.
    fn switches(&self) -> Vec<Switch> {
        self.plan
            .pieces
            .windows(2)
            .filter(|w| w[0].landmark != w[1].landmark)
            .map(|w| Switch {
                x: w[1].segment.start.x,
                y: w[1].segment.start.y,
                from_landmark: self.name(w[0].landmark),
                to_landmark: self.name(w[1].landmark),
            })
            .collect()
    }

    /// The footprints along the path (vigil-planner's generator), in stepping order.
    #[getter]
    fn footprints(&self) -> Vec<PyFootprint> {
        self.plan
            .footprints
            .iter()
            .copied()
            .map(PyFootprint)
            .collect()
    }

    /// The planner's statistics and times (`plan.json`'s `stats`).
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        pyjson::to_py(py, &self.json()["stats"])
    }

    /// The plan as the JSON document `vigil plan` writes (a new dict at each call).
    fn to_json<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        Ok(pyjson::to_py(py, self.json())?.cast_into::<PyDict>()?)
    }

    fn __repr__(&self) -> String {
        match &self.plan.status {
            Status::Ok => format!(
                "Plan(ok, cost={:.3} m, length={:.3} m, segments={}, switches={})",
                self.plan.cost,
                self.plan.length,
                self.plan.pieces.len(),
                self.plan.stats.switches
            ),
            Status::NoPath { reason } => format!("Plan(no_path: {reason})"),
        }
    }
}

/// One primitive of a plan: `primitive` (`"spiral+"`, `"spiral-"`, `"line"`, `"rotation"`),
/// `direction` (+1, −1, 0 rotating), the guiding `landmark`, `length` (metres) and the `start`
/// and `end` poses (x, y, theta).
#[pyclass(module = "vigil._core.planner", frozen, get_all)]
pub struct PlanSegment {
    primitive: &'static str,
    direction: i8,
    landmark: String,
    length: f64,
    start: (f64, f64, f64),
    end: (f64, f64, f64),
}

#[pymethods]
impl PlanSegment {
    fn __repr__(&self) -> String {
        format!(
            "PlanSegment({}, direction={}, landmark={:?}, length={:.3})",
            self.primitive, self.direction, self.landmark, self.length
        )
    }
}

/// One sample of a plan's path: pose (`x`, `y` metres, `theta` radians), the guiding
/// `landmark` and its bearing `phi` (radians, robot frame), `direction` (+1, −1, 0).
#[pyclass(module = "vigil._core.planner", frozen, get_all)]
pub struct PlanSample {
    x: f64,
    y: f64,
    theta: f64,
    phi: f64,
    landmark: String,
    direction: i8,
}

#[pymethods]
impl PlanSample {
    fn __repr__(&self) -> String {
        format!(
            "PlanSample(x={:.4}, y={:.4}, theta={:.4}, phi={:.4}, landmark={:?}, direction={})",
            self.x, self.y, self.theta, self.phi, self.landmark, self.direction
        )
    }
}

/// `landmark` is looked at while the travelled length goes from `s_from` to `s_to` (metres).
#[pyclass(module = "vigil._core.planner", frozen, get_all)]
pub struct GazeInterval {
    s_from: f64,
    s_to: f64,
    landmark: String,
}

#[pymethods]
impl GazeInterval {
    fn __repr__(&self) -> String {
        format!(
            "GazeInterval({:.3}..{:.3} m, landmark={:?})",
            self.s_from, self.s_to, self.landmark
        )
    }
}

/// A change of guiding landmark at (`x`, `y`), from `from_landmark` to `to_landmark`.
#[pyclass(module = "vigil._core.planner", frozen, get_all)]
pub struct Switch {
    x: f64,
    y: f64,
    from_landmark: String,
    to_landmark: String,
}

#[pymethods]
impl Switch {
    fn __repr__(&self) -> String {
        format!(
            "Switch(x={:.3}, y={:.3}, {:?} -> {:?})",
            self.x, self.y, self.from_landmark, self.to_landmark
        )
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyPlanner>()?;
    m.add_class::<PyPlan>()?;
    m.add_class::<PlanSegment>()?;
    m.add_class::<PlanSample>()?;
    m.add_class::<GazeInterval>()?;
    m.add_class::<Switch>()?;
    Ok(())
}
