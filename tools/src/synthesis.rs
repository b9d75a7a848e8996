//! Python bindings: `vigil._core.synthesis`, the optimal free-space synthesis of
//! vigil-planner (world frame, metres, radians).

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vigil_planner::footprints::{Stepping, footprints};
use vigil_planner::synthesis::{
    Direction, Fov, Kind, Optimality, Path, Pose, Query, Sign, SynthesisError, shortest as solve,
};

use crate::geom::PyFootprint;

fn to_py(err: SynthesisError) -> PyErr {
    PyValueError::new_err(err.to_string())
}

/// A synthesised path (world frame): its word, cost, segments and exact samples.
#[pyclass(name = "Path", module = "vigil._core.synthesis", frozen)]
pub struct PyPath(Path);

#[pymethods]
impl PyPath {
    /// The word, e.g. `"L S+ R S- L"` (R only where the heading changes).
    #[getter]
    fn word(&self) -> String {
        self.0.word()
    }

    /// Σ length × (Q if backward else 1), metres.
    #[getter]
    fn cost(&self) -> f64 {
        self.0.cost()
    }

    /// Distance travelled, metres.
    #[getter]
    fn length(&self) -> f64 {
        self.0.length()
    }

    /// The segments as dicts: kind (`"spiral"`, `"line"`, `"rotate"`), sign (`"+"`, `"-"` for
    /// spirals, else None), direction (`"forward"`, `"backward"`, `"in-place"`), length and
    /// cost (metres), start and end poses (x, y, θ).
    #[getter]
    fn segments<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.0
            .segments()
            .iter()
            .map(|s| {
                let d = PyDict::new(py);
                let (kind, sign) = match s.kind {
                    Kind::Spiral(Sign::Plus) => ("spiral", Some("+")),
                    Kind::Spiral(Sign::Minus) => ("spiral", Some("-")),
                    Kind::Line => ("line", None),
                    Kind::Rotate => ("rotate", None),
                };
                let direction = match s.direction {
                    Direction::Forward => "forward",
                    Direction::Backward => "backward",
                    Direction::InPlace => "in-place",
                };
                d.set_item("kind", kind)?;
                d.set_item("sign", sign)?;
                d.set_item("direction", direction)?;
                d.set_item("length", s.length)?;
                d.set_item("cost", s.cost)?;
                d.set_item("start", (s.start.x, s.start.y, s.start.theta))?;
                d.set_item("end", (s.end.x, s.end.y, s.end.theta))?;
                Ok(d)
            })
            .collect()
    }

    /// `{"kind": "optimal"}` or `{"kind": "epsilon-optimal", "r_min": m, "excess_bound": m}`
    /// (no optimum exists; the path keeps r ≥ r_min and costs at most excess_bound more than
    /// any feasible path).
    #[getter]
    fn optimality<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        match self.0.optimality() {
            Optimality::Optimal => d.set_item("kind", "optimal")?,
            Optimality::EpsilonOptimal {
                r_min,
                excess_bound,
            } => {
                d.set_item("kind", "epsilon-optimal")?;
                d.set_item("r_min", r_min)?;
                d.set_item("excess_bound", excess_bound)?;
            }
        }
        Ok(d)
    }

    /// Exact samples as an (N, 5) float array of rows x, y, θ, φ, dir (dir +1 forward, −1
    /// backward, 0 rotating in place), both ends included, consecutive rows at most `max_ds`
    /// metres of travel and `max_dtheta` radians of heading change apart.
    fn sample<'py>(
        &self,
        py: Python<'py>,
        max_ds: f64,
        max_dtheta: f64,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        if !(max_ds > 0.0 && max_dtheta > 0.0 && max_ds.is_finite() && max_dtheta.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "sample: max_ds and max_dtheta must be positive and finite, got {max_ds} and {max_dtheta}"
            )));
        }
        let samples = self.0.sample(max_ds, max_dtheta);
        let data: Vec<f64> = samples
            .iter()
            .flat_map(|s| [s.x, s.y, s.theta, s.phi, f64::from(s.dir)])
            .collect();
        let array = Array2::from_shape_vec((samples.len(), 5), data)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(array.into_pyarray(py))
    }

    /// The footprints along the path (vigil-planner's one footprint generator, paper §4.4):
    /// `Footprint`s (foot `"left"` or `"right"`, x, y, θ), world frame; double support at
    /// the start, before every cusp and rotation in place, and at the goal; steps of at most
    /// `step_length` metres and `max_turn` radians, feet `step_width` apart.
    #[pyo3(signature = (step_length, step_width, max_turn = 0.3))]
    fn footprints(
        &self,
        step_length: f64,
        step_width: f64,
        max_turn: f64,
    ) -> PyResult<Vec<PyFootprint>> {
        let stepping = Stepping {
            step_length,
            step_width,
            max_turn,
        };
        let landmark = self.0.landmark();
        let pieces: Vec<_> = self.0.segments().iter().map(|s| (*s, landmark)).collect();
        let prints = footprints(self.0.start(), &pieces, &stepping)
            .map_err(|e| PyValueError::new_err(format!("footprints: {e}")))?;
        Ok(prints.into_iter().map(PyFootprint).collect())
    }
}

#[allow(clippy::too_many_arguments)]
fn query(
    start: (f64, f64, f64),
    goal: (f64, f64, f64),
    landmark: (f64, f64),
    fov_min: f64,
    fov_max: f64,
    q: f64,
    r_min: Option<f64>,
    r_max: Option<f64>,
) -> Query {
    Query {
        start: Pose::new(start.0, start.1, start.2),
        goal: Pose::new(goal.0, goal.1, goal.2),
        landmark: [landmark.0, landmark.1],
        fov: Fov {
            min: fov_min,
            max: fov_max,
        },
        q,
        r_min,
        r_max,
    }
}

