//! [`LandmarkPrediction`]: a landmark's pose when the tracker does not measure it — the last
//! measured pose, fixed in the world, seen from where the camera is now. This is the one
//! landmark prediction of vigil: the tag tracks ([`super::TagTrack`]) compare each detection
//! with it, the gaze controller (`vigil_servo::controller`, re-exported as
//! `vigil_servo::predict`) servoes on it while the landmark is lost, and a lost model tracker
//! restarts from it.

use nalgebra::Isometry3;

/// Where the pose of the current frame came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PoseSource {
    /// Measured in this frame.
    Measured,
    /// Predicted from the last measurement (or the map) and the camera's motion since.
    Predicted,
    /// Never measured and no prior: nothing to servo on.
    Unknown,
}

/// Keeps the landmark's pose in the world, `wMo = wMc · cMo`, from its last measurement (`wMc`:
/// world → optical frame of the camera, from the kinematics; `cMo`: the tracker's landmark
/// pose), or a prior (the landmark's map pose) until it is measured. With no measurement in a
/// frame it predicts `cMo = wMc(now)⁻¹ · wMo`: a static landmark seen from where the camera is
/// now. A re-detection replaces the prediction; the prediction error is only the landmark's own
/// motion and the kinematics' error, so the switch back has no jump beyond it.
#[derive(Clone, Copy, Debug, Default)]
pub struct LandmarkPrediction {
    world: Option<Isometry3<f64>>,
    measured: bool,
}

impl LandmarkPrediction {
    /// Nothing measured yet, no prior.
    pub fn new() -> Self {
        Self::default()
    }

    /// Nothing measured yet; `w_m_o` (e.g. the map pose) is predicted until a measurement.
    pub fn with_prior(w_m_o: Isometry3<f64>) -> Self {
        LandmarkPrediction {
            world: Some(w_m_o),
            measured: false,
        }
    }

    /// This frame's landmark pose from `measured` (the tracker's `cMo`, `None` when it reports
    /// the landmark lost) and the camera pose `w_m_c` now, with where it came from.
    pub fn update(
        &mut self,
        measured: Option<Isometry3<f64>>,
        w_m_c: &Isometry3<f64>,
    ) -> (Option<Isometry3<f64>>, PoseSource) {
        match (measured, self.world) {
            (Some(c_m_o), _) => {
                self.world = Some(w_m_c * c_m_o);
                self.measured = true;
                (Some(c_m_o), PoseSource::Measured)
            }
            (None, Some(w_m_o)) => (Some(w_m_c.inverse() * w_m_o), PoseSource::Predicted),
            (None, None) => (None, PoseSource::Unknown),
        }
    }

    /// The predicted `cMo` from the camera pose `w_m_c`, without a measurement.
    pub fn predict(&self, w_m_c: &Isometry3<f64>) -> Option<Isometry3<f64>> {
        self.world.map(|w_m_o| w_m_c.inverse() * w_m_o)
    }

    /// The landmark's pose in the world, `wMo`, when known (measured or prior).
    pub fn world_pose(&self) -> Option<Isometry3<f64>> {
        self.world
    }

    /// Whether the pose kept comes from a measurement (not only the prior).
    pub fn measured(&self) -> bool {
        self.measured
    }

    /// Forgets the last measurement and the prior (a new target landmark).
    pub fn reset(&mut self) {
        *self = Self::default();
    }
}
