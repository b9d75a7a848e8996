//! Python bindings: `vigil._core.walk`, whole-body walking of vigil-wholebody.
//!
//! `track(footprints, model_path, …)` turns a footprint list (world frame, metres, radians;
//! the first two are the initial stance) into a ZMP pattern tracked by the stack of tasks and
//! returns a `Walk` with NumPy arrays (MuJoCo qpos order, quaternions w, x, y, z).
//! `SotBenchmark` is the 4-level stack of the benchmark (feet + CoM / 5 image points / joint
//! limits / posture), solvable and timeable from Python.

use numpy::ndarray::{Array1, Array2};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArrayDyn,
};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::time::Instant;
use vigil_servo::feature::{DepthChoice, PointFeatures};
use vigil_servo::gaze::GazeFeed;
use vigil_servo::law::InteractionChoice;
use vigil_wholebody::kinematics::forward_kinematics;
use vigil_wholebody::nalgebra::{
    DVector, Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3,
};
use vigil_wholebody::pattern::{
    Pattern, PatternGenerator, PatternParams, SoleRectangle, signed_distance, support_polygon,
};
use vigil_wholebody::sot::GazeTask;
use vigil_wholebody::sot::{
    ComTask, FramePoseTask, JointLimitTask, Level, PostureTask, Stack, Task,
};
use vigil_wholebody::walk::{
    GazeSlot, Stepper, TrackingParams, WholeBodyMotion, pattern_params_for, track as track_walk,
};
use vigil_wholebody::{Data, Frame, Model, ModelError};

use crate::geom::{self, FootprintArg, PyFootprint};

pub(crate) fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

pub(crate) fn load_model(path: &str) -> PyResult<Model> {
    Model::from_json_file(path).map_err(|e| match e {
        ModelError::Io { .. } => PyOSError::new_err(e.to_string()),
        _ => value_error(e),
    })
}

pub(crate) fn rows<'py, const N: usize>(
    py: Python<'py>,
    data: &[[f64; N]],
) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = data.iter().flatten().copied().collect();
    Array2::from_shape_vec((data.len(), N), flat)
        .expect("rows of N")
        .into_pyarray(py)
}

pub(crate) fn column<'py>(py: Python<'py>, data: &[f64]) -> Bound<'py, PyArray1<f64>> {
    Array1::from_vec(data.to_vec()).into_pyarray(py)
}

/// Signed distance (metres, positive inside) of each ground point `points` (N×2, one per
/// sample of `pattern`) to that sample's support polygon, as a NumPy array (N): the `margins`
/// of `Walk`, `WalkStepper` and `GazeWalk`.
pub(crate) fn support_margins<'py>(
    py: Python<'py>,
    pattern: &Pattern,
    sole: &SoleRectangle,
    points: &PyReadonlyArray2<'_, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let points = points.as_array();
    if points.shape() != [pattern.len(), 2] {
        return Err(value_error(format!(
            "points: expected shape ({}, 2), got {:?}",
            pattern.len(),
            points.shape()
        )));
    }
    let margins: Vec<f64> = (0..pattern.len())
        .map(|k| {
            let polygon = support_polygon(&pattern.feet_on_ground(k), sole);
            signed_distance(&polygon, [points[(k, 0)], points[(k, 1)]])
        })
        .collect();
    Ok(column(py, &margins))
}

/// The cart-table ZMP's distance to the support polygon at every sample (metres, positive
/// inside).
fn zmp_margins(pattern: &Pattern, sole: &SoleRectangle) -> Vec<f64> {
    (0..pattern.len())
        .map(|k| pattern.support_margin(k, sole))
        .collect()
}

/// The pattern's arrays, one row per sample: `t` (N), `com` (the pattern's CoM, N×3), `zmp`
/// (cart-table, N×2) and `zmp_margin` (its distance to the support polygon, N; positive
/// inside): the `pattern_arrays` of `WalkStepper` and `GazeWalk`.
pub(crate) fn pattern_arrays<'py>(
    py: Python<'py>,
    pattern: &Pattern,
    sole: &SoleRectangle,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t", column(py, &pattern.t))?;
    d.set_item("com", rows(py, &pattern.com))?;
    d.set_item("zmp", rows(py, &pattern.zmp))?;
    d.set_item("zmp_margin", column(py, &zmp_margins(pattern, sole)))?;
    Ok(d)
}

