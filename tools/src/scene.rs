//! Python bindings: `vigil._core.scene`, the scene format of vigil-planner: the validated
//! `Scene` with typed accessors (its robot, planner parameters, landmarks, obstacles, query)
//! and its document form (`to_dict`).

use pyo3::exceptions::{PyKeyError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vigil_planner::scene::{FACE_TOLERANCE, LandmarkKind, Scene};

type Pose3 = (f64, f64, f64);

/// A validated scene (SI units, radians, world frame; `docs/scene-format.md`).
#[pyclass(name = "Scene", module = "vigil._core.scene", frozen)]
pub struct PyScene(pub Scene);

#[pymethods]
impl PyScene {
    /// Reads and validates the scene file at `path`; raises `ValueError` listing every
    /// problem as `file:line:column: field: reason`.
    #[staticmethod]
    fn load(path: &str) -> PyResult<Self> {
        Scene::from_file(path)
            .map(PyScene)
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// The file the scene was read from.
    #[getter]
    fn source(&self) -> String {
        self.0.source.display().to_string()
    }

    /// The walkable rectangle, ((x_min, y_min), (x_max, y_max)), metres.
    #[getter]
    fn bounds(&self) -> ((f64, f64), (f64, f64)) {
        let b = &self.0.bounds;
        ((b.min[0], b.min[1]), (b.max[0], b.max[1]))
    }

    /// The reduced model (`[robot]`).
    #[getter]
    fn robot(&self) -> Robot {
        let r = &self.0.robot;
        Robot {
            radius: r.radius,
            fov: r.fov,
            range: r.range,
            step_length: r.step_length,
            step_width: r.step_width,
            camera_offset: r.camera.offset,
            detection: r.camera.detection.map(|d| (d.focal_px, d.min_px)),
        }
    }

    /// The planner's parameters (`[planner]`).
    #[getter]
    fn planner(&self) -> PlannerParams {
        let p = &self.0.planner;
        PlannerParams {
            q_backward: p.q_backward,
            mu: p.mu,
            gamma: p.gamma,
            shortcut_iterations: p.shortcut_iterations,
            seed: p.seed,
        }
    }

    /// The landmarks, scene order.
    #[getter]
    fn landmarks(&self) -> Vec<Landmark> {
        self.0.landmarks.iter().map(Landmark::of).collect()
    }

    /// The landmarks' names, scene order.
    #[getter]
    fn landmark_names(&self) -> Vec<String> {
        self.0.landmarks.iter().map(|l| l.name.clone()).collect()
    }

    /// The obstacles (counter-clockwise polygons with a height).
    #[getter]
    fn obstacles(&self) -> Vec<Obstacle> {
        self.0
            .obstacles
            .iter()
            .map(|o| Obstacle {
                polygon: o.polygon.iter().map(|p| (p[0], p[1])).collect(),
                height: o.height,
            })
            .collect()
    }

    /// The `[query]` (start, goal) as (x, y, theta) poses, radians, or None.
    #[getter]
    fn query(&self) -> Option<(Pose3, Pose3)> {
        let p = |v: [f64; 3]| (v[0], v[1], v[2]);
        self.0.query.map(|q| (p(q.start), p(q.goal)))
    }

    /// The scene as its JSON document (a new dict at each call, keys in the order of the
    /// Rust types' fields): the form a scene is written out in.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let text =
            serde_json::to_string(&self.0).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(py
            .import("json")?
            .call_method1("loads", (text,))?
            .cast_into::<PyDict>()?)
    }

    /// `scene[key]` is `scene.to_dict()[key]`, for code written against the document (as
    /// are `get`, `keys` and `in`).
    fn __getitem__<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        self.to_dict(py)?
            .get_item(key)?
            .ok_or_else(|| PyKeyError::new_err(key.to_string()))
    }

    /// `scene.to_dict().get(key, default)`.
    #[pyo3(signature = (key, default=None))]
    fn get<'py>(
        &self,
        py: Python<'py>,
        key: &str,
        default: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        Ok(match self.to_dict(py)?.get_item(key)? {
            Some(v) => v,
            None => default.unwrap_or_else(|| py.None().into_bound(py)),
        })
    }

    /// The document's keys.
    fn keys(&self, py: Python<'_>) -> PyResult<Vec<String>> {
        self.to_dict(py)?.keys().extract()
    }

    fn __contains__(&self, py: Python<'_>, key: &str) -> PyResult<bool> {
        self.to_dict(py)?.contains(key)
    }

    fn __repr__(&self) -> String {
        format!(
            "Scene({:?}, landmarks={:?}, obstacles={})",
            self.source(),
            self.landmark_names(),
            self.0.obstacles.len()
        )
    }
}

