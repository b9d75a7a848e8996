//! Per-landmark tracking state for AprilTag landmarks: search → track → lost → re-acquire.
//!
//! Each frame, [`TagTrack::update`] takes the detector's output for the whole image and
//! returns an [`Observation`] of its one landmark (family, id, size):
//!
//! - **Detected**: the tag's corners and its pose `cMo`. While tracking, the candidate closest
//!   to the *prediction* is kept among the two planar pose solutions and a refinement started
//!   from the prediction (this halves the flips of near-fronto-parallel tags between frames,
//!   AprilTag issue #71; it cannot remove those where noise leaves only the wrong minimum),
//!   unless its reprojection error exceeds the best one's by more than
//!   [`TrackOptions::ambiguity_ratio`].
//! - **Rejected**: the tag was decoded but no pose explains its corners within
//!   [`TrackOptions::max_reprojection_error`], or the pose jumped further from the prediction
//!   than [`TrackOptions::max_jump`] allows: corners are reported, the pose is not.
//! - **Lost**: not detected (occluded, out of view, blurred). No pose is reported, only the
//!   prediction, so a consumer never mistakes a guess for a measurement.
//!
//! [`TagTracker`] runs the detector and one track per id for a whole sequence.
//!
//! Prediction: the last measured pose, moved by the camera's own motion when the caller knows
//! it (`c_k M_c_{k−1}`, e.g. from the robot's kinematics): `ĉ_k M_o = c_k M_c_{k−1} · c_{k−1} M_o`.

mod landmark;
mod predict;
#[cfg(feature = "apriltag")]
mod tags;

use nalgebra::Isometry3;

pub use landmark::{LandmarkSighting, sight_landmark};
pub use predict::{LandmarkPrediction, PoseSource};
#[cfg(feature = "apriltag")]
pub use tags::TagTracker;

use crate::apriltag::{Detection, Family, TagPose, estimate_pose, refine_pose};
use crate::camera::Camera;

/// Where a landmark's track stands after a frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TrackState {
    /// Never measured yet.
    Searching,
    /// Measured in this frame, and in the previous one.
    Tracking,
    /// Measured in this frame after one or more frames without.
    Reacquired,
    /// Not measured in this frame although it was before.
    Lost,
}

/// What happened to the landmark in this frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Verdict {
    /// Detected and its pose measured.
    Detected,
    /// Detected, but its pose is not trusted: the reason says why.
    Rejected(RejectReason),
    /// Not detected.
    NotDetected,
}

/// Why a detected tag's pose was not trusted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RejectReason {
    /// RMS reprojection error in pixels above the limit.
    ReprojectionError(f64),
    /// Distance (metres) and rotation (radians) from the prediction above the limits.
    Jump { translation: f64, rotation: f64 },
    /// The corners admit no pose in front of the camera.
    Degenerate,
}

/// Tuning of the tracker.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackOptions {
    /// Poses whose RMS reprojection error exceeds this (pixels) are rejected. Default 2 px.
    pub max_reprojection_error: f64,
    /// The candidate closest to the prediction is kept unless its error exceeds the best one's
    /// by this factor. Default 1.5: on noisy near-fronto-parallel views a larger factor lets
    /// the track stick to a wrong solution once it has flipped (see the `track` tests).
    pub ambiguity_ratio: f64,
    /// Largest believable change from the prediction per frame elapsed: (metres, radians).
    /// Default (0.3 m, 0.8 rad).
    pub max_jump: (f64, f64),
}

impl Default for TrackOptions {
    fn default() -> Self {
        TrackOptions {
            max_reprojection_error: 2.0,
            ambiguity_ratio: 1.5,
            max_jump: (0.3, 0.8),
        }
    }
}

/// One frame's observation of a landmark.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observation {
    pub state: TrackState,
    pub verdict: Verdict,
    /// The detected corners (libapriltag's order, vigil's pixel-centre convention), when
    /// detected.
    pub corners: Option<[[f64; 2]; 4]>,
    /// The measured pose `cMo` (ViSP tag frame), only for [`Verdict::Detected`].
    pub pose: Option<Isometry3<f64>>,
    /// RMS reprojection error of `pose`, pixels.
    pub error: Option<f64>,
    /// The prediction this frame was compared with, when there was one.
    pub predicted: Option<Isometry3<f64>>,
}

/// The track of one AprilTag landmark.
#[derive(Clone, Debug)]
pub struct TagTrack {
    pub family: Family,
    pub id: u32,
    /// Side of the detected square, metres.
    pub size: f64,
    pub options: TrackOptions,
    state: TrackState,
    /// The landmark's pose kept in the frame of the first camera (`wMo`), predicted at
    /// `camera`, the current camera in that frame (the product of the motions given so far;
    /// the identity when none are).
    prediction: LandmarkPrediction,
    camera: Isometry3<f64>,
    frames_since_measured: u32,
}

