//! Python bindings: `vigil._core.servo`, the point features and the control law of
//! vigil-servo on NumPy arrays (normalised image coordinates, depths in metres, the camera
//! velocity screw `(vx, vy, vz, ωx, ωy, ωz)` in the optical frame, ViSP's order).
//!
//! Every argument is checked here first so that a bad one raises ValueError naming it (its
//! shape, a non-finite entry, a depth ≤ 0); the numbers come from the servo crate.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArrayDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use vigil_servo::feature::{DepthChoice, ImagePoint};
use vigil_servo::law::{Gain, InteractionChoice, Inversion, Law, LawOptions, form};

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
    let interaction = match law {
        "current" => InteractionChoice::Current,
        "desired" => InteractionChoice::Desired,
        "mean" => InteractionChoice::Mean,
        other => {
            return Err(value_error(format!(
                "law is {other:?}: expected \"current\", \"desired\" or \"mean\""
            )));
        }
    };
    let inversion = match inverse {
        "pinv" => Inversion::PseudoInverse,
        "transpose" => Inversion::Transpose,
        other => {
            return Err(value_error(format!(
                "inverse is {other:?}: expected \"pinv\" or \"transpose\""
            )));
        }
    };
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

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(interaction_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(velocity, m)?)?;
    Ok(())
}
