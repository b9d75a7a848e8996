//! Python bindings: `vigil._core.servo`, the point features and the control law of
//! vigil-servo on NumPy arrays (normalised image coordinates, depths in metres, the camera
//! velocity screw `(vx, vy, vz, ωx, ωy, ωz)` in the optical frame, ViSP's order).
//!
//! Every argument is checked here first so that a bad one raises ValueError naming it (its
//! shape, a non-finite entry, a depth ≤ 0); the numbers come from the servo crate.

use crate::visp::transform_from_array;
use nalgebra::Point3;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray2, PyReadonlyArrayDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vigil_servo::feature::{DepthChoice, ImagePoint, PointFeatures, tag_corners};
use vigil_servo::law::{Gain, GainArgument, InteractionChoice, Inversion, Law, LawOptions, form};

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// `points` as N×2 rows, checked finite; `name` is the argument's name in errors.
fn points(name: &str, a: &PyReadonlyArrayDyn<'_, f64>) -> PyResult<Vec<[f64; 2]>> {
    let a = a.as_array();
    if a.ndim() != 2 || a.shape()[1] != 2 || a.shape()[0] == 0 {
        return Err(value_error(format!(
            "{name}: expected shape (N, 2) with N ≥ 1, got {:?}",
            a.shape()
        )));
    }
    let mut out = Vec::with_capacity(a.shape()[0]);
    for (i, row) in a.outer_iter().enumerate() {
        for (k, &v) in row.iter().enumerate() {
            if !v.is_finite() {
                return Err(value_error(format!("{name}[{i}, {k}] is {v}, not finite")));
            }
        }
        out.push([row[0], row[1]]);
    }
    Ok(out)
}

/// `depths` as N values, each finite and > 0 (metres).
fn depths(name: &str, a: &PyReadonlyArrayDyn<'_, f64>, n: usize) -> PyResult<Vec<f64>> {
    let a = a.as_array();
    if a.ndim() != 1 || a.len() != n {
        return Err(value_error(format!(
            "{name}: expected shape ({n},) (one depth per point), got {:?}",
            a.shape()
        )));
    }
    a.iter()
        .enumerate()
        .map(|(i, &z)| {
            if z.is_finite() && z > 0.0 {
                Ok(z)
            } else {
                Err(value_error(format!(
                    "{name}[{i}] is {z}: a depth must be finite and > 0 (metres)"
                )))
            }
        })
        .collect()
}

fn features(xy: &[[f64; 2]], z: &[f64]) -> Vec<ImagePoint> {
    xy.iter()
        .zip(z)
        .map(|(&[x, y], &z)| ImagePoint { x, y, z })
        .collect()
}

fn interaction_choice(law: &str) -> PyResult<InteractionChoice> {
    match law {
        "current" => Ok(InteractionChoice::Current),
        "desired" => Ok(InteractionChoice::Desired),
        "mean" => Ok(InteractionChoice::Mean),
        other => Err(value_error(format!(
            "law is {other:?}: expected \"current\", \"desired\" or \"mean\""
        ))),
    }
}

fn inversion(inverse: &str) -> PyResult<Inversion> {
    match inverse {
        "pinv" => Ok(Inversion::PseudoInverse),
        "transpose" => Ok(Inversion::Transpose),
        other => Err(value_error(format!(
            "inverse is {other:?}: expected \"pinv\" or \"transpose\""
        ))),
    }
}

/// The point interaction matrix `L` (2N×6, rows x₀, y₀, x₁, …; columns `(v, ω)` of the
/// optical-frame screw) of the normalised image points `points` (N×2) at depths `depths`
/// (N, metres): `ṡ = L (v, ω)`.
#[pyfunction]
fn interaction_matrix<'py>(
    py: Python<'py>,
    points: PyReadonlyArrayDyn<'py, f64>,
    depths: PyReadonlyArrayDyn<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let xy = self::points("points", &points)?;
    let z = self::depths("depths", &depths, xy.len())?;
    let p = features(&xy, &z);
    let n = p.len();
    let mut l = nalgebra::DMatrix::zeros(2 * n, 6);
    let mut e = vec![0.0; 2 * n];
    form(
        InteractionChoice::Current,
        DepthChoice::Current,
        &p,
        &p,
        &mut l,
        &mut e,
    )
    .map_err(value_error)?;
    let out = Array2::from_shape_fn((2 * n, 6), |(r, c)| l[(r, c)]);
    Ok(out.into_pyarray(py))
}