/// A whole-body walk: the pattern and the motion tracking it.
#[pyclass(module = "vigil._core.walk", name = "Walk")]
struct PyWalk {
    pattern: Pattern,
    motion: WholeBodyMotion,
    sole: SoleRectangle,
    params: TrackingParams,
    root_body: String,
}

#[pymethods]
impl PyWalk {
    /// Number of samples N.
    fn __len__(&self) -> usize {
        self.pattern.len()
    }

    /// NumPy arrays, one row per sample: `t`, `com` (pattern CoM, N×3), `com_achieved` (N×3),
    /// `zmp_ref`, `zmp` (cart-table, N×2), `support` (0 double, 1 left, 2 right), `left_foot`,
    /// `right_foot` (achieved site poses, N×7), `left_foot_ref`, `right_foot_ref` (the
    /// pattern's, N×7), `q` (N×nq), `foot_position_error`, `foot_rotation_error`, `com_error`
    /// (N), `zmp_margin` (cart-table ZMP to the support polygon, N; positive inside).
    fn arrays<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (p, m) = (&self.pattern, &self.motion);
        let d = PyDict::new(py);
        d.set_item("t", column(py, &p.t))?;
        d.set_item("com", rows(py, &p.com))?;
        d.set_item("com_achieved", rows(py, &m.com))?;
        d.set_item("zmp_ref", rows(py, &p.zmp_reference))?;
        d.set_item("zmp", rows(py, &p.zmp))?;
        let support: Vec<u8> = p.support.iter().map(|s| s.code()).collect();
        d.set_item("support", Array1::from_vec(support).into_pyarray(py))?;
        d.set_item("left_foot", rows(py, &m.left_foot))?;
        d.set_item("right_foot", rows(py, &m.right_foot))?;
        let reference = |states: &[vigil_wholebody::pattern::FootState]| -> Vec<[f64; 7]> {
            states
                .iter()
                .map(|s| {
                    let [x, y, z] = s.position;
                    let [qw, qx, qy, qz] = s.quaternion;
                    [x, y, z, qw, qx, qy, qz]
                })
                .collect()
        };
        d.set_item("left_foot_ref", rows(py, &reference(&p.left_foot)))?;
        d.set_item("right_foot_ref", rows(py, &reference(&p.right_foot)))?;
        let q = Array2::from_shape_vec((m.len(), m.nq), m.q.clone()).map_err(value_error)?;
        d.set_item("q", q.into_pyarray(py))?;
        d.set_item("foot_position_error", column(py, &m.foot_position_error))?;
        d.set_item("foot_rotation_error", column(py, &m.foot_rotation_error))?;
        d.set_item("com_error", column(py, &m.com_error))?;
        d.set_item("zmp_margin", column(py, &zmp_margins(p, &self.sole)))?;
        Ok(d)
    }

    /// The tracking summary: tolerances, max errors, every miss (sample, time, task, errors),
    /// the joint-limit report, speeds, the cart-table ZMP tracking error and margin.
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (p, m) = (&self.pattern, &self.motion);
        let d = PyDict::new(py);
        d.set_item("samples", p.len())?;
        d.set_item("sample_period", p.sample_period)?;
        d.set_item("footprints", p.footsteps.len())?;
        d.set_item("root_body", &self.root_body)?;
        d.set_item("sole", [self.sole.length, self.sole.width])?;
        let tol = PyDict::new(py);
        tol.set_item("foot_position", self.params.position_tolerance)?;
        tol.set_item("foot_rotation", self.params.rotation_tolerance)?;
        tol.set_item("com", self.params.com_tolerance)?;
        d.set_item("tolerance", tol)?;
        d.set_item(
            "com_task",
            if self.params.planar_com { "2-D" } else { "3-D" },
        )?;
        let max = PyDict::new(py);
        max.set_item("foot_position", m.max_foot_position_error())?;
        max.set_item("foot_rotation", m.max_foot_rotation_error())?;
        max.set_item("com", m.max_com_error())?;
        d.set_item("max_tracking_error", max)?;
        let misses = PyList::empty(py);
        for v in &m.violations {
            let e = PyDict::new(py);
            e.set_item("sample", v.sample)?;
            e.set_item("time", v.time)?;
            e.set_item("task", v.task)?;
            e.set_item("position", v.position)?;
            e.set_item("rotation", v.rotation)?;
            misses.append(e)?;
        }
        d.set_item("misses", misses)?;
        let limits = PyDict::new(py);
        limits.set_item("respected", m.joint_limits.respected())?;
        limits.set_item("min_clearance", m.joint_limits.min_clearance)?;
        limits.set_item("joint", &m.joint_limits.joint)?;
        limits.set_item("sample", m.joint_limits.sample)?;
        limits.set_item("clamped_samples", m.joint_limits.clamped_samples)?;
        limits.set_item("max_excess", m.joint_limits.max_excess)?;
        d.set_item("joint_limits", limits)?;
        d.set_item("max_joint_speed", m.max_joint_speed)?;
        d.set_item("speed_limited_samples", m.speed_limited_samples)?;
        d.set_item("settle_iterations", m.settle_iterations)?;
        d.set_item("zmp_tracking_error", p.max_tracking_error())?;
        let (worst, at) = (0..p.len())
            .map(|k| (p.support_margin(k, &self.sole), k))
            .fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a });
        d.set_item("cart_table_margin", worst)?;
        d.set_item("cart_table_margin_sample", at)?;
        Ok(d)
    }

    /// Signed distance (metres, positive inside) of each ground point `points` (N×2, one per
    /// sample) to that sample's support polygon (the pattern's feet on the ground).
    fn margins<'py>(
        &self,
        py: Python<'py>,
        points: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        support_margins(py, &self.pattern, &self.sole, &points)
    }

    /// The support polygon at sample `k` (counter-clockwise corners, M×2, world frame).
    fn support_polygon<'py>(
        &self,
        py: Python<'py>,
        k: usize,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        if k >= self.pattern.len() {
            return Err(value_error(format!(
                "sample {k} out of range (N = {})",
                self.pattern.len()
            )));
        }
        Ok(rows(
            py,
            &support_polygon(&self.pattern.feet_on_ground(k), &self.sole),
        ))
    }

    /// The footprints the pattern was generated from.
    fn footprints(&self) -> Vec<PyFootprint> {
        self.pattern
            .footsteps
            .iter()
            .copied()
            .map(PyFootprint)
            .collect()
    }
}

