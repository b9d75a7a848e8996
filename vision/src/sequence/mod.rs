//! Recorded image sequences: a folder of images, a printf-style pattern such as
//! `image%04d.pgm`, or a glob such as `frames/*.png`; with optional timestamps, camera file and
//! per-frame ground-truth poses.
//!
//! - **Order**: frames are sorted by file name in natural order (`img2` before `img10`); a
//!   pattern `%0Nd` enumerates consecutive indices from the first file found (0 or 1).
//! - **Timestamps**: a file `timestamps.txt` beside the images, one line per frame, either
//!   `SECONDS` or `FILE_NAME SECONDS` (`#` starts a comment).
//! - **Camera**: `camera.xml` (ViSP) or `camera.yml`/`camera.yaml` (OpenCV) beside the images,
//!   or one given explicitly.
//! - **ViSP datasets** from Debian's `visp-images-data`: [`Sequence::visp_mbt_cube`] (the
//!   `mbt/cube` sequence with its tracker settings camera) and [`Sequence::visp_castle_simu`]
//!   (`mbt-depth/Castle-simu`, with a ground-truth camera pose per frame).

mod pattern;

use std::path::{Path, PathBuf};

use crate::camera::Camera;
use crate::{GrayImage, VisionError};

/// File extensions read as images (case-insensitive).
pub const IMAGE_EXTENSIONS: [&str; 6] = ["png", "pgm", "ppm", "jpg", "jpeg", "pnm"];

/// Root of Debian's `visp-images-data`.
pub const VISP_IMAGES: &str = "/usr/share/visp-images-data/ViSP-images";

/// One frame of a sequence.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Position in the sequence, from 0.
    pub index: usize,
    /// The image file.
    pub path: PathBuf,
    /// Time stamp in seconds, when the sequence has them.
    pub stamp: Option<f64>,
    /// Ground-truth pose of the camera as a row-major 4×4 homogeneous matrix, when the dataset
    /// provides one (see the adapter's documentation for which transform it is).
    pub ground_truth: Option<[[f64; 4]; 4]>,
}

/// An ordered list of image files with optional metadata.
#[derive(Clone, Debug)]
pub struct Sequence {
    /// What the sequence was opened from (folder, pattern or glob).
    pub source: String,
    pub frames: Vec<Frame>,
    pub camera: Option<Camera>,
}

impl Sequence {
    /// Opens a folder, a printf-style pattern (`dir/image%04d.pgm`) or a glob (`dir/*.png`).
    /// A camera file and `timestamps.txt` found beside the images are read too.
    pub fn open(spec: impl AsRef<str>) -> Result<Sequence, VisionError> {
        let spec = spec.as_ref();
        let files = pattern::resolve(spec)?;
        if files.is_empty() {
            return Err(VisionError::SequenceEmpty {
                source_spec: spec.to_string(),
            });
        }
        let dir = files[0].parent().map(Path::to_path_buf).unwrap_or_default();
        let stamps = read_timestamps(&dir, &files)?;
        let camera = find_camera(&dir)?;
        let frames = files
            .into_iter()
            .enumerate()
            .map(|(index, path)| Frame {
                index,
                path,
                stamp: stamps.as_ref().map(|s| s[index]),
                ground_truth: None,
            })
            .collect();
        Ok(Sequence {
            source: spec.to_string(),
            frames,
            camera,
        })
    }

