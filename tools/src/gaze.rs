//! Python bindings: `vigil._core.gaze`, the closed loop's controller side
//! (`vigil_servo::controller`).
//!
//! - `Schedule(samples, landmarks)`: which landmark guides at each point of the walk.
//! - `GazeWalk(...)`: the whole-body stepper, the schedule and the gaze controller together;
//!   `vigil simulate` calls `step()` once per control tick and `frame(...)` once per rendered
//!   frame.

use crate::camera::PyCamera;
use crate::geom::FootprintArg;
use crate::walk::{
    column, load_model, pattern_arrays, pattern_for, rows, support_margins, value_error,
};
use numpy::ndarray::Array2;
use numpy::prelude::*;
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArrayDyn,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::time::Instant;
use vigil_servo::controller::{
    GazeCommand, GazeController, GazeParams, GazeWalk, Schedule, ScheduleSample, Sighting,
};
use vigil_servo::localize::{DriftCorrection, DriftParams, Localizer, ReanchorParams};
use vigil_servo::predict::PoseSource;
use vigil_vision::GrayView;
use vigil_vision::apriltag::{DetectorOptions, Family};
use vigil_vision::track::{TagTracker, TrackOptions, TrackState, sight_landmark};
use vigil_wholebody::nalgebra::Isometry3;
use vigil_wholebody::pattern::{PatternGenerator, PatternParams, SoleRectangle};
use vigil_wholebody::walk::{
    EstimatorParams, GazeSlot, Sensed, StabilizerParams, Stepper, TrackingParams,
};

fn samples(rows: Vec<(f64, f64, f64, usize)>) -> Vec<ScheduleSample> {
    rows.into_iter()
        .map(|(x, y, theta, landmark)| ScheduleSample {
            x,
            y,
            theta,
            landmark,
        })
        .collect()
}

fn isometry(a: &PyReadonlyArray2<'_, f64>, name: &str) -> PyResult<Isometry3<f64>> {
    let a = a.as_array();
    if a.shape() != [4, 4] {
        return Err(value_error(format!(
            "{name} must be a 4x4 array, got shape {:?}",
            a.shape()
        )));
    }
    let rows = std::array::from_fn(|r| std::array::from_fn(|c| a[[r, c]]));
    vigil_vision::isometry_from_rows(&rows).map_err(|e| value_error(format!("{name}: {e}")))
}

fn matrix<'py>(py: Python<'py>, t: &Isometry3<f64>) -> Bound<'py, PyArray2<f64>> {
    let rows = vigil_vision::rows_from_isometry(t);
    Array2::from_shape_fn((4, 4), |(r, c)| rows[r][c]).into_pyarray(py)
}

/// Which landmark guides at each point of the walk: `samples` are the plan's
/// `(x, y, theta, landmark)` (metres, radians, landmark index below `landmarks`); `at(x, y,
/// heading)` matches the robot's planar pose among the samples ahead of the last one matched.
#[pyclass(module = "vigil._core.gaze", name = "Schedule")]
struct PySchedule(Schedule);

#[pymethods]
impl PySchedule {
    #[new]
    fn new(samples_: Vec<(f64, f64, f64, usize)>, landmarks: usize) -> PyResult<Self> {
        Schedule::new(samples(samples_), landmarks)
            .map(PySchedule)
            .map_err(value_error)
    }

    /// The guiding landmark at the planar pose; moves the schedule forward.
    fn at(&mut self, x: f64, y: f64, heading: f64) -> usize {
        self.0.at(x, y, heading)
    }

    /// The index of the sample last matched.
    #[getter]
    fn cursor(&self) -> usize {
        self.0.cursor()
    }
}

