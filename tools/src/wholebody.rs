//! Python bindings: `vigil._core.wholebody`, the humanoid model and kinematics of
//! vigil-wholebody. `Model.load(path)` reads the JSON exported by `python -m vigil.robot
//! export`; every kinematics method takes a configuration `q` (length `nq`, MuJoCo's qpos order,
//! free-joint quaternion w, x, y, z) and returns NumPy arrays in the world frame (metres).

use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray1};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vigil_wholebody::kinematics::{
    camera_jacobian, com, com_jacobian, forward_kinematics, frame_jacobian,
};
use vigil_wholebody::nalgebra::{Matrix3, Matrix3xX, Matrix6xX};
use vigil_wholebody::{Data, Frame, Model, ModelError};

fn to_py(e: ModelError) -> PyErr {
    match e {
        ModelError::Io { .. } => PyOSError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// Every site Jacobian (nsite×6×nv) and the CoM Jacobian (3×nv).
type AllJacobians<'py> = (Bound<'py, PyArray3<f64>>, Bound<'py, PyArray2<f64>>);

/// A robot model with its kinematics workspace (Rust `Model` + `Data`).
#[pyclass(module = "vigil._core.wholebody", name = "Model")]
struct PyModel {
    model: Model,
    data: Data,
    jac: Matrix6xX<f64>,
    jac_com: Matrix3xX<f64>,
}

impl PyModel {
    fn forward(&mut self, q: &PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        let owned;
        let q = match q.as_slice() {
            Ok(slice) => slice,
            Err(_) => {
                owned = q.as_array().to_vec();
                &owned
            }
        };
        forward_kinematics(&self.model, &mut self.data, q).map_err(to_py)
    }

    fn jacobian<'py>(
        &mut self,
        py: Python<'py>,
        q: PyReadonlyArray1<'_, f64>,
        frame: Frame,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.forward(&q)?;
        frame_jacobian(&self.model, &self.data, frame, &mut self.jac).map_err(to_py)?;
        let jac = &self.jac;
        Ok(Array2::from_shape_fn((6, self.model.nv), |(r, c)| jac[(r, c)]).into_pyarray(py))
    }
}

fn vectors<'py>(
    py: Python<'py>,
    rows: impl ExactSizeIterator<Item = [f64; 3]>,
) -> Bound<'py, PyArray2<f64>> {
    let n = rows.len();
    let flat: Vec<f64> = rows.flatten().collect();
    Array2::from_shape_vec((n, 3), flat)
        .expect("n rows of 3")
        .into_pyarray(py)
}

fn rotations<'py>(
    py: Python<'py>,
    mats: impl ExactSizeIterator<Item = Matrix3<f64>>,
) -> Bound<'py, PyArray3<f64>> {
    let n = mats.len();
    let mut out = Array3::zeros((n, 3, 3));
    for (i, m) in mats.enumerate() {
        for r in 0..3 {
            for c in 0..3 {
                out[[i, r, c]] = m[(r, c)];
            }
        }
    }
    out.into_pyarray(py)
}

#[pymethods]
impl PyModel {
    /// Loads a robot model JSON (`NAME.model.json`); raises OSError if it cannot be read and
    /// ValueError naming the field if it is malformed.
    #[staticmethod]
    fn load(path: &str) -> PyResult<Self> {
        let model = Model::from_json_file(path).map_err(to_py)?;
        let data = Data::new(&model);
        let (jac, jac_com) = (Matrix6xX::zeros(model.nv), Matrix3xX::zeros(model.nv));
        Ok(PyModel {
            model,
            data,
            jac,
            jac_com,
        })
    }

    /// Length of `q`.
    #[getter]
    fn nq(&self) -> usize {
        self.model.nq
    }

    /// Number of degrees of freedom (Jacobian columns).
    #[getter]
    fn nv(&self) -> usize {
        self.model.nv
    }

    /// Total mass of the robot (root body subtree), kg.
    #[getter]
    fn mass(&self) -> f64 {
        self.model.mass()
    }