/// The IBVS camera velocity `v = −λ L̂⁺ (s − s*)` (6: vx, vy, vz in m/s, ωx, ωy, ωz in rad/s,
/// optical frame) for current features `s` (N×2) at `depths` (N) and desired features `s_star`
/// (N×2) at `depths_star` (N), constant gain `gain` (1/s). `law` picks `L̂`: `"current"` L(s),
/// `"desired"` L(s*), `"mean"` their mean; `inverse` is `"pinv"` (Moore–Penrose, singular values
/// below 1e-6 σ_max dropped) or `"transpose"`.
#[pyfunction]
#[pyo3(signature = (s, s_star, depths, depths_star, gain, law = "current", inverse = "pinv"))]
#[allow(clippy::too_many_arguments)]
fn velocity<'py>(
    py: Python<'py>,
    s: PyReadonlyArrayDyn<'py, f64>,
    s_star: PyReadonlyArrayDyn<'py, f64>,
    depths: PyReadonlyArrayDyn<'py, f64>,
    depths_star: PyReadonlyArrayDyn<'py, f64>,
    gain: f64,
    law: &str,
    inverse: &str,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let current = points("s", &s)?;
    let desired = points("s_star", &s_star)?;
    if desired.len() != current.len() {
        return Err(value_error(format!(
            "s_star: {} points, but s has {}",
            desired.len(),
            current.len()
        )));
    }
    let n = current.len();
    let z = self::depths("depths", &depths, n)?;
    let z_star = self::depths("depths_star", &depths_star, n)?;
    if !(gain.is_finite() && gain > 0.0) {
        return Err(value_error(format!(
            "gain is {gain}: it must be finite and > 0 (1/s)"
        )));
    }
    let interaction = interaction_choice(law)?;
    let inversion = inversion(inverse)?;
    let options = LawOptions {
        interaction,
        inversion,
        gain: Gain::Constant(gain),
        depth: DepthChoice::Current,
    };
    let mut law = Law::new(options, n).map_err(value_error)?;
    let v = law
        .velocity(&features(&current, &z), &features(&desired, &z_star))
        .map_err(value_error)?;
    Ok(v.to_vec().into_pyarray(py))
}

/// The four corners (4×3, metres) of a square tag of side `size` in ViSP's tag frame, in the
/// order of the detector's corners (`docs/vision.md`): the model points of a tag's features.
#[pyfunction]
fn tag_corner_points<'py>(py: Python<'py>, size: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
    if !(size.is_finite() && size > 0.0) {
        return Err(value_error(format!(
            "size is {size}: a tag side must be finite and > 0 (metres)"
        )));
    }
    let c = tag_corners(size);
    Ok(Array2::from_shape_fn((4, 3), |(r, k)| c[r][k]).into_pyarray(py))
}

/// A point-feature servo of one landmark: its model points, the desired features and the
/// control law, stepped once per frame with the landmark's current pose (and, optionally, the
/// measured image points). Everything is the servo crate's: features from a pose
/// (`PointFeatures::set_from_pose`), the depth choice and the law.
#[pyclass(module = "vigil._core.servo", unsendable)]
pub struct PointServo {
    model: Vec<Point3<f64>>,
    law: Law,
    current: PointFeatures,
    desired: PointFeatures,
}

fn pose(name: &str, a: &PyReadonlyArray2<'_, f64>) -> PyResult<nalgebra::Isometry3<f64>> {
    transform_from_array(a, name)
}

fn array_n2<'py>(py: Python<'py>, p: &[ImagePoint]) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((p.len(), 2), |(r, c)| if c == 0 { p[r].x } else { p[r].y })
        .into_pyarray(py)
}

fn depths_of<'py>(py: Python<'py>, p: &[ImagePoint]) -> Bound<'py, PyArray1<f64>> {
    p.iter().map(|p| p.z).collect::<Vec<_>>().into_pyarray(py)
}

#[pymethods]
impl PointServo {
    /// `points`: the landmark's model points (N×3, metres, in its frame: `tag_corner_points`
    /// or chosen points of a CAD model). `gain`: a constant λ (1/s), or with `adaptive =
    /// (λ0, λ∞, λ′0)` ViSP's adaptive gain of ‖L̂⁺e‖∞. `law`: `"current"`, `"desired"` or
    /// `"mean"` L̂; `inverse`: `"pinv"` or `"transpose"`; `depth`: the current features'
    /// depths in L — `"current"` (each point's, from the pose), `"desired"`, `"mean"`, or a
    /// constant in metres.
    #[new]
    #[pyo3(signature = (points, gain = 0.5, law = "current", inverse = "pinv", depth = None, adaptive = None))]
    fn new(
        points: PyReadonlyArrayDyn<'_, f64>,
        gain: f64,
        law: &str,
        inverse: &str,
        depth: Option<&Bound<'_, PyAny>>,
        adaptive: Option<(f64, f64, f64)>,
    ) -> PyResult<Self> {
        let a = points.as_array();
        if a.ndim() != 2 || a.shape()[1] != 3 || a.shape()[0] == 0 {
            return Err(value_error(format!(
                "points: expected shape (N, 3) with N ≥ 1, got {:?}",
                a.shape()
            )));
        }
        let mut model = Vec::with_capacity(a.shape()[0]);
        for (i, row) in a.outer_iter().enumerate() {
            if let Some(v) = row.iter().find(|v| !v.is_finite()) {
                return Err(value_error(format!("points[{i}] has {v}, not finite")));
            }
            model.push(Point3::new(row[0], row[1], row[2]));
        }
        let depth = match depth {
            None => DepthChoice::Current,
            Some(d) => {
                if let Ok(z) = d.extract::<f64>() {
                    DepthChoice::Constant(z)
                } else {
                    match d.extract::<String>().as_deref() {
                        Ok("current") => DepthChoice::Current,
                        Ok("desired") => DepthChoice::Desired,
                        Ok("mean") => DepthChoice::Mean,
                        _ => {
                            return Err(value_error(format!(
                                "depth is {d}: expected \"current\", \"desired\", \"mean\" \
                                 or a depth in metres"
                            )));
                        }
                    }
                }
            }
        };
        let gain = match adaptive {
            None => Gain::Constant(gain),
            Some((at_zero, at_infinity, slope_at_zero)) => Gain::Adaptive {
                at_zero,
                at_infinity,
                slope_at_zero,
                of: GainArgument::VelocityInfNorm,
            },
        };
        let options = LawOptions {
            interaction: interaction_choice(law)?,
            inversion: inversion(inverse)?,
            gain,
            depth,
        };
        let n = model.len();
        Ok(PointServo {
            law: Law::new(options, n).map_err(value_error)?,
            current: PointFeatures::new("current", n),
            desired: PointFeatures::new("desired", n),
            model,
        })
    }