/// The closed loop's controller: a whole-body walk along `footprints` (`Footprint`s or
/// `(foot, x, y, theta)` tuples, as `walk.track`) with the model at `model_path`, its gaze
/// slot on `gaze_camera` (the centering task at rate `gaze_gain`, 1/s), the landmark schedule
/// `schedule` (`(x, y, theta, landmark)` per plan sample) and the landmarks' map poses `map_poses`
/// (world_T_landmark, 4×4 each). `camera` is the head camera's model (vigil._core.camera.Camera:
/// corners in pixels become normalised coordinates through it). `hold`, `predict`, `mu`,
/// `continuity`: the controller's constants (`docs/servo.md`). `servo=False` keeps the
/// posture's gaze (the controller still follows the landmark; a comparison run).
#[pyclass(module = "vigil._core.gaze", name = "GazeWalk", unsendable)]
struct PyGazeWalk {
    walk: GazeWalk,
    camera: vigil_vision::camera::Camera,
    sole: SoleRectangle,
    /// The pattern's parameters (the localizer regenerates with them).
    pattern_params: PatternParams,
    com: Vec<[f64; 3]>,
    seconds: f64,
    /// One tag tracker per (family, tag size): the eye of tag landmarks.
    tags: Vec<(String, f64, TagTracker)>,
}

fn state_name(s: TrackState) -> &'static str {
    match s {
        TrackState::Searching => "searching",
        TrackState::Tracking => "tracking",
        TrackState::Reacquired => "reacquired",
        TrackState::Lost => "lost",
    }
}

/// The controller's answer as Python sees it.
fn answer<'py>(
    py: Python<'py>,
    out: &vigil_servo::controller::GazeFrame,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("source", source_name(out.source))?;
    d.set_item("predicted", out.predicted())?;
    d.set_item("error", out.error_norm())?;
    d.set_item("feature", out.feature)?;
    d.set_item("depth", out.depth)?;
    let command = match out.command {
        GazeCommand::Centering { .. } => "centering",
        GazeCommand::Hold => "hold",
        GazeCommand::Release => "release",
    };
    d.set_item("command", command)?;
    Ok(d)
}

fn source_name(s: PoseSource) -> &'static str {
    match s {
        PoseSource::Measured => "measured",
        PoseSource::Predicted => "predicted",
        PoseSource::Unknown => "unknown",
    }
}

