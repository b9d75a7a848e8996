//! Every tag of one family in a sequence: one detector, one [`TagTrack`] per id seen.

use std::collections::BTreeMap;

use nalgebra::Isometry3;

use super::{Observation, TagTrack, TrackOptions};
use crate::apriltag::{Detection, Detector, DetectorOptions, Family};
use crate::camera::Camera;
use crate::{GrayView, VisionError};

/// libapriltag puts the centre of pixel (i, j) at (i + 0.5, j + 0.5); vigil's cameras put it at
/// (i, j). Adding this to libapriltag's corners converts them.
pub const APRILTAG_TO_PIXEL_CENTRE: f64 = -0.5;

/// Tracks all tags of a family through a sequence of frames.
pub struct TagTracker {
    detector: Detector,
    camera: Camera,
    size: f64,
    options: TrackOptions,
    pixel_offset: f64,
    tracks: BTreeMap<u32, TagTrack>,
}

impl TagTracker {
    /// A tracker of `family` tags whose detected square has side `size` metres, seen by
    /// `camera`. `pixel_offset` is added to libapriltag's corners before anything else:
    /// [`APRILTAG_TO_PIXEL_CENTRE`] for a camera calibrated in the pixel-centre convention
    /// (vigil's, OpenCV's), 0 to reproduce ViSP's own AprilTag poses.
    pub fn new(
        family: Family,
        size: f64,
        camera: Camera,
        detector: DetectorOptions,
        options: TrackOptions,
        pixel_offset: f64,
    ) -> Result<Self, VisionError> {
        if !(size.is_finite() && size > 0.0) {
            return Err(VisionError::TagSize { size });
        }
        Ok(TagTracker {
            detector: Detector::new(family, detector)?,
            camera,
            size,
            options,
            pixel_offset,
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
        let offset = self.pixel_offset;
        let detections: Vec<Detection> = self
            .detector
            .detect(image)
            .into_iter()
            .map(|mut d| {
                for c in d.corners.iter_mut().chain(std::iter::once(&mut d.center)) {
                    c[0] += offset;
                    c[1] += offset;
                }
                d
            })
            .collect();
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