/// The pattern of `footprints` (`Footprint`s or `(foot, x, y, theta)` tuples) for `model`,
/// with the parameters it was generated with; ValueError naming a bad footprint or parameter.
pub(crate) fn pattern_for(
    model: &Model,
    footprints: Vec<FootprintArg>,
    step_period: Option<f64>,
    double_support_ratio: Option<f64>,
    step_height: Option<f64>,
) -> PyResult<(Pattern, PatternParams)> {
    let steps = geom::footprints(footprints)?;
    let mut params = pattern_params_for(model).map_err(value_error)?;
    if let Some(v) = step_period {
        params.timing.step_period = v;
    }
    if let Some(v) = double_support_ratio {
        params.timing.double_support_ratio = v;
    }
    if let Some(v) = step_height {
        params.step_height = v;
    }
    let generator = PatternGenerator::new(params).map_err(value_error)?;
    let pattern = generator.generate(&steps).map_err(value_error)?;
    Ok((pattern, params))
}

/// Generates the pattern for `footprints` (`Footprint`s, or `(foot, x, y, theta)` tuples with
/// foot `"left"` or `"right"`; world frame, metres, radians) with the model at `model_path`
/// (its `home` CoM height and sole) and tracks it with the whole body. Raises ValueError naming the
/// footprint index and the reason for a bad list, OSError for an unreadable model.
#[pyfunction]
#[pyo3(signature = (footprints, model_path, *, step_period=None, double_support_ratio=None,
    step_height=None, planar_com=false, position_tolerance=1e-3, rotation_tolerance=0.01,
    com_tolerance=1e-3))]