#[pymethods]
impl PyGazeWalk {
    #[new]
    #[pyo3(signature = (footprints, model_path, schedule, map_poses, camera, *,
        gaze_camera="head_camera", gaze_gain=2.0, hold=0.5, predict=3.0, mu=4.0,
        continuity=true, servo=true))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        footprints: Vec<FootprintArg>,
        model_path: &str,
        schedule: Vec<(f64, f64, f64, usize)>,
        map_poses: Vec<PyReadonlyArray2<'_, f64>>,
        camera: PyRef<'_, PyCamera>,
        gaze_camera: &str,
        gaze_gain: f64,
        hold: f64,
        predict: f64,
        mu: f64,
        continuity: bool,
        servo: bool,
    ) -> PyResult<Self> {
        let model = load_model(model_path)?;
        let (pattern, params) = pattern_for(&model, footprints, None, None, None)?;
        let slot = GazeSlot {
            gain: gaze_gain,
            ..GazeSlot::new(model.camera_id(gaze_camera).map_err(value_error)?)
        };
        let stepper = Stepper::new(model, pattern, TrackingParams::default(), Some(slot))
            .map_err(value_error)?;
        let map = map_poses
            .iter()
            .enumerate()
            .map(|(k, a)| isometry(a, &format!("map_poses[{k}]")))
            .collect::<PyResult<Vec<_>>>()?;
        let controller = GazeController::new(
            map,
            GazeParams {
                hold,
                predict,
                mu,
                continuity,
                ..GazeParams::default()
            },
        )
        .map_err(value_error)?;
        let schedule =
            Schedule::new(samples(schedule), controller.landmarks()).map_err(value_error)?;
        let mut walk = GazeWalk::new(stepper, schedule, controller).map_err(value_error)?;
        walk.set_servo(servo).map_err(value_error)?;
        let com = vec![walk.stepper().com().into()];
        Ok(PyGazeWalk {
            walk,
            camera: camera.0,
            sole: params.sole,
            pattern_params: params,
            com,
            seconds: 0.0,
            tags: Vec::new(),
        })
    }

    /// One control tick of the whole body, then the schedule at the new configuration; returns
    /// `(q, guiding)` of the new state (q: nq, MuJoCo qpos order).
    fn step<'py>(&mut self, py: Python<'py>) -> PyResult<(Bound<'py, PyArray1<f64>>, usize)> {
        let guiding = self.walk.step().map_err(value_error)?;
        self.com.push(self.walk.stepper().com().into());
        Ok((column(py, self.walk.stepper().q().as_slice()), guiding))
    }

    /// The frame taken now of the guiding landmark. Seen: `corners` (N×2 pixels, vigil's
    /// pixel-centre convention; their centroid in normalised coordinates is the feature unless
    /// `centre` gives it, e.g. a tag column's axis) and `c_m_o` (its pose, 4×4, or None). Not
    /// seen: no arguments. `confident=False`: the pose gives the depth but is not kept as the
    /// landmark's estimate (an eye unsure of it); `heading=False`: its orientation does not
    /// measure the robot's heading in the drift correction (a model tracker's). Returns `{"source": "measured" | "predicted" | "unknown",
    /// "predicted": bool, "error": ‖feature‖ or None, "feature", "depth", "command":
    /// "centering" | "hold" | "release"}`, the command applied to the gaze tasks.
    #[pyo3(signature = (corners=None, c_m_o=None, centre=None, confident=true, heading=true))]
    fn frame<'py>(
        &mut self,
        py: Python<'py>,
        corners: Option<PyReadonlyArrayDyn<'_, f64>>,
        c_m_o: Option<PyReadonlyArray2<'_, f64>>,
        centre: Option<(f64, f64)>,
        confident: bool,
        heading: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let t0 = Instant::now();
        let sighting = match (corners, centre) {
            (None, None) => None,
            (corners, centre) => {
                let centre = match (centre, corners) {
                    (Some((x, y)), _) => [x, y],
                    (None, Some(c)) => {
                        let c = c.as_array();
                        if c.ndim() != 2 || c.shape()[1] != 2 || c.shape()[0] == 0 {
                            return Err(value_error(format!(
                                "corners must have shape (N ≥ 1, 2), got {:?}",
                                c.shape()
                            )));
                        }
                        let n = c.shape()[0] as f64;
                        let mut m = [0.0; 2];
                        for r in 0..c.shape()[0] {
                            let p = self.camera.unproject([c[[r, 0]], c[[r, 1]]]);
                            m[0] += p[0] / n;
                            m[1] += p[1] / n;
                        }
                        m
                    }
                    (None, None) => unreachable!(),
                };
                let c_m_o = c_m_o.map(|a| isometry(&a, "c_m_o")).transpose()?;
                Some(Sighting {
                    centre,
                    c_m_o,
                    confident,
                    heading,
                })
            }
        };
        let out = self.walk.frame(sighting.as_ref()).map_err(value_error)?;
        self.seconds += t0.elapsed().as_secs_f64();
        answer(py, &out)
    }

    /// The frame `image` (2-D uint8, C-contiguous) taken now, of the guiding landmark when it
    /// is an AprilTag landmark whose faces are `ids` (`family`, detected square `size` metres;
    /// a board, or a column's four faces with its centre `depth` metres behind them): detects
    /// and tracks the tags (libapriltag; one tracker per family and size, kept across frames),
    /// takes the largest detected face of the landmark (`vigil_vision::track::sight_landmark`)
    /// and gives it to the controller, in one call. Returns the controller's answer (as
    /// `frame`) with `seen`, `state` (the face's track state, or "unseen"), `id`, `corners`,
    /// `cMo` (the landmark's pose, 4×4, or None), `centre` and `detections` (every tag
    /// detected: `{id, state, corners}`).
    #[pyo3(signature = (image, family, ids, size, depth=0.0))]
    fn see_tags<'py>(
        &mut self,
        py: Python<'py>,
        image: PyReadonlyArray2<'py, u8>,
        family: &str,
        ids: Vec<u32>,
        size: f64,
        depth: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let shape = image.shape();
        let (h, w) = (shape[0] as u32, shape[1] as u32);
        let data = image
            .as_slice()
            .map_err(|_| value_error("image: must be C-contiguous"))?;
        let view = GrayView::new(data, w, h, w).map_err(value_error)?;
        let k = match self
            .tags
            .iter()
            .position(|(f, s, _)| f == family && *s == size)
        {
            Some(k) => k,
            None => {
                let parsed: Family = family.parse().map_err(value_error)?;
                let tracker = TagTracker::new(
                    parsed,
                    size,
                    self.camera,
                    // as vigil._core.track.TagTracker's defaults: full resolution, one thread
                    DetectorOptions {
                        decimate: 1.0,
                        threads: 1,
                        ..DetectorOptions::default()
                    },
                    TrackOptions::default(),
                )
                .map_err(value_error)?;
                self.tags.push((family.to_string(), size, tracker));
                self.tags.len() - 1
            }
        };
        let observations = self.tags[k].2.process(view, None);
        let t0 = Instant::now();
        let (seen, state) = sight_landmark(&observations, &ids, depth);
        let sighting = seen.map(|s| {
            let centre = s.centre.unwrap_or_else(|| {
                let mut m = [0.0; 2];
                for uv in &s.corners {
                    let p = self.camera.unproject(*uv);
                    m[0] += 0.25 * p[0];
                    m[1] += 0.25 * p[1];
                }
                m
            });
            Sighting {
                centre,
                c_m_o: s.c_m_o,
                confident: true,
                heading: true,
            }
        });
        let out = self.walk.frame(sighting.as_ref()).map_err(value_error)?;
        self.seconds += t0.elapsed().as_secs_f64();
        let d = answer(py, &out)?;
        d.set_item("seen", seen.is_some())?;
        d.set_item("state", state.map_or("unseen", state_name))?;
        d.set_item("id", seen.map(|s| s.id))?;
        d.set_item("corners", seen.map(|s| s.corners))?;
        d.set_item(
            "cMo",
            seen.and_then(|s| s.c_m_o)
                .map(|p| vigil_vision::rows_from_isometry(&p)),
        )?;
        d.set_item("centre", seen.and_then(|s| s.centre))?;
        let detections = observations
            .iter()
            .filter(|(_, o)| o.verdict == vigil_vision::track::Verdict::Detected)
            .map(|(id, o)| {
                let e = PyDict::new(py);
                e.set_item("id", id)?;
                e.set_item("state", state_name(o.state))?;
                e.set_item("corners", o.corners)?;
                Ok(e)
            })
            .collect::<PyResult<Vec<_>>>()?;
        d.set_item("detections", detections)?;
        Ok(d)
    }

    /// The guiding landmark's predicted pose in the camera now (4×4; its last estimate, or its
    /// map pose when not seen since it became the guiding one): where a model tracker is
    /// re-initialised after a loss.
    fn predicted_pose<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.walk.predicted_pose().map(|p| matrix(py, &p))
    }

    /// The guiding landmark's map pose seen from the camera now (4×4).
    fn map_view<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.walk.map_view().map(|p| matrix(py, &p))
    }

    /// The head camera's optical frame in the world (4×4) at the current configuration.
    fn camera_pose<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        matrix(py, &self.walk.camera_pose())
    }

    /// The landmark guiding at the current configuration.
    #[getter]
    fn guiding(&self) -> usize {
        self.walk.guiding()
    }

    /// The configuration (nq, MuJoCo qpos order).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        column(py, self.walk.stepper().q().as_slice())
    }

    /// The current time, seconds.
    #[getter]
    fn t(&self) -> f64 {
        self.walk.stepper().time()
    }

    /// The control period, seconds.
    #[getter]
    fn dt(&self) -> f64 {
        self.walk.stepper().dt()
    }

    /// Number of pattern samples (control ticks of the whole walk).
    fn __len__(&self) -> usize {
        self.walk.stepper().pattern().len()
    }

    /// Whether the last sample is reached.
    #[getter]
    fn done(&self) -> bool {
        self.walk.stepper().done()
    }

    /// Wall-clock seconds spent in the gaze controller (`frame`, and `see_tags` past the tag
    /// detector), the whole-body step excluded.
    #[getter]
    fn seconds(&self) -> f64 {
        self.seconds
    }

    /// The achieved CoM of every tick so far (N×3, metres).
    fn com_log<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows(py, &self.com)
    }

    /// The pattern's `t` (N), `com` (N×3), cart-table `zmp` (N×2) and `zmp_margin` (N, metres,
    /// positive inside the support polygon).
    fn pattern_arrays<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        pattern_arrays(py, self.walk.stepper().pattern(), &self.sole)
    }

    /// One control tick of the dynamic mode from the plant's sensors (MuJoCo's sensordata,
    /// sensor-site frames): `joint_pos` (30 encoders, qpos order), `joint_vel` (30), `gyro`
    /// (3, rad/s), `accel` (3, m/s², +g up at rest), `ft_right`, `ft_left` (6 each: force N
    /// then torque N·m, the foot's wrench on its sole plate). The estimator and the stabiliser
    /// correct the next sample's targets (`stabilize=False`: uncorrected), the stack steps on
    /// the reference model. Returns `(q_ref (37), qdot_ref (36), guiding)`: the joint
    /// servos' references are `q_ref[7:]` (the stack's q, plus the deflection compensation
    /// when `set_servo_stiffness` gave the servos' stiffness) and `qdot_ref[6:]`.
    #[pyo3(signature = (joint_pos, joint_vel, gyro, accel, ft_right, ft_left, *, stabilize=true))]
    #[allow(clippy::too_many_arguments, clippy::type_complexity)]
    fn step_sensed<'py>(
        &mut self,
        py: Python<'py>,
        joint_pos: PyReadonlyArray1<'_, f64>,
        joint_vel: PyReadonlyArray1<'_, f64>,
        gyro: PyReadonlyArray1<'_, f64>,
        accel: PyReadonlyArray1<'_, f64>,
        ft_right: PyReadonlyArray1<'_, f64>,
        ft_left: PyReadonlyArray1<'_, f64>,
        stabilize: bool,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, usize)> {
        let sensed = Sensed {
            joint_pos: joint_pos.as_array().to_vec(),
            joint_vel: joint_vel.as_array().to_vec(),
            gyro: reading::<3>(&gyro, "gyro")?,
            accel: reading::<3>(&accel, "accel")?,
            ft_left: reading::<6>(&ft_left, "ft_left")?,
            ft_right: reading::<6>(&ft_right, "ft_right")?,
        };
        sensed
            .validate(self.walk.stepper().model())
            .map_err(value_error)?;
        let guiding = self
            .walk
            .step_sensed(&sensed, stabilize)
            .map_err(value_error)?;
        self.com.push(self.walk.stepper().com().into());
        Ok((
            column(py, self.walk.servo_reference()),
            column(py, self.walk.stepper().qdot().as_slice()),
            guiding,
        ))
    }

    /// Chooses the dynamic mode's estimator and stabiliser constants (`docs/dynamics.md`):
    /// `estimator` and `stabilizer` map field names of `EstimatorParams` / `StabilizerParams`
    /// to floats; fields not given keep their defaults. Restarts the estimator from the
    /// current reference configuration. An unknown name or a bad value is a ValueError.
    #[pyo3(signature = (estimator=None, stabilizer=None))]
    fn set_dynamics(
        &mut self,
        estimator: Option<std::collections::HashMap<String, f64>>,
        stabilizer: Option<std::collections::HashMap<String, f64>>,
    ) -> PyResult<()> {
        let mut e = EstimatorParams::default();
        for (k, v) in estimator.unwrap_or_default() {
            let slot = match k.as_str() {
                "tilt_time_constant" => &mut e.tilt_time_constant,
                "yaw_time_constant" => &mut e.yaw_time_constant,
                "gravity_band" => &mut e.gravity_band,
                "contact_on" => &mut e.contact_on,
                "contact_off" => &mut e.contact_off,
                "sensor_height" => &mut e.sensor_height,
                "zmp_min_force" => &mut e.zmp_min_force,
                "pivot_odometry" => {
                    e.pivot_odometry = v != 0.0;
                    continue;
                }
                _ => return Err(value_error(format!("estimator: unknown parameter {k:?}"))),
            };
            *slot = v;
        }
        let mut s = StabilizerParams::default();
        for (k, v) in stabilizer.unwrap_or_default() {
            let slot = match k.as_str() {
                "dcm_gain" => &mut s.dcm_gain,
                "dcm_error_limit" => &mut s.dcm_error_limit,
                "com_gain" => &mut s.com_gain,
                "zmp_gain" => &mut s.zmp_gain,
                "com_limit" => &mut s.com_limit,
                "foot_damping" => &mut s.foot_damping,
                "foot_time_constant" => &mut s.foot_time_constant,
                "swing_time_constant" => &mut s.swing_time_constant,
                "foot_rotation_limit" => &mut s.foot_rotation_limit,
                "sole_margin" => &mut s.sole_margin,
                "attitude_gain" => &mut s.attitude_gain,
                "attitude_time_constant" => &mut s.attitude_time_constant,
                "attitude_limit" => &mut s.attitude_limit,
                _ => return Err(value_error(format!("stabilizer: unknown parameter {k:?}"))),
            };
            *slot = v;
        }
        self.walk.set_dynamics(e, s).map_err(value_error)
    }

    /// The joint servos' stiffness per dof (36 floats, N·m/rad, 0 for none; the base's six
    /// are ignored) for the deflection compensation of `step_sensed`, or None to turn it off.
    /// `time_constant` (s) filters the estimated loads.
    #[pyo3(signature = (stiffness=None, time_constant=0.5))]
    fn set_servo_stiffness(
        &mut self,
        stiffness: Option<PyReadonlyArray1<'_, f64>>,
        time_constant: f64,
    ) -> PyResult<()> {
        self.walk
            .set_servo_stiffness(stiffness.map(|k| k.as_array().to_vec()), time_constant)
            .map_err(value_error)
    }

    /// The dynamic mode's last estimate: `base` (7: x y z qw qx qy qz), `base_velocity` (3,
    /// world), `com`, `com_velocity`, `zmp_measured` (2, or None when no foot carries weight),
    /// `contacts` (left, right), `normal_force` (left, right, N), `dcm_error` (2), `zmp_desired`
    /// (2), `com_offset` (2), `foot_rotation` (2×2: left, right; about the sole's x, y),
    /// `attitude` (roll, pitch correction), `drift` (2). None before the first `step_sensed`.
    fn estimate<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some((e, s)) = self.walk.estimate() else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("base", column(py, &e.q.as_slice()[..7]))?;
        d.set_item("base_velocity", column(py, &e.v.as_slice()[..3]))?;
        d.set_item("com", column(py, e.com.as_slice()))?;
        d.set_item("com_velocity", column(py, e.com_velocity.as_slice()))?;
        d.set_item("zmp_measured", e.zmp.map(|z| column(py, &z)))?;
        d.set_item("contacts", (e.contacts[0], e.contacts[1]))?;
        d.set_item("normal_force", (e.normal_force[0], e.normal_force[1]))?;
        d.set_item("dcm_error", column(py, &s.dcm_error))?;
        d.set_item("zmp_desired", column(py, &s.zmp_desired))?;
        d.set_item("com_offset", column(py, &s.com_offset))?;
        d.set_item("foot_rotation", rows(py, &s.foot_rotation))?;
        d.set_item("attitude", column(py, &s.attitude))?;
        d.set_item("drift", column(py, &s.drift))?;
        Ok(Some(d))
    }

    /// Chooses the dynamic mode's drift correction (`docs/dynamics.md`, "Drift"): `mode`
    /// `"landmark"` (the estimator's drift corrected by confident landmark sightings),
    /// `"odometry"` (the estimator's alone) or `"off"`; the correction filter's `gain`,
    /// `gate_position` (m), `gate_heading` (rad) and `restart_after`; each re-anchoring's
    /// `max_shift` (m), `max_turn` (rad) and `deadband`. The remaining footprints are
    /// re-anchored at each double support's first sample. Bad values are a ValueError.
    #[pyo3(signature = (mode="landmark", *, gain=None, gate_position=None, gate_heading=None,
        restart_after=None, max_shift=None, max_turn=None, deadband=None))]
    #[allow(clippy::too_many_arguments)]
    fn set_drift_correction(
        &mut self,
        mode: &str,
        gain: Option<f64>,
        gate_position: Option<f64>,
        gate_heading: Option<f64>,
        restart_after: Option<usize>,
        max_shift: Option<f64>,
        max_turn: Option<f64>,
        deadband: Option<f64>,
    ) -> PyResult<()> {
        let mode: DriftCorrection = mode.parse().map_err(value_error)?;
        let d = DriftParams::default();
        let drift = DriftParams {
            gain: gain.unwrap_or(d.gain),
            gate_position: gate_position.unwrap_or(d.gate_position),
            gate_heading: gate_heading.unwrap_or(d.gate_heading),
            restart_after: restart_after.unwrap_or(d.restart_after),
        };
        let r = ReanchorParams::default();
        let reanchor = ReanchorParams {
            max_shift: max_shift.unwrap_or(r.max_shift),
            max_turn: max_turn.unwrap_or(r.max_turn),
            deadband: deadband.unwrap_or(r.deadband),
        };
        let generator = PatternGenerator::new(self.pattern_params).map_err(value_error)?;
        let plan = self.walk.stepper().pattern().footsteps.clone();
        let localizer =
            Localizer::new(mode, generator, plan, drift, reanchor).map_err(value_error)?;
        self.walk.set_localizer(Some(localizer));
        Ok(())
    }

    /// The drift correction's state: `mode`, `drift` (x, y, θ: the robot's estimated drift
    /// from the reference model, true = drift ∘ reference), `correction` (the landmark's
    /// correction of the estimator), `applied` (what the remaining footprints are re-anchored
    /// by), `reanchors`, `refused`, `last_refusal`, `accepted` and `rejected` sightings; None
    /// without `set_drift_correction`.
    fn drift<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(l) = self.walk.localizer() else {
            return Ok(None);
        };
        let r = l.report();
        let pose = |p: vigil_geom::Pose2| column(py, &[p.x, p.y, p.theta]);
        let d = PyDict::new(py);
        d.set_item("mode", l.mode().name())?;
        d.set_item("drift", pose(self.walk.drift()))?;
        d.set_item("correction", pose(r.correction))?;
        d.set_item("applied", pose(r.applied))?;
        d.set_item("reanchors", r.reanchors)?;
        d.set_item("refused", r.refused)?;
        d.set_item("last_refusal", r.last_refusal)?;
        d.set_item("accepted", r.sightings.0)?;
        d.set_item("rejected", r.sightings.1)?;
        Ok(Some(d))
    }

    /// Seconds spent so far in the dynamic mode's `estimator`, `stabilizer` (with the
    /// deflection compensation) and `localizer` (re-anchoring), inside `step_sensed`.
    fn stage_seconds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.walk.stage_seconds();
        let d = PyDict::new(py);
        d.set_item("estimator", s.estimator)?;
        d.set_item("stabilizer", s.stabilizer)?;
        d.set_item("localizer", s.localizer)?;
        Ok(d)
    }

    /// Signed distance (metres, positive inside) of ground points (N×2, one per sample) to each
    /// sample's support polygon.
    fn margins<'py>(
        &self,
        py: Python<'py>,
        points: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        support_margins(py, self.walk.stepper().pattern(), &self.sole, &points)
    }
}

/// A sensor reading as a vector of `n` finite floats, or a ValueError naming it.
fn reading<const N: usize>(a: &PyReadonlyArray1<'_, f64>, name: &str) -> PyResult<[f64; N]> {
    let v = a.as_array();
    if v.len() != N {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "{name}: expected {N} values, got {}",
            v.len()
        )));
    }
    Ok(std::array::from_fn(|i| v[i]))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySchedule>()?;
    m.add_class::<PyGazeWalk>()?;
    Ok(())
}
