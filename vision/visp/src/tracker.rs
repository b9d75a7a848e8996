//! Model-based tracking of a CAD-modelled object with ViSP's `vpMbGenericTracker`.

use std::path::Path;

use cxx::UniquePtr;

use crate::error::{Error, Result};
use crate::ffi::bridge;
use nalgebra::Isometry3;
use vigil_vision::GrayView;

use crate::image::to_ffi;
use crate::pose::{from_ffi, read_pose_file, to_ffi as pose_to_ffi};

/// The segments of the CAD model `model` (a `.cao` file) as ViSP parses it, without a
/// tracker settings file: see [`MbtTracker::model_lines`].
pub fn model_lines(model: &Path) -> Result<Vec<[[f64; 3]; 2]>> {
    let model_str = utf8_path(model, "model path")?;
    let mut inner = bridge::new_tracker(false).map_err(Error::visp("vpMbGenericTracker"))?;
    inner
        .pin_mut()
        .load_model(model_str)
        .map_err(|e| Error::Model {
            path: model.to_owned(),
            reason: e.what().to_owned(),
        })?;
    inner
        .model_lines()
        .map(|lines| lines.into_iter().map(|l| [l.a, l.b]).collect())
        .map_err(Error::visp("vpMbGenericTracker::getLline"))
}

/// Projection error (degrees) above which [`MbtTracker::track`] reports the object as lost.
///
/// Calibrated on Debian's `mbt/cube` sequence (`cube.xml`, `tests/tracker.rs`): on 368 frames
/// tracked on the cube (all 218 with edges + KLT, the first 150 with edges only) ViSP's
/// projection error has median 11.5° and maximum 18.9°; on 200 frames tracked from ten wrong
/// initial poses (20°/30° turns, 2–10 cm shifts) and more than 1 cm or 5° off, it has median
/// 37°, and all but one are above 24.7° (the exception: 17.5°, edges only, settled 4 cm off).
/// Blank frames give 44°–90°. 22° lies in the gap between 18.9° and 24.7°.
///
/// Checked against ground truth on `mbt-depth/Castle-simu` (`tests/castle.rs`): every frame
/// more than 1 cm or 5° from the true pose is reported lost; the only false alarms are frame 28
/// (24.3° with edges + KLT, 24.9° with edges only, both 2–3 mm and 2–3° off), the frame from
/// which edge-only tracking diverges. A miss feeds the servo a wrong pose while a false alarm
/// costs one re-initialisation, hence the lower end of the gap.
pub const DEFAULT_LOST_THRESHOLD_DEG: f64 = 22.0;

/// Which visual features the tracker uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Features {
    /// Moving edges along the model's visible lines (`EDGE_TRACKER`).
    Edges,
    /// Moving edges plus KLT points on the visible faces (`EDGE_TRACKER | KLT_TRACKER`), when
    /// ViSP has its KLT module ([`klt_available`]; Debian's ViSP 3.5 has).
    EdgesAndKlt,
}

/// Whether the ViSP this crate was built against has the KLT tracker (`VISP_HAVE_MODULE_KLT`
/// and OpenCV), needed for [`Features::EdgesAndKlt`].
pub fn klt_available() -> bool {
    bridge::klt_available()
}

/// Pinhole intrinsics without distortion, ViSP convention, in pixels: u = u0 + px·x, v = v0 + py·y
/// for normalised coordinates (x, y) = (X/Z, Y/Z) in the camera frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Intrinsics {
    /// Focal length over the pixel width, pixels.
    pub px: f64,
    /// Focal length over the pixel height, pixels.
    pub py: f64,
    /// Principal point column, pixels.
    pub u0: f64,
    /// Principal point row, pixels.
    pub v0: f64,
}

/// A 2D–3D correspondence for [`MbtTracker::init_from_points`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointCorrespondence {
    /// The point's image position (u, v), pixels.
    pub pixel: [f64; 2],
    /// The point in the object (CAD model) frame, metres.
    pub object: [f64; 3],
}

