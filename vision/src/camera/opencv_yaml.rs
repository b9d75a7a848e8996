//! OpenCV's calibration files (`cv::FileStorage` YAML): `camera_matrix` (3×3) and
//! `distortion_coefficients` (4, 5 or more; k1 k2 p1 p2 [k3]) as `!!opencv-matrix`, and
//! optionally `image_width` / `image_height`; and ROS's camera_info YAML
//! (`camera_calibration_parsers`), which has the same keys as plain mappings plus
//! `distortion_model` (`plumb_bob`, the same k1 k2 p1 p2 k3, or `none`; other models are
//! refused), `camera_name`, `rectification_matrix` and `projection_matrix` (a monocular
//! camera's rectification is the identity; both are ignored).

use std::path::Path;

use yaml_rust2::{Yaml, YamlLoader};

use super::{Camera, Distortion};
use crate::VisionError;

fn field(path: &Path, name: &str, reason: impl Into<String>) -> VisionError {
    VisionError::CameraField {
        path: path.to_path_buf(),
        field: name.to_string(),
        reason: reason.into(),
    }
}

fn as_number(y: &Yaml) -> Option<f64> {
    match y {
        Yaml::Real(_) => y.as_f64(),
        Yaml::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// The elements of an `!!opencv-matrix` mapping, checked against its rows × cols.
fn matrix(path: &Path, doc: &Yaml, name: &str) -> Result<(usize, usize, Vec<f64>), VisionError> {
    let m = &doc[name];
    if m.is_badvalue() {
        return Err(field(path, name, "missing"));
    }
    let dim = |key: &str| {
        m[key]
            .as_i64()
            .filter(|&v| v > 0)
            .map(|v| v as usize)
            .ok_or_else(|| {
                field(
                    path,
                    &format!("{name}.{key}"),
                    "expected a positive integer",
                )
            })
    };
    let (rows, cols) = (dim("rows")?, dim("cols")?);
    let Some(items) = m["data"].as_vec() else {
        return Err(field(
            path,
            &format!("{name}.data"),
            "expected a list of numbers",
        ));
    };
    let data: Vec<f64> = items
        .iter()
        .enumerate()
        .map(|(i, y)| {
            as_number(y).filter(|v| v.is_finite()).ok_or_else(|| {
                field(
                    path,
                    &format!("{name}.data[{i}]"),
                    format!("expected a finite number, got {y:?}"),
                )
            })
        })
        .collect::<Result<_, _>>()?;
    if data.len() != rows * cols {
        return Err(field(
            path,
            &format!("{name}.data"),
            format!(
                "has {} numbers but rows × cols = {rows} × {cols}",
                data.len()
            ),
        ));
    }
    Ok((rows, cols, data))
}

impl Camera {
    /// Reads an OpenCV calibration YAML file (as written by `cv::FileStorage`).
    pub fn from_opencv_yaml(path: impl AsRef<Path>) -> Result<Camera, VisionError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| VisionError::CameraRead {
            path: path.to_path_buf(),
            source,
        })?;
        // OpenCV writes `%YAML:1.0` (not valid YAML) or `%YAML 1.2`; the directive carries
        // nothing we need.
        let body: String = text
            .lines()
            .filter(|l| !l.starts_with("%YAML"))
            .collect::<Vec<_>>()
            .join("\n");
        let docs = YamlLoader::load_from_str(&body).map_err(|e| VisionError::CameraSyntax {
            path: path.to_path_buf(),
            reason: format!("not valid YAML: {e}"),
        })?;
        let Some(doc) = docs.first() else {
            return Err(VisionError::CameraSyntax {
                path: path.to_path_buf(),
                reason: "empty document".into(),
            });
        };
        let ros_model = match &doc["distortion_model"] {
            Yaml::BadValue => None,
            Yaml::String(m) => Some(m.trim().to_string()),
            Yaml::Null => Some(String::new()),
            other => {
                return Err(field(
                    path,
                    "distortion_model",
                    format!("expected a string, got {other:?}"),
                ));
            }
        };
        if let Some(m) = &ros_model
            && !matches!(m.as_str(), "plumb_bob" | "none" | "")
        {
            return Err(field(
                path,
                "distortion_model",
                format!("{m:?} is not supported: vigil reads plumb_bob (k1 k2 p1 p2 k3) and none"),
            ));
        }
        let (rows, cols, k) = matrix(path, doc, "camera_matrix")?;
        if k[0] == 0.0 {
            return Err(field(
                path,
                "camera_matrix",
                "K[0] = 0: the camera is not calibrated",
            ));
        }
        if (rows, cols) != (3, 3) {
            return Err(field(
                path,
                "camera_matrix",
                format!("must be 3 × 3, got {rows} × {cols}"),
            ));
        }
        if k[1] != 0.0 || k[3] != 0.0 || k[6] != 0.0 || k[7] != 0.0 || k[8] != 1.0 {
            return Err(field(
                path,
                "camera_matrix",
                "must be [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] (skew is not supported)",
            ));
        }
        let distortion = if doc["distortion_coefficients"].is_badvalue() {
            Distortion::None
        } else {
            let (_, _, d) = matrix(path, doc, "distortion_coefficients")?;
            if !(d.len() == 4 || d.len() == 5 || d.len() >= 8 && d[5..].iter().all(|&v| v == 0.0)) {
                return Err(field(
                    path,
                    "distortion_coefficients",
                    format!(
                        "expected k1 k2 p1 p2 [k3] (4 or 5 numbers; rational and thin-prism terms must be zero), got {} numbers",
                        d.len()
                    ),
                ));
            }
            let k3 = d.get(4).copied().unwrap_or(0.0);
            if matches!(ros_model.as_deref(), Some("none" | "")) && d.iter().any(|&v| v != 0.0) {
                return Err(field(
                    path,
                    "distortion_coefficients",
                    "distortion_model is none but the coefficients are not all zero",
                ));
            }
            if d.iter().all(|&v| v == 0.0) {
                Distortion::None
            } else {
                Distortion::OpenCv {
                    k1: d[0],
                    k2: d[1],
                    p1: d[2],
                    p2: d[3],
                    k3,
                }
            }
        };
        let size = match (doc["image_width"].as_i64(), doc["image_height"].as_i64()) {
            (Some(w), Some(h)) if w > 0 && h > 0 => Some([w as u32, h as u32]),
            (None, None) => None,
            _ => {
                return Err(field(
                    path,
                    "image_width/image_height",
                    "expected two positive integers",
                ));
            }
        };
        Camera::new(size, k[0], k[4], k[2], k[5], distortion)
            .map_err(|e| field(path, "camera_matrix", e.to_string()))
    }
}