    /// Name of the root body (the floating base).
    #[getter]
    fn root_body(&self) -> String {
        self.model.bodies[self.model.root_body].name.clone()
    }

    /// Sole rectangle `(length, width)` in metres, or None.
    #[getter]
    fn sole(&self) -> Option<(f64, f64)> {
        self.model.sole.map(|[l, w]| (l, w))
    }

    /// Body names, in MuJoCo's body order (0 is the world).
    #[getter]
    fn body_names(&self) -> Vec<String> {
        self.model.bodies.iter().map(|b| b.name.clone()).collect()
    }

    /// Site names, in MuJoCo's site order.
    #[getter]
    fn site_names(&self) -> Vec<String> {
        self.model.sites.iter().map(|s| s.name.clone()).collect()
    }

    /// Camera names, in MuJoCo's camera order.
    #[getter]
    fn camera_names(&self) -> Vec<String> {
        self.model.cameras.iter().map(|c| c.name.clone()).collect()
    }

    /// The keyframe `name` as a configuration (length `nq`).
    fn keyframe<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.model.keyframe(name).map_err(to_py)?;
        Ok(Array1::from_iter(q.iter().copied()).into_pyarray(py))
    }

    /// Forward kinematics at `q`: a dict of world-frame arrays named after MuJoCo's
    /// (`xpos` nbody×3, `xquat` nbody×4 w,x,y,z, `xmat` nbody×3×3, `xipos`, `site_xpos`,
    /// `site_xmat`, `cam_xpos`, `cam_xmat` (MuJoCo camera frame), `cam_optical_xmat`
    /// (OpenCV/ViSP optical frame), `subtree_com` nbody×3, `com` 3).
    fn fk<'py>(
        &mut self,
        py: Python<'py>,
        q: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        self.forward(&q)?;
        let (m, d) = (&self.model, &self.data);
        let nb = m.bodies.len();
        let out = PyDict::new(py);
        let pos = |i: usize| d.body_pose(i).translation.vector.into();
        out.set_item("xpos", vectors(py, (0..nb).map(pos)))?;
        let quats: Vec<f64> = (0..nb)
            .flat_map(|i| {
                let q = d.body_pose(i).rotation;
                [q.w, q.i, q.j, q.k]
            })
            .collect();
        out.set_item(
            "xquat",
            Array2::from_shape_vec((nb, 4), quats)
                .expect("nb×4")
                .into_pyarray(py),
        )?;
        out.set_item("xmat", rotations(py, (0..nb).map(|i| *d.body_rotation(i))))?;
        out.set_item(
            "xipos",
            vectors(py, (0..nb).map(|i| (*d.body_com(i)).into())),
        )?;
        let ns = m.sites.len();
        out.set_item(
            "site_xpos",
            vectors(
                py,
                (0..ns).map(|i| d.site_pose(i).translation.vector.into()),
            ),
        )?;
        out.set_item(
            "site_xmat",
            rotations(
                py,
                (0..ns).map(|i| d.site_pose(i).rotation.to_rotation_matrix().into_inner()),
            ),
        )?;
        let nc = m.cameras.len();
        out.set_item(
            "cam_xpos",
            vectors(
                py,
                (0..nc).map(|i| d.camera_pose(i).translation.vector.into()),
            ),
        )?;
        out.set_item(
            "cam_xmat",
            rotations(
                py,
                (0..nc).map(|i| d.camera_pose(i).rotation.to_rotation_matrix().into_inner()),
            ),
        )?;
        out.set_item(
            "cam_optical_xmat",
            rotations(
                py,
                (0..nc).map(|i| {
                    d.camera_optical_pose(i)
                        .rotation
                        .to_rotation_matrix()
                        .into_inner()
                }),
            ),
        )?;
        out.set_item(
            "subtree_com",
            vectors(py, (0..nb).map(|i| (*d.subtree_com(i)).into())),
        )?;
        let c = com(m, d);
        out.set_item("com", Array1::from_iter(c.iter().copied()).into_pyarray(py))?;
        Ok(out)
    }

    /// 6×nv Jacobian of site `name` at `q` (rows: world linear velocity of the site origin,
    /// world angular velocity), as MuJoCo's `mj_jacSite`.
    fn jac_site<'py>(
        &mut self,
        py: Python<'py>,
        q: PyReadonlyArray1<'_, f64>,
        name: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let frame = Frame::Site(self.model.site_id(name).map_err(to_py)?);
        self.jacobian(py, q, frame)
    }

    /// 6×nv Jacobian of body `name`'s origin at `q`, as MuJoCo's `mj_jacBody`.
    fn jac_body<'py>(
        &mut self,
        py: Python<'py>,
        q: PyReadonlyArray1<'_, f64>,
        name: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let frame = Frame::Body(self.model.body_id(name).map_err(to_py)?);
        self.jacobian(py, q, frame)
    }

    /// 6×nv Jacobian of camera `name`'s origin at `q` (angular rows: the camera body's).
    fn jac_camera<'py>(
        &mut self,
        py: Python<'py>,
        q: PyReadonlyArray1<'_, f64>,
        name: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let frame = Frame::Camera(self.model.camera_id(name).map_err(to_py)?);
        self.jacobian(py, q, frame)
    }

    /// 6×nv Jacobian of camera `name`'s OpenCV/ViSP optical frame at `q`, expressed in that
    /// frame: the camera velocity screw (v, ω) of ViSP's interaction matrices.
    fn jac_camera_optical<'py>(
        &mut self,
        py: Python<'py>,
        q: PyReadonlyArray1<'_, f64>,
        name: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let camera = self.model.camera_id(name).map_err(to_py)?;
        self.forward(&q)?;
        camera_jacobian(&self.model, &self.data, camera, &mut self.jac).map_err(to_py)?;
        let jac = &self.jac;
        Ok(Array2::from_shape_fn((6, self.model.nv), |(r, c)| jac[(r, c)]).into_pyarray(py))
    }

    /// The robot's centre of mass at `q` (root body subtree), world frame, m.
    fn com<'py>(
        &mut self,
        py: Python<'py>,
        q: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.forward(&q)?;
        let c = com(&self.model, &self.data);
        Ok(Array1::from_iter(c.iter().copied()).into_pyarray(py))
    }

    /// 3×nv Jacobian of the robot's centre of mass at `q`, as `mj_jacSubtreeCom` on the root body.
    fn jac_com<'py>(
        &mut self,
        py: Python<'py>,
        q: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.forward(&q)?;
        com_jacobian(&self.model, &self.data, &mut self.jac_com).map_err(to_py)?;
        let jac = &self.jac_com;
        Ok(Array2::from_shape_fn((3, self.model.nv), |(r, c)| jac[(r, c)]).into_pyarray(py))
    }

    /// Forward kinematics, every site Jacobian and the CoM Jacobian at `q` in one call (the
    /// benchmark's unit of work): `(nsite×6×nv array, 3×nv array)`.
    fn all_jacobians<'py>(
        &mut self,
        py: Python<'py>,
        q: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<AllJacobians<'py>> {
        self.forward(&q)?;
        let (m, nv) = (&self.model, self.model.nv);
        let mut sites = Array3::zeros((m.sites.len(), 6, nv));
        for s in 0..m.sites.len() {
            frame_jacobian(m, &self.data, Frame::Site(s), &mut self.jac).map_err(to_py)?;
            for r in 0..6 {
                for c in 0..nv {
                    sites[[s, r, c]] = self.jac[(r, c)];
                }
            }
        }
        com_jacobian(m, &self.data, &mut self.jac_com).map_err(to_py)?;
        let jac = &self.jac_com;
        let com_jac = Array2::from_shape_fn((3, nv), |(r, c)| jac[(r, c)]);
        Ok((sites.into_pyarray(py), com_jac.into_pyarray(py)))
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyModel>()?;
    Ok(())
}