#[allow(clippy::too_many_arguments)]
fn track(
    footprints: Vec<FootprintArg>,
    model_path: &str,
    step_period: Option<f64>,
    double_support_ratio: Option<f64>,
    step_height: Option<f64>,
    planar_com: bool,
    position_tolerance: f64,
    rotation_tolerance: f64,
    com_tolerance: f64,
) -> PyResult<PyWalk> {
    let model = load_model(model_path)?;
    let (pattern, params) = pattern_for(
        &model,
        footprints,
        step_period,
        double_support_ratio,
        step_height,
    )?;
    let tracking = TrackingParams {
        position_tolerance,
        rotation_tolerance,
        com_tolerance,
        planar_com,
        ..TrackingParams::default()
    };
    let motion = track_walk(&model, &pattern, &tracking).map_err(value_error)?;
    Ok(PyWalk {
        pattern,
        motion,
        sole: params.sole,
        params: tracking,
        root_body: model.bodies[model.root_body].name.clone(),
    })
}

fn pose(row: &[f64]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(row[0], row[1], row[2]),
        UnitQuaternion::from_quaternion(Quaternion::new(row[3], row[4], row[5], row[6])),
    )
}

/// The benchmark's 4-level stack on the model: (1) `left_foot`, `right_foot` poses + 3-D CoM,
/// rate 10 /s, damping 1e-3; (2) 5 image points on `head_camera` (10 rows), 5 /s, 1e-2;
/// (3) joint limits with a 0.05 rad buffer, 10 /s, 1e-2; (4) the `home` posture, 1 /s, 1e-2.
#[pyclass(module = "vigil._core.walk", name = "SotBenchmark", unsendable)]
struct SotBenchmark {
    model: Model,
    data: Data,
    stack: Stack,
    qdot: DVector<f64>,
    camera: usize,
    points: Vec<Point3<f64>>,
    current: PointFeatures,
    desired: PointFeatures,
    feed: GazeFeed,
}

impl SotBenchmark {
    /// Forward kinematics, the servo's point features of the world points at the camera pose
    /// and their feed into the gaze task, then the solve.
    fn step(&mut self, q: &[f64]) -> PyResult<()> {
        forward_kinematics(&self.model, &mut self.data, q).map_err(value_error)?;
        let pose = self.data.camera_optical_pose(self.camera).inverse();
        self.current
            .set_from_pose(&pose, &self.points)
            .map_err(value_error)?;
        let gaze = self
            .stack
            .task_mut::<GazeTask>(1, 0)
            .ok_or_else(|| value_error("the gaze task is level 1, task 0"))?;
        self.feed
            .feed_visual(gaze, self.current.points(), self.desired.points())
            .map_err(value_error)?;
        self.stack
            .solve(&self.model, &self.data, &mut self.qdot)
            .map_err(value_error)
    }
}