/// The outcome of tracking one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackResult {
    /// `ᶜMₒ` after this frame: object frame to camera frame, metres. When ViSP hands back a
    /// matrix that is not a rigid transform, the pose before the frame (and `lost`).
    pub c_m_o: Isometry3<f64>,
    /// Mean angle (degrees, 0–90) between the model's projected edges and the image gradient
    /// at their sample points: ViSP's `computeCurrentProjectionError` at `c_m_o`.
    pub projection_error: f64,
    /// Whether the tracker lost the object: ViSP gave up on the frame, or the projection error
    /// exceeds the tracker's threshold ([`MbtTracker::lost_threshold`]), or is not finite.
    pub lost: bool,
    /// ViSP's message when it gave up on the frame (e.g. too few moving edges).
    pub failure: Option<String>,
}

/// A model-based tracker for one CAD-modelled object seen by one camera: ViSP's
/// `vpMbGenericTracker`, configured by a settings XML (moving edges, KLT, camera, clipping) and a
/// `.cao` model. Initialise it with a pose or 2D–3D correspondences, then call
/// [`track`](Self::track) on each frame; after a lost verdict, re-initialise it.
pub struct MbtTracker {
    inner: UniquePtr<bridge::Tracker>,
    lost_threshold: f64,
    /// The last valid pose (initialisation or tracked frame).
    last_pose: Option<Isometry3<f64>>,
}

impl std::fmt::Debug for MbtTracker {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MbtTracker")
            .field("intrinsics", &self.intrinsics())
            .field("lost_threshold", &self.lost_threshold)
            .finish()
    }
}

fn utf8_path<'p>(path: &'p Path, input: &'static str) -> Result<&'p str> {
    std::fs::metadata(path).map_err(|source| Error::Io {
        path: path.to_owned(),
        source,
    })?;
    path.to_str().ok_or_else(|| Error::InvalidInput {
        input,
        reason: format!("path {} is not UTF-8", path.display()),
    })
}

impl MbtTracker {
    /// Loads the tracker settings (`settings`, ViSP XML such as `mbt/cube.xml`, which also holds
    /// the camera intrinsics) and the CAD model (`model`, a `.cao` file; object frame, metres).
    pub fn new(settings: &Path, model: &Path, features: Features) -> Result<Self> {
        let settings_str = utf8_path(settings, "settings path")?;
        let model_str = utf8_path(model, "model path")?;
        let mut inner = bridge::new_tracker(features == Features::EdgesAndKlt)
            .map_err(Error::visp("vpMbGenericTracker"))?;
        inner
            .pin_mut()
            .load_settings(settings_str)
            .map_err(|e| Error::Settings {
                path: settings.to_owned(),
                reason: e.what().to_owned(),
            })?;
        inner
            .pin_mut()
            .load_model(model_str)
            .map_err(|e| Error::Model {
                path: model.to_owned(),
                reason: e.what().to_owned(),
            })?;
        Ok(Self {
            inner,
            lost_threshold: DEFAULT_LOST_THRESHOLD_DEG,
            last_pose: None,
        })
    }

    /// The segments of the loaded CAD model as ViSP's edge tracker holds them: every 3-D line
    /// of the `.cao` file and every side of its polygonal faces, each once (ends in the object
    /// frame, metres). Cylinders and circles are not included.
    pub fn model_lines(&self) -> Result<Vec<[[f64; 3]; 2]>> {
        let lines = self
            .inner
            .model_lines()
            .map_err(Error::visp("vpMbGenericTracker::getLline"))?;
        Ok(lines.into_iter().map(|l| [l.a, l.b]).collect())
    }

    /// The camera intrinsics read from the settings file.
    pub fn intrinsics(&self) -> Intrinsics {
        let i = self.inner.intrinsics();
        Intrinsics {
            px: i.px,
            py: i.py,
            u0: i.u0,
            v0: i.v0,
        }
    }

    /// The projection error (degrees) above which a frame is reported lost.
    pub fn lost_threshold(&self) -> f64 {
        self.lost_threshold
    }

    /// Sets the lost threshold (degrees, in (0, 90]).
    pub fn set_lost_threshold(&mut self, degrees: f64) -> Result<()> {
        if !(degrees > 0.0 && degrees <= 90.0) {
            return Err(Error::InvalidInput {
                input: "lost threshold",
                reason: format!("{degrees}° is not in (0°, 90°]"),
            });
        }
        self.lost_threshold = degrees;
        Ok(())
    }