    /// The desired features from the landmark's pose in the desired camera frame (`cdMo`,
    /// 4×4, ViSP's): each model point projected, at its own depth Z*. A pose that puts a
    /// point behind the camera raises ValueError naming it.
    fn set_desired_pose(&mut self, c_d_m_o: PyReadonlyArray2<'_, f64>) -> PyResult<()> {
        let pose = pose("cdMo", &c_d_m_o)?;
        self.desired
            .set_from_pose(&pose, &self.model)
            .map_err(value_error)
    }

    /// The desired features as normalised image points `xy` (N×2) at depths `depths` (N).
    fn set_desired_image(
        &mut self,
        xy: PyReadonlyArrayDyn<'_, f64>,
        depths: PyReadonlyArrayDyn<'_, f64>,
    ) -> PyResult<()> {
        let xy = points("xy", &xy)?;
        let z = self::depths("depths", &depths, xy.len())?;
        self.desired.set_from_image(&xy, &z).map_err(value_error)
    }

    /// One step at the landmark's current pose `cMo` (4×4): the current features are the
    /// model points projected through it, or, with `xy` (N×2, normalised), the measured
    /// points at the pose's depths. Returns a dict: `s`, `s_star` (N×2), `depths`,
    /// `depths_star` (N, from the poses; the law applies its depth choice to `depths`), `error` (2N, `s − s*`), `error_norm`,
    /// `velocity` (6, optical frame), `gain`.
    #[pyo3(signature = (c_m_o, xy = None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        c_m_o: PyReadonlyArray2<'py, f64>,
        xy: Option<PyReadonlyArrayDyn<'py, f64>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        if self.desired.is_empty() {
            return Err(value_error(
                "no desired features: call set_desired_pose or set_desired_image first",
            ));
        }
        let pose = pose("cMo", &c_m_o)?;
        self.current
            .set_from_pose(&pose, &self.model)
            .map_err(value_error)?;
        if let Some(xy) = xy {
            let xy = points("xy", &xy)?;
            if xy.len() != self.model.len() {
                return Err(value_error(format!(
                    "xy: {} points, but the landmark has {} model points",
                    xy.len(),
                    self.model.len()
                )));
            }
            let z: Vec<f64> = self.current.points().iter().map(|p| p.z).collect();
            self.current.set_from_image(&xy, &z).map_err(value_error)?;
        }
        let v = self
            .law
            .velocity(self.current.points(), self.desired.points())
            .map_err(value_error)?;
        let e = self.law.error().to_vec();
        let norm = e.iter().map(|x| x * x).sum::<f64>().sqrt();
        let out = PyDict::new(py);
        out.set_item("s", array_n2(py, self.current.points()))?;
        out.set_item("s_star", array_n2(py, self.desired.points()))?;
        out.set_item("depths", depths_of(py, self.current.points()))?;
        out.set_item("depths_star", depths_of(py, self.desired.points()))?;
        out.set_item("error", e.into_pyarray(py))?;
        out.set_item("error_norm", norm)?;
        out.set_item("velocity", v.to_vec().into_pyarray(py))?;
        out.set_item("gain", self.law.gain())?;
        Ok(out)
    }

    /// The number of model points.
    fn __len__(&self) -> usize {
        self.model.len()
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(interaction_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(velocity, m)?)?;
    m.add_function(wrap_pyfunction!(tag_corner_points, m)?)?;
    m.add_class::<PointServo>()?;
    Ok(())
}