#[pymethods]
impl SotBenchmark {
    /// `feet`: 2×7 target poses (left, right; position + quaternion w, x, y, z), `com`: target
    /// (3), `points`: n×3 world points, `desired`: n×2 normalised image coordinates (the
    /// servo's point features, fed into a `GazeTask` each step).
    #[new]
    fn new(
        model_path: &str,
        feet: PyReadonlyArray2<'_, f64>,
        com: PyReadonlyArray1<'_, f64>,
        points: PyReadonlyArray2<'_, f64>,
        desired: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<Self> {
        let model = load_model(model_path)?;
        let (feet, com, points, desired) = (
            feet.as_array(),
            com.as_array(),
            points.as_array(),
            desired.as_array(),
        );
        if feet.shape() != [2, 7] || com.len() != 3 || points.ncols() != 3 || desired.ncols() != 2 {
            return Err(value_error(
                "feet must be 2×7, com 3, points n×3, desired n×2",
            ));
        }
        let foot = |i: usize| pose(&feet.row(i).to_vec());
        let site = |name: &str| model.site_id(name).map(Frame::Site).map_err(value_error);
        let top: Vec<Box<dyn Task>> = vec![
            Box::new(FramePoseTask::new(
                &model,
                "left foot",
                site("left_foot")?,
                foot(0),
            )),
            Box::new(FramePoseTask::new(
                &model,
                "right foot",
                site("right_foot")?,
                foot(1),
            )),
            Box::new(ComTask::new(
                &model,
                Vector3::new(com[0], com[1], com[2]),
                false,
            )),
        ];
        let camera = model.camera_id("head_camera").map_err(value_error)?;
        let n = points.nrows();
        if n == 0 || desired.nrows() != n {
            return Err(value_error(format!(
                "points ({n}) and desired ({}) must have the same number of rows, at least 1",
                desired.nrows()
            )));
        }
        let points: Vec<Point3<f64>> = points
            .rows()
            .into_iter()
            .map(|r| Point3::new(r[0], r[1], r[2]))
            .collect();
        let xy: Vec<[f64; 2]> = desired.rows().into_iter().map(|r| [r[0], r[1]]).collect();
        // The current interaction matrix: the desired depths do not enter the task.
        let mut desired = PointFeatures::new("desired", n);
        desired
            .set_from_image(&xy, &vec![1.0; n])
            .map_err(value_error)?;
        let gaze = GazeTask::new(&model, "gaze", camera, 2 * n).map_err(value_error)?;
        let feed = GazeFeed::new(n, InteractionChoice::Current, DepthChoice::Current)
            .map_err(value_error)?;
        let home = model.keyframe("home").map_err(value_error)?.clone();
        let levels = vec![
            Level::new(top, 10.0, 1e-3),
            Level::new(vec![Box::new(gaze)], 5.0, 1e-2),
            Level::new(
                vec![Box::new(JointLimitTask::new(&model, 0.05))],
                10.0,
                1e-2,
            ),
            Level::new(vec![Box::new(PostureTask::new(&model, home))], 1.0, 1e-2),
        ];
        let stack = Stack::new(&model, levels).map_err(value_error)?;
        Ok(SotBenchmark {
            data: Data::new(&model),
            qdot: DVector::zeros(model.nv),
            model,
            stack,
            camera,
            points,
            current: PointFeatures::new("current", n),
            desired,
            feed,
        })
    }

    /// q̇ (nv, MuJoCo velocity layout) of the stack at configuration `q` (nq): forward
    /// kinematics, then the solve.
    fn solve<'py>(
        &mut self,
        py: Python<'py>,
        q: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.step(&q.as_array().to_vec())?;
        Ok(column(py, self.qdot.as_slice()))
    }

    /// The stacked error of `level` (0 = feet + CoM) at the last solve.
    fn error<'py>(&self, py: Python<'py>, level: usize) -> PyResult<Bound<'py, PyArray1<f64>>> {
        if level >= self.stack.levels().len() {
            return Err(value_error(format!("level {level} out of range")));
        }
        Ok(column(py, self.stack.error(level).as_slice()))
    }

    /// Seconds per step (forward kinematics + solve) over `iterations` steps at `q`, timed
    /// inside Rust (no Python call in the loop).
    fn time_steps(&mut self, q: PyReadonlyArray1<'_, f64>, iterations: usize) -> PyResult<f64> {
        let q = q.as_array().to_vec();
        self.step(&q)?;
        let start = Instant::now();
        for _ in 0..iterations {
            self.step(std::hint::black_box(&q))?;
        }
        Ok(start.elapsed().as_secs_f64() / iterations.max(1) as f64)
    }
}

/// The whole-body walk one control tick at a time (`vigil_wholebody::walk::Stepper`), with an
/// optional gaze slot (a 2-row centering and a `gaze_rows`-row visual task on camera
/// `gaze_camera`, between feet + CoM and joint limits) whose L and e are set before each tick.
#[pyclass(module = "vigil._core.walk", name = "WalkStepper", unsendable)]
struct WalkStepper {
    stepper: Stepper,
    sole: SoleRectangle,
}