impl TagTrack {
    /// A track for tag `id` of `family`, whose detected square has side `size` metres.
    pub fn new(family: Family, id: u32, size: f64, options: TrackOptions) -> Self {
        TagTrack {
            family,
            id,
            size,
            options,
            state: TrackState::Searching,
            prediction: LandmarkPrediction::new(),
            camera: Isometry3::identity(),
            frames_since_measured: 0,
        }
    }

    /// The current state.
    pub fn state(&self) -> TrackState {
        self.state
    }

    /// The last measured pose, moved by the camera motions given since, if any.
    pub fn last_pose(&self) -> Option<Isometry3<f64>> {
        self.prediction.predict(&self.camera)
    }

    /// Updates the track with this frame's detections. `camera` must be in the detections'
    /// pixel-centre convention, like the detections; `camera_motion` is `c_k M_c_{k−1}` when known.
    pub fn update(
        &mut self,
        detections: &[Detection],
        camera: &Camera,
        camera_motion: Option<&Isometry3<f64>>,
    ) -> Observation {
        if let Some(motion) = camera_motion {
            self.camera *= motion.inverse();
        }
        let predicted = self.prediction.predict(&self.camera);
        let found = detections
            .iter()
            .find(|d| d.family == self.family && d.id == self.id);
        let Some(det) = found else {
            self.frames_since_measured += 1;
            if self.state != TrackState::Searching {
                self.state = TrackState::Lost;
            }
            return self.observation(Verdict::NotDetected, None, None, None, predicted);
        };
        let corners = Some(det.corners);
        let verdict = match estimate_pose(&det.corners, self.size, camera) {
            Err(_) => Err(RejectReason::Degenerate),
            Ok(poses) => {
                let best = *poses.best();
                let chosen = match predicted {
                    Some(p) => {
                        // Candidates: the homography solution nearest the prediction, and
                        // the refinement started from the prediction itself (noise can merge
                        // both homography seeds into the wrong planar minimum).
                        let near = *poses.closest_to(&p);
                        let seeded = refine_pose(&det.corners, self.size, camera, &p).ok();
                        let limit = self.options.ambiguity_ratio * best.error.max(1e-6);
                        std::iter::once(near)
                            .chain(seeded)
                            .filter(|c| c.error <= limit)
                            .min_by(|a, b| {
                                let angle = |c: &TagPose| c.c_m_o.rotation.angle_to(&p.rotation);
                                angle(a).total_cmp(&angle(b))
                            })
                            .unwrap_or(best)
                    }
                    None => best,
                };
                let (max_t, max_r) = self.options.max_jump;
                let elapsed = f64::from(self.frames_since_measured.max(1));
                if chosen.error > self.options.max_reprojection_error {
                    Err(RejectReason::ReprojectionError(chosen.error))
                } else if let Some(p) = predicted
                    .filter(|_| matches!(self.state, TrackState::Tracking | TrackState::Reacquired))
                {
                    let translation =
                        (chosen.c_m_o.translation.vector - p.translation.vector).norm();
                    let rotation = chosen.c_m_o.rotation.angle_to(&p.rotation);
                    if translation > max_t * elapsed || rotation > max_r * elapsed {
                        Err(RejectReason::Jump {
                            translation,
                            rotation,
                        })
                    } else {
                        Ok(chosen)
                    }
                } else {
                    Ok(chosen)
                }
            }
        };
        match verdict {
            Ok(pose) => {
                self.state = if self.frames_since_measured > 0 && self.prediction.measured() {
                    TrackState::Reacquired
                } else {
                    TrackState::Tracking
                };
                self.prediction.update(Some(pose.c_m_o), &self.camera);
                self.frames_since_measured = 0;
                self.observation(
                    Verdict::Detected,
                    corners,
                    Some(pose.c_m_o),
                    Some(pose.error),
                    predicted,
                )
            }
            Err(reason) => {
                self.frames_since_measured += 1;
                if self.state != TrackState::Searching {
                    self.state = TrackState::Lost;
                }
                self.observation(Verdict::Rejected(reason), corners, None, None, predicted)
            }
        }
    }

    fn observation(
        &self,
        verdict: Verdict,
        corners: Option<[[f64; 2]; 4]>,
        pose: Option<Isometry3<f64>>,
        error: Option<f64>,
        predicted: Option<Isometry3<f64>>,
    ) -> Observation {
        Observation {
            state: self.state,
            verdict,
            corners,
            pose,
            error,
            predicted,
        }
    }
}
