//! [`LandmarkPrediction`]: the landmark pose to servo on when the tracker loses it — the last
//! measured pose moved by the camera's own motion, known from the kinematics.

use nalgebra::Isometry3;

/// Where the pose of the current frame came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PoseSource {
    /// Measured in this frame.
    Measured,
    /// Predicted from the last measurement and the camera's motion since.
    Predicted,
    /// Never measured: nothing to servo on.
    Unknown,
}

/// Keeps the last measured landmark pose `cMo` with the camera pose `wMc` (world → optical
/// frame of the camera, from the kinematics) it was measured at. With no measurement in a frame
/// it predicts `cMo = wMc(now)⁻¹ · wMc(then) · cMo(then)`: a static landmark seen from where the
/// camera is now. A re-detection replaces the prediction; the prediction error is only the
/// landmark's own motion and the kinematics' error, so the switch back has no jump beyond it.
#[derive(Clone, Copy, Debug, Default)]
pub struct LandmarkPrediction {
    last: Option<(Isometry3<f64>, Isometry3<f64>)>,
}

impl LandmarkPrediction {
    /// Nothing measured yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// This frame's landmark pose from `measured` (the tracker's `cMo`, `None` when it reports
    /// the landmark lost) and the camera pose `w_m_c` now, with where it came from.
    pub fn update(
        &mut self,
        measured: Option<Isometry3<f64>>,
        w_m_c: &Isometry3<f64>,
    ) -> (Option<Isometry3<f64>>, PoseSource) {
        match (measured, self.last) {
            (Some(c_m_o), _) => {
                self.last = Some((c_m_o, *w_m_c));
                (Some(c_m_o), PoseSource::Measured)
            }
            (None, Some((c_m_o, then))) => {
                (Some(w_m_c.inverse() * then * c_m_o), PoseSource::Predicted)
            }
            (None, None) => (None, PoseSource::Unknown),
        }
    }

    /// Forgets the last measurement (a new target landmark).
    pub fn reset(&mut self) {
        self.last = None;
    }
}