/// A (k, 6) interaction matrix and a (k,) error from NumPy, checked; `what` names the call.
fn gaze_arrays(
    what: &str,
    l: &PyReadonlyArrayDyn<'_, f64>,
    e: &PyReadonlyArrayDyn<'_, f64>,
) -> PyResult<(nalgebra::DMatrix<f64>, Vec<f64>)> {
    let (l, e) = (l.as_array(), e.as_array());
    if l.ndim() != 2 || l.shape()[1] != 6 {
        return Err(value_error(format!(
            "{what}: L must have shape (k, 6), got {:?}",
            l.shape()
        )));
    }
    let k = l.shape()[0];
    if e.ndim() != 1 || e.len() != k {
        return Err(value_error(format!(
            "{what}: e must have shape ({k},) (one entry per row of L), got {:?}",
            e.shape()
        )));
    }
    if let Some((i, x)) = l.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(value_error(format!(
            "{what}: L[{}, {}] is {x}, not finite",
            i / 6,
            i % 6
        )));
    }
    if let Some((i, x)) = e.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(value_error(format!("{what}: e[{i}] is {x}, not finite")));
    }
    let m = nalgebra::DMatrix::from_fn(k, 6, |r, c| l[[r, c]]);
    Ok((m, e.iter().copied().collect()))
}