    /// Replaces the camera by the one in `path` (ViSP XML, or OpenCV YAML by extension).
    pub fn with_camera_file(mut self, path: impl AsRef<Path>) -> Result<Sequence, VisionError> {
        self.camera = Some(Camera::from_file(path.as_ref(), None)?);
        Ok(self)
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// Whether the sequence has no frame (never true for an opened sequence).
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// Decodes frame `index` as 8-bit gray.
    pub fn image(&self, index: usize) -> Result<GrayImage, VisionError> {
        let frame = self.frames.get(index).ok_or(VisionError::NoSuchFrame {
            index,
            len: self.frames.len(),
        })?;
        GrayImage::load(&frame.path)
    }

    /// ViSP's `mbt/cube` sequence (Debian `visp-images-data`): 218 frames of a cube, with the
    /// camera of the tracker settings file `mbt/cube.xml`.
    pub fn visp_mbt_cube() -> Result<Sequence, VisionError> {
        let root = Path::new(VISP_IMAGES).join("mbt");
        Sequence::open(root.join("cube/image%04d.pgm").to_string_lossy())?
            .with_camera_file(root.join("cube.xml"))
    }

    /// ViSP's `mbt-depth/Castle-simu` sequence: rendered images of a castle model with the
    /// camera of `Config/chateau.xml` and, per frame, `CameraPose/Camera_NNN.txt`: the
    /// ground-truth pose as ViSP wrote it (a 4×4 matrix, row-major).
    pub fn visp_castle_simu() -> Result<Sequence, VisionError> {
        let root = Path::new(VISP_IMAGES).join("mbt-depth/Castle-simu");
        let mut seq = Sequence::open(root.join("Images/Image_%04d.pgm").to_string_lossy())?
            .with_camera_file(root.join("Config/chateau.xml"))?;
        for frame in &mut seq.frames {
            let pose = root.join(format!("CameraPose/Camera_{:03}.txt", frame.index + 1));
            frame.ground_truth = Some(read_matrix4(&pose)?);
        }
        Ok(seq)
    }
}

fn find_camera(dir: &Path) -> Result<Option<Camera>, VisionError> {
    for name in ["camera.xml", "camera.yml", "camera.yaml"] {
        let p = dir.join(name);
        if p.is_file() {
            return Camera::from_file(&p, None).map(Some);
        }
    }
    Ok(None)
}

fn read_timestamps(dir: &Path, files: &[PathBuf]) -> Result<Option<Vec<f64>>, VisionError> {
    let path = dir.join("timestamps.txt");
    if !path.is_file() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&path).map_err(|source| VisionError::MetadataRead {
        path: path.clone(),
        source,
    })?;
    let bad = |line: usize, reason: String| VisionError::Timestamps {
        path: path.clone(),
        line,
        reason,
    };
    let mut stamps = vec![None; files.len()];
    let mut next = 0;
    for (i, raw) in text.lines().enumerate() {
        let content = raw.split('#').next().unwrap_or("").trim();
        if content.is_empty() {
            continue;
        }
        let fields: Vec<&str> = content.split_whitespace().collect();
        let (slot, value) = match fields.as_slice() {
            [t] => (next, *t),
            [name, t] => {
                let slot = files
                    .iter()
                    .position(|f| f.file_name().and_then(|n| n.to_str()) == Some(*name))
                    .ok_or_else(|| bad(i + 1, format!("no frame named {name:?}")))?;
                (slot, *t)
            }
            _ => {
                return Err(bad(
                    i + 1,
                    "expected `SECONDS` or `FILE_NAME SECONDS`".into(),
                ));
            }
        };
        if slot >= files.len() {
            return Err(bad(
                i + 1,
                format!("more stamps than the {} frames", files.len()),
            ));
        }
        let t: f64 = value
            .parse()
            .ok()
            .filter(|t: &f64| t.is_finite())
            .ok_or_else(|| {
                bad(
                    i + 1,
                    format!("expected a finite number of seconds, got {value:?}"),
                )
            })?;
        stamps[slot] = Some(t);
        next = slot + 1;
    }
    let stamps: Vec<f64> = stamps
        .iter()
        .enumerate()
        .map(|(k, s)| {
            s.ok_or_else(|| {
                bad(
                    0,
                    format!("frame {k} ({}) has no stamp", files[k].display()),
                )
            })
        })
        .collect::<Result<_, _>>()?;
    if let Some(k) = stamps.windows(2).position(|w| w[1] < w[0]) {
        return Err(bad(
            0,
            format!("stamps decrease from frame {k} to frame {}", k + 1),
        ));
    }
    Ok(Some(stamps))
}

fn read_matrix4(path: &Path) -> Result<[[f64; 4]; 4], VisionError> {
    let text = std::fs::read_to_string(path).map_err(|source| VisionError::MetadataRead {
        path: path.to_path_buf(),
        source,
    })?;
    let values: Vec<f64> = text
        .split_whitespace()
        .map(|w| w.parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| VisionError::PoseFile {
            path: path.to_path_buf(),
            reason: format!("not a number: {e}"),
        })?;
    if values.len() != 16 || values.iter().any(|v| !v.is_finite()) {
        return Err(VisionError::PoseFile {
            path: path.to_path_buf(),
            reason: format!(
                "expected 16 finite numbers (a 4×4 matrix), got {}",
                values.len()
            ),
        });
    }
    let mut m = [[0.0; 4]; 4];
    for (k, v) in values.into_iter().enumerate() {
        m[k / 4][k % 4] = v;
    }
    Ok(m)
}