    /// The current pose `ᶜMₒ` (metres): the last valid one, the identity before any
    /// initialisation.
    pub fn pose(&self) -> Isometry3<f64> {
        self.last_pose.unwrap_or_else(Isometry3::identity)
    }

    /// (Re-)initialises the tracker at pose `c_m_o` (`ᶜMₒ`, metres) on `image`, e.g. from an
    /// AprilTag pose or a pose predicted from the last one.
    pub fn init_from_pose(&mut self, image: GrayView<'_>, c_m_o: &Isometry3<f64>) -> Result<()> {
        let finite = c_m_o.translation.vector.iter().all(|v| v.is_finite())
            && c_m_o.rotation.coords.iter().all(|v| v.is_finite());
        if !finite {
            return Err(Error::InvalidInput {
                input: "cMo",
                reason: format!("has a non-finite entry: {c_m_o}"),
            });
        }
        self.inner
            .pin_mut()
            .init_from_pose(&to_ffi(&image), &pose_to_ffi(c_m_o))
            .map_err(Error::visp("vpMbGenericTracker::initFromPose"))?;
        self.last_pose = Some(*c_m_o);
        Ok(())
    }

    /// (Re-)initialises the tracker from a ViSP pose file (see [`read_pose_file`]).
    pub fn init_from_pose_file(&mut self, image: GrayView<'_>, path: &Path) -> Result<()> {
        let c_m_o = read_pose_file(path)?;
        self.init_from_pose(image, &c_m_o)
    }

    /// (Re-)initialises the tracker from at least four 2D–3D correspondences (pose by ViSP's
    /// `vpPose`, as `initFromPoints` does after clicks) and returns the pose found, `ᶜMₒ`.
    pub fn init_from_points(
        &mut self,
        image: GrayView<'_>,
        points: &[PointCorrespondence],
    ) -> Result<Isometry3<f64>> {
        if points.len() < 4 {
            return Err(Error::InvalidInput {
                input: "points",
                reason: format!("need at least 4 correspondences, got {}", points.len()),
            });
        }
        if points
            .iter()
            .any(|p| p.pixel.iter().chain(&p.object).any(|v| !v.is_finite()))
        {
            return Err(Error::InvalidInput {
                input: "points",
                reason: "a correspondence has a non-finite coordinate".into(),
            });
        }
        let ffi_points: Vec<bridge::Correspondence> = points
            .iter()
            .map(|p| bridge::Correspondence {
                u: p.pixel[0],
                v: p.pixel[1],
                x: p.object[0],
                y: p.object[1],
                z: p.object[2],
            })
            .collect();
        let pose = self
            .inner
            .pin_mut()
            .init_from_points(&to_ffi(&image), &ffi_points)
            .map_err(Error::visp("vpMbGenericTracker::initFromPoints"))?;
        let pose = from_ffi(pose)?;
        self.last_pose = Some(pose);
        Ok(pose)
    }

    /// Tracks the object in the next frame (same size as the initialisation image).
    ///
    /// A frame on which ViSP gives up is not an error: it comes back with `lost` set and ViSP's
    /// message in `failure`. Errors are for misuse (no initialisation, wrong image size).
    pub fn track(&mut self, image: GrayView<'_>) -> Result<TrackResult> {
        let outcome = self
            .inner
            .pin_mut()
            .track(&to_ffi(&image))
            .map_err(Error::visp("vpMbGenericTracker::track"))?;
        let mut failure = (!outcome.failure.is_empty()).then_some(outcome.failure);
        let error = outcome.projection_error;
        let c_m_o = match from_ffi(outcome.c_m_o) {
            Ok(pose) => {
                self.last_pose = Some(pose);
                pose
            }
            Err(e) => {
                failure = Some(format!("ViSP's pose after the frame is invalid: {e}"));
                self.pose()
            }
        };
        Ok(TrackResult {
            c_m_o,
            projection_error: error,
            lost: failure.is_some() || !error.is_finite() || error > self.lost_threshold,
            failure,
        })
    }
}