#[pymethods]
impl WalkStepper {
    /// Generates the pattern of `footprints` (as `track`) and settles the robot on its first
    /// stance (sample 0). `gaze_camera` (a camera name, e.g. "head_camera") adds the gaze slot.
    #[new]
    #[pyo3(signature = (footprints, model_path, *, step_period=None, double_support_ratio=None,
        step_height=None, planar_com=false, gaze_camera=None, gaze_rows=16, centering=true,
        gaze_gain=2.0, gaze_damping=1e-2))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        footprints: Vec<FootprintArg>,
        model_path: &str,
        step_period: Option<f64>,
        double_support_ratio: Option<f64>,
        step_height: Option<f64>,
        planar_com: bool,
        gaze_camera: Option<&str>,
        gaze_rows: usize,
        centering: bool,
        gaze_gain: f64,
        gaze_damping: f64,
    ) -> PyResult<Self> {
        let model = load_model(model_path)?;
        let (pattern, params) = pattern_for(
            &model,
            footprints,
            step_period,
            double_support_ratio,
            step_height,
        )?;
        let gaze = match gaze_camera {
            None => None,
            Some(name) => {
                if gaze_rows == 0 {
                    return Err(value_error("gaze_rows must be at least 1"));
                }
                Some(GazeSlot {
                    camera: model.camera_id(name).map_err(value_error)?,
                    visual_rows: gaze_rows,
                    centering,
                    gain: gaze_gain,
                    damping: gaze_damping,
                })
            }
        };
        let tracking = TrackingParams {
            planar_com,
            ..TrackingParams::default()
        };
        let stepper = Stepper::new(model, pattern, tracking, gaze).map_err(value_error)?;
        Ok(WalkStepper {
            stepper,
            sole: params.sole,
        })
    }

    /// The pattern's arrays, one row per sample: `t` (N), `com` (the pattern's CoM, N×3),
    /// `zmp` (cart-table, N×2) and `zmp_margin` (its distance to the support polygon, N;
    /// positive inside).
    fn pattern_arrays<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        pattern_arrays(py, self.stepper.pattern(), &self.sole)
    }

    /// Signed distance (metres, positive inside) of each ground point `points` (N×2, one per
    /// sample) to that sample's support polygon, as `Walk.margins`.
    fn margins<'py>(
        &self,
        py: Python<'py>,
        points: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        support_margins(py, self.stepper.pattern(), &self.sole, &points)
    }

    /// One control tick (dt seconds); returns what it did: `sample`, `t`, `foot_position_error`,
    /// `foot_rotation_error`, `com_error`, `speed` (largest joint speed asked for),
    /// `speed_limited`, `clamp_excess`. ValueError once `done`.
    fn step<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let tick = self.stepper.step().map_err(value_error)?;
        let d = PyDict::new(py);
        d.set_item("sample", tick.sample)?;
        d.set_item("t", tick.time)?;
        let e = tick.errors;
        d.set_item("foot_position_error", e.feet[0].0.max(e.feet[1].0))?;
        d.set_item("foot_rotation_error", e.feet[0].1.max(e.feet[1].1))?;
        d.set_item("com_error", e.com)?;
        d.set_item("speed", tick.speed)?;
        d.set_item("speed_limited", tick.speed_limited)?;
        d.set_item("clamp_excess", tick.clamp_excess)?;
        Ok(d)
    }

    /// The configuration (nq, MuJoCo qpos order).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        column(py, self.stepper.q().as_slice())
    }

    /// The joint velocity of the last tick (nv; zero at sample 0).
    #[getter]
    fn qdot<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        column(py, self.stepper.qdot().as_slice())
    }

    /// The achieved CoM (3, metres).
    #[getter]
    fn com<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        column(py, self.stepper.com().as_slice())
    }

    /// The pattern's cart-table ZMP at the current sample (2, metres).
    #[getter]
    fn zmp<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        column(py, &self.stepper.zmp())
    }

    /// The current time, seconds.
    #[getter]
    fn t(&self) -> f64 {
        self.stepper.time()
    }

    /// The control period, seconds.
    #[getter]
    fn dt(&self) -> f64 {
        self.stepper.dt()
    }

    /// The current pattern sample index.
    #[getter]
    fn sample(&self) -> usize {
        self.stepper.sample()
    }

    /// Number of pattern samples.
    fn __len__(&self) -> usize {
        self.stepper.pattern().len()
    }

    /// Whether the last sample is reached.
    #[getter]
    fn done(&self) -> bool {
        self.stepper.done()
    }

    /// Whether the stepper has a gaze slot.
    #[getter]
    fn has_gaze(&self) -> bool {
        self.stepper.has_gaze()
    }

    /// The optical-frame pose of the gaze camera (or `camera`) in the world, 4×4 (x right,
    /// y down, z forward), at the current configuration.
    #[pyo3(signature = (camera="head_camera"))]
    fn camera_pose<'py>(
        &self,
        py: Python<'py>,
        camera: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let id = self
            .stepper
            .model()
            .camera_id(camera)
            .map_err(value_error)?;
        let m = self.stepper.data().camera_optical_pose(id).to_homogeneous();
        let out = Array2::from_shape_fn((4, 4), |(r, c)| m[(r, c)]);
        Ok(out.into_pyarray(py))
    }

    /// Sets the visual task's interaction matrix `L` (k×6, k ≤ gaze_rows; optical-frame screw
    /// (v, ω)) and error `e` (k) for the next ticks; rows beyond k are inactive.
    #[allow(non_snake_case)]
    fn set_gaze(
        &mut self,
        L: PyReadonlyArrayDyn<'_, f64>,
        e: PyReadonlyArrayDyn<'_, f64>,
    ) -> PyResult<()> {
        let (l, e) = gaze_arrays("set_gaze", &L, &e)?;
        self.stepper
            .set_visual(l.as_view(), &e)
            .map_err(value_error)
    }

    /// The same for the centering task (k ≤ 2).
    #[allow(non_snake_case)]
    fn set_centering(
        &mut self,
        L: PyReadonlyArrayDyn<'_, f64>,
        e: PyReadonlyArrayDyn<'_, f64>,
    ) -> PyResult<()> {
        let (l, e) = gaze_arrays("set_centering", &L, &e)?;
        self.stepper
            .set_centering(l.as_view(), &e)
            .map_err(value_error)
    }

    /// Makes the visual and centering tasks inactive.
    fn clear_gaze(&mut self) -> PyResult<()> {
        self.stepper.clear_gaze().map_err(value_error)
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyWalk>()?;
    m.add_class::<WalkStepper>()?;
    m.add_class::<SotBenchmark>()?;
    m.add_function(wrap_pyfunction!(track, m)?)?;
    Ok(())
}
