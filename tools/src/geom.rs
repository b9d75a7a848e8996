//! Python bindings: `vigil._core.geom`, vigil-geom's vocabulary: the typed `Footprint` and the
//! one footprint JSON reader (`read_footprints`).

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat, PyIterator, PyTuple, PyType};
use vigil_geom::{Foot, Footprint, MAX_COORDINATE, footprints_from_json};

/// One footprint: `foot` (`"left"` or `"right"`), the sole centre (`x`, `y`, metres) and the
/// sole's heading `theta` (radians), world frame (vigil-geom's `Footprint`). It unpacks,
/// indexes and compares like the tuple `(foot, x, y, theta)`.
#[pyclass(
    name = "Footprint",
    module = "vigil._core.geom",
    frozen,
    from_py_object
)]
#[derive(Clone, Debug, PartialEq)]
pub struct PyFootprint(pub Footprint);

impl PyFootprint {
    fn tuple<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let f = &self.0;
        (f.foot.name(), f.x, f.y, f.theta).into_pyobject(py)
    }
}

#[pymethods]
impl PyFootprint {
    /// A footprint of `foot` (`"left"` or `"right"`) at (`x`, `y`) m, heading `theta` rad.
    #[new]
    fn new(foot: &str, x: f64, y: f64, theta: f64) -> PyResult<Self> {
        let foot = Foot::from_name(foot).ok_or_else(|| {
            PyValueError::new_err(format!(
                "foot: expected \"left\" or \"right\", got {foot:?}"
            ))
        })?;
        Ok(PyFootprint(Footprint::new(foot, x, y, theta)))
    }

    /// `"left"` or `"right"`.
    #[getter]
    fn foot(&self) -> &'static str {
        self.0.foot.name()
    }

    /// Sole-centre x, world frame, metres.
    #[getter]
    fn x(&self) -> f64 {
        self.0.x
    }

    /// Sole-centre y, world frame, metres.
    #[getter]
    fn y(&self) -> f64 {
        self.0.y
    }

    /// Heading of the sole, radians counter-clockwise from world x.
    #[getter]
    fn theta(&self) -> f64 {
        self.0.theta
    }

    /// `{"foot", "x", "y", "theta"}`, the JSON form.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("foot", self.0.foot.name())?;
        d.set_item("x", self.0.x)?;
        d.set_item("y", self.0.y)?;
        d.set_item("theta", self.0.theta)?;
        Ok(d)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let r = |v: f64| PyFloat::new(py, v).repr().map(|s| s.to_string());
        Ok(format!(
            "Footprint('{}', {}, {}, {})",
            self.0.foot.name(),
            r(self.0.x)?,
            r(self.0.y)?,
            r(self.0.theta)?
        ))
    }

    fn __len__(&self) -> usize {
        4
    }

    fn __getitem__<'py>(
        &self,
        py: Python<'py>,
        index: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.tuple(py)?.as_any().get_item(index)
    }

    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyIterator>> {
        self.tuple(py)?.as_any().try_iter()
    }

    /// Equal to a footprint, or to a tuple, with the same foot and numbers.
    fn __eq__(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<bool> {
        if let Ok(other) = other.cast::<PyFootprint>() {
            return Ok(self.0 == other.get().0);
        }
        self.tuple(py)?.as_any().eq(other)
    }

    /// The hash of the tuple `(foot, x, y, theta)`, which compares equal.
    fn __hash__(&self, py: Python<'_>) -> PyResult<isize> {
        self.tuple(py)?.hash()
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyType>, Bound<'py, PyTuple>)> {
        Ok((py.get_type::<PyFootprint>(), self.tuple(py)?))
    }
}

/// A footprint handed in by Python: a `Footprint`, or a tuple `(foot, x, y, theta)`.
#[derive(FromPyObject)]
pub enum FootprintArg {
    Typed(PyFootprint),
    Tuple((String, f64, f64, f64)),
}

/// The footprints of `args`; ValueError naming the first tuple whose foot is neither `"left"`
/// nor `"right"`.
pub fn footprints(args: Vec<FootprintArg>) -> PyResult<Vec<Footprint>> {
    args.into_iter()
        .enumerate()
        .map(|(i, a)| match a {
            FootprintArg::Typed(f) => Ok(f.0),
            FootprintArg::Tuple((foot, x, y, theta)) => match Foot::from_name(&foot) {
                Some(foot) => Ok(Footprint::new(foot, x, y, theta)),
                None => Err(PyValueError::new_err(format!(
                    "footprint {i}: field `foot` is {foot:?}, expected \"left\" or \"right\""
                ))),
            },
        })
        .collect()
}

/// The footprints of the JSON text `text` (a footprint list, a plan or a `vigil synth --json`
/// path), read and checked by vigil-geom's one reader: foot `"left"`/`"right"`, finite
/// numbers, |x|, |y| ≤ `MAX_COORDINATE`. Raises ValueError with the reader's message (the
/// footprint's index and field, or the line and column of malformed JSON).
#[pyfunction]
fn read_footprints(py: Python<'_>, text: &str) -> PyResult<Vec<PyFootprint>> {
    py.detach(|| footprints_from_json(text))
        .map(|v| v.into_iter().map(PyFootprint).collect())
        .map_err(|e| PyValueError::new_err(e.to_string()))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyFootprint>()?;
    m.add_function(wrap_pyfunction!(read_footprints, m)?)?;
    m.add("MAX_COORDINATE", MAX_COORDINATE)?;
    Ok(())
}
