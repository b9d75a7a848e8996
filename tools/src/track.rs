//! Python bindings: `vigil._core.track`, per-landmark tracking of AprilTags.

use std::sync::Mutex;

use nalgebra::Isometry3;
use numpy::PyReadonlyArray2;
use numpy::prelude::*;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vigil_vision::GrayView;
use vigil_vision::apriltag::{DetectorOptions, Family};
use vigil_vision::track::{
    Observation, RejectReason, TagTracker, TrackOptions, TrackState, Verdict,
};

use crate::camera::PyCamera;

fn matrix(pose: &Isometry3<f64>) -> [[f64; 4]; 4] {
    vigil_vision::rows_from_isometry(pose)
}

fn observation<'py>(py: Python<'py>, id: u32, o: &Observation) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("id", id)?;
    let state = match o.state {
        TrackState::Searching => "searching",
        TrackState::Tracking => "tracking",
        TrackState::Reacquired => "reacquired",
        TrackState::Lost => "lost",
    };
    d.set_item("state", state)?;
    let (verdict, reason) = match o.verdict {
        Verdict::Detected => ("detected", None),
        Verdict::NotDetected => ("not detected", None),
        Verdict::Rejected(RejectReason::Degenerate) => (
            "rejected",
            Some("no pose in front of the camera".to_string()),
        ),
        Verdict::Rejected(RejectReason::ReprojectionError(e)) => {
            ("rejected", Some(format!("reprojection error {e:.2} px")))
        }
        Verdict::Rejected(RejectReason::Jump {
            translation,
            rotation,
        }) => (
            "rejected",
            Some(format!(
                "jump of {translation:.3} m / {:.1}° from the prediction",
                rotation.to_degrees()
            )),
        ),
    };
    d.set_item("verdict", verdict)?;
    d.set_item("reason", reason)?;
    d.set_item("corners", o.corners)?;
    d.set_item("cMo", o.pose.as_ref().map(matrix))?;
    d.set_item("error", o.error)?;
    d.set_item("predicted", o.predicted.as_ref().map(matrix))?;
    Ok(d)
}

/// Tracks every AprilTag of `family` (detected square of side `size` metres) through a
/// sequence seen by `camera`; corners are in vigil's pixel-centre convention, like the camera.
/// `process(image)` returns one dict per id seen so far:
/// `{id, state, verdict, reason, corners, cMo (4x4 row-major, ViSP tag frame, metres) or None,
/// error (px), predicted}`.
#[pyclass(name = "TagTracker", module = "vigil._core.track")]
pub struct PyTagTracker(Mutex<TagTracker>);

#[pymethods]
impl PyTagTracker {
    #[new]
    #[pyo3(signature = (family, size, camera, decimate = 1.0, threads = 1))]
    fn new(
        family: &str,
        size: f64,
        camera: &PyCamera,
        decimate: f32,
        threads: usize,
    ) -> PyResult<Self> {
        let err = |e: vigil_vision::VisionError| PyValueError::new_err(e.to_string());
        let family: Family = family.parse().map_err(err)?;
        let options = DetectorOptions {
            decimate,
            threads,
            ..DetectorOptions::default()
        };
        let tracker = TagTracker::new(family, size, camera.0, options, TrackOptions::default())
            .map_err(err)?;
        Ok(PyTagTracker(Mutex::new(tracker)))
    }

    /// Detects and tracks in `image` (2-D uint8, C-contiguous).
    fn process<'py>(
        &self,
        py: Python<'py>,
        image: PyReadonlyArray2<'py, u8>,
    ) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let shape = image.shape();
        let (h, w) = (shape[0] as u32, shape[1] as u32);
        let data = image
            .as_slice()
            .map_err(|_| PyValueError::new_err("image: must be C-contiguous"))?;
        let view =
            GrayView::new(data, w, h, w).map_err(|e| PyValueError::new_err(e.to_string()))?;
        let observations = {
            let mut tracker = self.0.lock().unwrap_or_else(|p| p.into_inner());
            tracker.process(view, None)
        };
        observations
            .iter()
            .map(|(id, o)| observation(py, *id, o))
            .collect()
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyTagTracker>()
}