/// The reduced model: disc `radius` (metres), field of view `fov` = (φ−, φ+) (radians),
/// sensor `range` = (r_min, r_max) (metres; r_max is inf when unlimited), `step_length`,
/// `step_width`, the camera's largest distance from the disc's centre `camera_offset` and
/// the detector's size rule `detection` = (focal_px, min_px) or None.
#[pyclass(module = "vigil._core.scene", frozen, get_all)]
pub struct Robot {
    radius: f64,
    fov: (f64, f64),
    range: (f64, f64),
    step_length: f64,
    step_width: f64,
    camera_offset: f64,
    detection: Option<(f64, f64)>,
}

/// The planner's parameters: backward penalty `q_backward`, GVG weights `mu` and `gamma`,
/// `shortcut_iterations` and `seed`.
#[pyclass(module = "vigil._core.scene", frozen, get_all)]
pub struct PlannerParams {
    q_backward: f64,
    mu: f64,
    gamma: f64,
    shortcut_iterations: u32,
    seed: u64,
}

/// A landmark: `name`, centre `position` (x, y, z, metres), `kind` (`"apriltag"` with
/// `family`, `ids`, `size`; or `"model"` with `model`, `init`, `texture` paths and `klt`),
/// the outward normal's heading `facing` (radians, None seen from every side),
/// `max_incidence` (radians), `width` (metres) and a tag column's half side `column` (or None).
#[pyclass(module = "vigil._core.scene", frozen, get_all)]
pub struct Landmark {
    name: String,
    position: (f64, f64, f64),
    kind: &'static str,
    family: Option<String>,
    ids: Vec<u32>,
    size: Option<f64>,
    model: Option<String>,
    init: Option<String>,
    texture: Option<String>,
    klt: Option<bool>,
    facing: Option<f64>,
    max_incidence: f64,
    width: f64,
    column: Option<f64>,
}

impl Landmark {
    fn of(l: &vigil_planner::scene::Landmark) -> Landmark {
        let path = |p: &std::path::Path| p.display().to_string();
        let mut out = Landmark {
            name: l.name.clone(),
            position: (l.position[0], l.position[1], l.position[2]),
            kind: "apriltag",
            family: None,
            ids: Vec::new(),
            size: None,
            model: None,
            init: None,
            texture: None,
            klt: None,
            facing: l.facing,
            max_incidence: l.max_incidence,
            width: l.width,
            column: l.column,
        };
        match &l.kind {
            LandmarkKind::Apriltag { family, ids, size } => {
                out.family = Some(family.clone());
                out.ids = ids.clone();
                out.size = Some(*size);
            }
            LandmarkKind::Model {
                model,
                init,
                texture,
                klt,
            } => {
                out.kind = "model";
                out.model = Some(path(model));
                out.init = init.as_deref().map(path);
                out.texture = texture.as_deref().map(path);
                out.klt = Some(*klt);
            }
        }
        out
    }
}

#[pymethods]
impl Landmark {
    fn __repr__(&self) -> String {
        format!(
            "Landmark({:?}, {}, position=({}, {}, {}))",
            self.name, self.kind, self.position.0, self.position.1, self.position.2
        )
    }
}

/// An obstacle: a counter-clockwise `polygon` [(x, y)] (metres) and its `height`.
#[pyclass(module = "vigil._core.scene", frozen, get_all)]
pub struct Obstacle {
    polygon: Vec<(f64, f64)>,
    height: f64,
}

#[pymethods]
impl Obstacle {
    fn __repr__(&self) -> String {
        format!(
            "Obstacle({} vertices, height={})",
            self.polygon.len(),
            self.height
        )
    }
}

/// Problems found in the scene file at `path`, one line each as
/// `file:line:column: field: reason`; an empty list when the scene is valid.
#[pyfunction]
fn check(path: &str) -> Vec<String> {
    match Scene::from_file(path) {
        Ok(_) => Vec::new(),
        Err(e) => e.lines(),
    }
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
    m.add_class::<PyScene>()?;
    m.add_class::<Robot>()?;
    m.add_class::<PlannerParams>()?;
    m.add_class::<Landmark>()?;
    m.add_class::<Obstacle>()?;
    m.add_function(wrap_pyfunction!(mounting, m)?)?;
    m.add("FACE_TOLERANCE", FACE_TOLERANCE)?;
    Ok(())
}
