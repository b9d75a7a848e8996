//! Every tag of one family in a sequence: one detector, one [`TagTrack`] per id seen.

use std::collections::BTreeMap;

use nalgebra::Isometry3;

use super::{Observation, TagTrack, TrackOptions};
use crate::apriltag::{Detection, Detector, DetectorOptions, Family};
use crate::camera::Camera;
use crate::{GrayView, VisionError};

/// Tracks all tags of a family through a sequence of frames.
pub struct TagTracker {
    detector: Detector,
    camera: Camera,
    size: f64,
    options: TrackOptions,
    tracks: BTreeMap<u32, TagTrack>,
}

impl TagTracker {
    /// A tracker of `family` tags whose detected square has side `size` metres, seen by
    /// `camera`, which must be in vigil's pixel-centre convention like the detector's corners
    /// (ViSP's AprilTag poses are reproduced by a camera whose principal point is moved by
    /// [`crate::apriltag::LIBAPRILTAG_TO_PIXEL_CENTRE`], since ViSP feeds libapriltag's corners
    /// unconverted to its camera).
    pub fn new(
        family: Family,
        size: f64,
        camera: Camera,
        detector: DetectorOptions,
        options: TrackOptions,
    ) -> Result<Self, VisionError> {
        if !(size.is_finite() && size > 0.0) {
            return Err(VisionError::TagSize { size });
        }
        Ok(TagTracker {
            detector: Detector::new(family, detector)?,
            camera,
            size,
            options,
            tracks: BTreeMap::new(),
        })
    }

    /// Detects in `image` and updates every track: one observation per id seen so far (ids
    /// detected for the first time start a track), in id order.
    pub fn process(
        &mut self,
        image: GrayView<'_>,
        camera_motion: Option<&Isometry3<f64>>,
    ) -> Vec<(u32, Observation)> {
        let detections: Vec<Detection> = self.detector.detect(image);
        let family = self.detector.family();
        for d in &detections {
            self.tracks
                .entry(d.id)
                .or_insert_with(|| TagTrack::new(family, d.id, self.size, self.options));
        }
        self.tracks
            .iter_mut()
            .map(|(&id, track)| (id, track.update(&detections, &self.camera, camera_motion)))
            .collect()
    }
}