/// The cheapest path from pose `start` = (x, y, θ) to `goal` keeping `landmark` = (x, y)
/// within bearings [fov_min, fov_max] (radians), backward metres costing `q`; `r_min` and
/// `r_max` are the sensor's range limits (metres; default 1 % of the smaller end distance
/// and none). Raises ValueError naming the faulty field.
#[pyfunction]
#[pyo3(signature = (start, goal, landmark, fov_min, fov_max, q, r_min = None, r_max = None))]
#[allow(clippy::too_many_arguments)]
fn shortest(
    py: Python<'_>,
    start: (f64, f64, f64),
    goal: (f64, f64, f64),
    landmark: (f64, f64),
    fov_min: f64,
    fov_max: f64,
    q: f64,
    r_min: Option<f64>,
    r_max: Option<f64>,
) -> PyResult<PyPath> {
    let query = query(start, goal, landmark, fov_min, fov_max, q, r_min, r_max);
    py.detach(|| solve(&query)).map(PyPath).map_err(to_py)
}

/// The motion word (leading and trailing rotations dropped, `"L (forward)"` or
/// `"L (backward)"` for a single line, `"W9"` where only an ε-optimal path exists) of the optimal path from `start` to each goal position of the
/// (N, 2) array `goals`, the goal heading facing the landmark: the plane partition of the
/// synthesis (paper Fig. 2). Goals where the query is refused (e.g. at the landmark) get
/// `""`.
#[pyfunction]
#[pyo3(signature = (start, landmark, fov_min, fov_max, q, goals, r_min = None))]
#[allow(clippy::too_many_arguments)]
fn partition(
    py: Python<'_>,
    start: (f64, f64, f64),
    landmark: (f64, f64),
    fov_min: f64,
    fov_max: f64,
    q: f64,
    goals: PyReadonlyArray2<'_, f64>,
    r_min: Option<f64>,
) -> PyResult<Vec<String>> {
    let goals = goals.as_array();
    if goals.ncols() != 2 {
        return Err(PyValueError::new_err(format!(
            "goals: expected an (N, 2) array, got {} columns",
            goals.ncols()
        )));
    }
    let points: Vec<[f64; 2]> = goals.rows().into_iter().map(|r| [r[0], r[1]]).collect();
    Ok(py.detach(|| {
        points
            .iter()
            .map(|g| {
                let heading = (landmark.1 - g[1]).atan2(landmark.0 - g[0]);
                let query = query(
                    start,
                    (g[0], g[1], heading),
                    landmark,
                    fov_min,
                    fov_max,
                    q,
                    r_min,
                    None,
                );
                match solve(&query) {
                    Ok(path) => match path.optimality() {
                        Optimality::Optimal => motion_word(&path),
                        Optimality::EpsilonOptimal { .. } => "W9".to_string(),
                    },
                    Err(_) => String::new(),
                }
            })
            .collect()
    }))
}

/// The word without its leading and trailing rotations; a single line says whether it is
/// driven forward or backward (the two L regions of the partition differ).
fn motion_word(path: &Path) -> String {
    let segments = path.segments();
    let first = segments.iter().position(|s| s.kind != Kind::Rotate);
    let last = segments.iter().rposition(|s| s.kind != Kind::Rotate);
    match (first, last) {
        (Some(a), Some(b)) if a == b && segments[a].kind == Kind::Line => {
            match segments[a].direction {
                Direction::Backward => "L (backward)".to_string(),
                _ => "L (forward)".to_string(),
            }
        }
        (Some(a), Some(b)) => segments[a..=b]
            .iter()
            .map(|s| s.symbol())
            .collect::<Vec<_>>()
            .join(" "),
        _ => String::new(),
    }
}

/// The four corners (world frame, metres) of a sole `length` × `width` at the footprint
/// (`x`, `y`, `theta`), counter-clockwise from front right: vigil-geom's `Sole::corners`, the
/// one sole rectangle of vigil.
#[pyfunction]
fn sole_corners(x: f64, y: f64, theta: f64, length: f64, width: f64) -> Vec<[f64; 2]> {
    use vigil_planner::footprints::{Foot, Footprint, Sole};
    Sole { length, width }
        .corners(&Footprint::new(Foot::Left, x, y, theta))
        .to_vec()
}

/// Signed distance, metres (positive inside), of `point` = (x, y) to the support polygon of
/// the default soles centred at `soles` = [(x, y, theta), …] (the convex hull of their
/// rectangles: the pattern generator's `support_polygon` and `signed_distance`); NaN when no
/// sole is given.
#[pyfunction]
fn support_margin(soles: Vec<(f64, f64, f64)>, point: (f64, f64)) -> f64 {
    use vigil_wholebody::pattern::{
        Foot, Footstep, SoleRectangle, signed_distance, support_polygon,
    };
    if soles.is_empty() {
        return f64::NAN;
    }
    let feet: Vec<Footstep> = soles
        .iter()
        .map(|&(x, y, theta)| Footstep::new(Foot::Left, x, y, theta))
        .collect();
    signed_distance(
        &support_polygon(&feet, &SoleRectangle::default()),
        [point.0, point.1],
    )
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyPath>()?;
    m.add_function(wrap_pyfunction!(sole_corners, m)?)?;
    m.add_function(wrap_pyfunction!(support_margin, m)?)?;
    m.add_function(wrap_pyfunction!(shortest, m)?)?;
    m.add_function(wrap_pyfunction!(partition, m)?)?;
    // The default sole (length along the foot, width across, metres): vigil-geom's `Sole`.
    let sole = vigil_planner::footprints::Sole::default();
    m.add("SOLE", (sole.length, sole.width))?;
    Ok(())
}
