//! The pinhole camera with optional lens distortion.

use crate::VisionError;

/// Lens distortion, applied to normalized coordinates before the intrinsics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Distortion {
    /// An ideal pinhole.
    None,
    /// ViSP's radial model: `kud` distorts (meter → pixel), `kdu` undistorts (pixel → meter,
    /// ViSP's own approximation, see [`Camera::visp_pixel_to_meter`]).
    Visp { kud: f64, kdu: f64 },
    /// OpenCV's radial-tangential model `k1, k2, p1, p2, k3`.
    OpenCv {
        k1: f64,
        k2: f64,
        p1: f64,
        p2: f64,
        k3: f64,
    },
}

/// A calibrated camera: intrinsics in pixels, optional image size, distortion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Image size (width, height) in pixels, when the calibration records it.
    pub size: Option<[u32; 2]>,
    /// Focal lengths in pixels (ViSP px, py; OpenCV fx, fy).
    pub px: f64,
    pub py: f64,
    /// Principal point in pixels (ViSP u0, v0; OpenCV cx, cy).
    pub u0: f64,
    pub v0: f64,
    pub distortion: Distortion,
}

/// Radial-tangential coefficients shared by both conventions (ViSP's is k1 = kud alone).
#[derive(Clone, Copy)]
struct Coeffs {
    k1: f64,
    k2: f64,
    k3: f64,
    p1: f64,
    p2: f64,
}

impl Coeffs {
    /// Distorted normalized point and the 2×2 Jacobian d(xd, yd)/d(x, y), row-major.
    fn apply(&self, x: f64, y: f64) -> ([f64; 2], [f64; 4]) {
        let Coeffs { k1, k2, k3, p1, p2 } = *self;
        let r2 = x * x + y * y;
        let radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
        let d = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);
        let xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
        let yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
        let cross = 2.0 * d * x * y;
        let jac = [
            radial + 2.0 * d * x * x + 2.0 * p1 * y + 6.0 * p2 * x,
            cross + 2.0 * p1 * x + 2.0 * p2 * y,
            cross + 2.0 * p1 * x + 2.0 * p2 * y,
            radial + 2.0 * d * y * y + 6.0 * p1 * y + 2.0 * p2 * x,
        ];
        ([xd, yd], jac)
    }
}

impl Camera {
    /// A camera from ViSP parameters; `kud_kdu` adds ViSP's radial distortion.
    pub fn from_visp(
        px: f64,
        py: f64,
        u0: f64,
        v0: f64,
        kud_kdu: Option<(f64, f64)>,
    ) -> Result<Camera, VisionError> {
        let distortion =
            kud_kdu.map_or(Distortion::None, |(kud, kdu)| Distortion::Visp { kud, kdu });
        Camera::new(None, px, py, u0, v0, distortion)
    }

    /// A camera from OpenCV parameters: camera matrix entries and `[k1, k2, p1, p2, k3]`.
    pub fn from_opencv(
        fx: f64,
        fy: f64,
        cx: f64,
        cy: f64,
        dist: [f64; 5],
    ) -> Result<Camera, VisionError> {
        let [k1, k2, p1, p2, k3] = dist;
        let distortion = if dist.iter().all(|&k| k == 0.0) {
            Distortion::None
        } else {
            Distortion::OpenCv { k1, k2, p1, p2, k3 }
        };
        Camera::new(None, fx, fy, cx, cy, distortion)
    }

    /// An ideal camera of `width × height` pixels with vertical field of view `fovy` (radians),
    /// square pixels and the principal point at the image centre — MuJoCo's camera model, in
    /// the pixel-centre convention.
    pub fn from_fovy(width: u32, height: u32, fovy: f64) -> Result<Camera, VisionError> {
        if !(fovy > 0.0 && fovy < std::f64::consts::PI) {
            return Err(VisionError::CameraParameter {
                field: "fovy",
                reason: format!("must lie in (0, π) radians, got {fovy}"),
            });
        }
        let f = (height as f64 / 2.0) / (fovy / 2.0).tan();
        let cam = Camera::new(
            Some([width, height]),
            f,
            f,
            width as f64 / 2.0 - 0.5,
            height as f64 / 2.0 - 0.5,
            Distortion::None,
        )?;
        Ok(cam)
    }

    /// Checks and assembles the parameters.
    pub fn new(
        size: Option<[u32; 2]>,
        px: f64,
        py: f64,
        u0: f64,
        v0: f64,
        distortion: Distortion,
    ) -> Result<Camera, VisionError> {
        for (field, v) in [("px", px), ("py", py)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(VisionError::CameraParameter {
                    field,
                    reason: format!(
                        "focal length must be a positive finite number of pixels, got {v}"
                    ),
                });
            }
        }
        for (field, v) in [("u0", u0), ("v0", v0)] {
            if !v.is_finite() {
                return Err(VisionError::CameraParameter {
                    field,
                    reason: format!("must be finite, got {v}"),
                });
            }
        }
        let coeffs: &[(&'static str, f64)] = match &distortion {
            Distortion::None => &[],
            Distortion::Visp { kud, kdu } => &[("kud", *kud), ("kdu", *kdu)],
            Distortion::OpenCv { k1, k2, p1, p2, k3 } => &[
                ("k1", *k1),
                ("k2", *k2),
                ("p1", *p1),
                ("p2", *p2),
                ("k3", *k3),
            ],
        };
        if let Some((field, v)) = coeffs.iter().find(|(_, v)| !v.is_finite()) {
            return Err(VisionError::CameraParameter {
                field,
                reason: format!("distortion coefficient must be finite, got {v}"),
            });
        }
        if let Some([w, h]) = size
            && (w == 0 || h == 0)
        {
            return Err(VisionError::CameraParameter {
                field: "size",
                reason: format!("image size must be positive, got {w}×{h}"),
            });
        }
        Ok(Camera {
            size,
            px,
            py,
            u0,
            v0,
            distortion,
        })
    }

    fn coeffs(&self) -> Option<Coeffs> {
        match self.distortion {
            Distortion::None => None,
            Distortion::Visp { kud, .. } => Some(Coeffs {
                k1: kud,
                k2: 0.0,
                k3: 0.0,
                p1: 0.0,
                p2: 0.0,
            }),
            Distortion::OpenCv { k1, k2, p1, p2, k3 } => Some(Coeffs { k1, k2, k3, p1, p2 }),
        }
    }

    /// The same camera without distortion.
    pub fn undistorted(&self) -> Camera {
        Camera {
            distortion: Distortion::None,
            ..*self
        }
    }

    /// Pixel of a normalized (undistorted) point `(x/z, y/z)`.
    pub fn normalized_to_pixel(&self, xy: [f64; 2]) -> [f64; 2] {
        let [xd, yd] = match self.coeffs() {
            None => xy,
            Some(c) => c.apply(xy[0], xy[1]).0,
        };
        [self.u0 + self.px * xd, self.v0 + self.py * yd]
    }

    /// Normalized (undistorted) point of a pixel: the exact inverse of
    /// [`Camera::normalized_to_pixel`], by Newton iterations when there is distortion.
    pub fn pixel_to_normalized(&self, uv: [f64; 2]) -> [f64; 2] {
        let xd = (uv[0] - self.u0) / self.px;
        let yd = (uv[1] - self.v0) / self.py;
        let Some(c) = self.coeffs() else {
            return [xd, yd];
        };
        let (mut x, mut y) = (xd, yd);
        for _ in 0..50 {
            let ([fx, fy], j) = c.apply(x, y);
            let (ex, ey) = (fx - xd, fy - yd);
            let det = j[0] * j[3] - j[1] * j[2];
            let dx = (j[3] * ex - j[1] * ey) / det;
            let dy = (j[0] * ey - j[2] * ex) / det;
            x -= dx;
            y -= dy;
            if dx.abs().max(dy.abs()) <= 1e-16 * (1.0 + x.abs().max(y.abs())) {
                break;
            }
        }
        [x, y]
    }

    /// Pixel of a point in the camera's optical frame (metres). Errors if z ≤ 0.
    pub fn project(&self, p: [f64; 3]) -> Result<[f64; 2], VisionError> {
        if p[2].is_nan() || p[2] <= 0.0 {
            return Err(VisionError::BehindCamera { z: p[2] });
        }
        Ok(self.normalized_to_pixel([p[0] / p[2], p[1] / p[2]]))
    }

    /// The ray through a pixel, as the point at depth z = 1 in the optical frame.
    pub fn unproject(&self, uv: [f64; 2]) -> [f64; 3] {
        let [x, y] = self.pixel_to_normalized(uv);
        [x, y, 1.0]
    }

    /// ViSP's own pixel → normalized conversion (`vpPixelMeterConversion::convertPoint`): with
    /// distortion it applies `kdu` to the distorted point, which is close to, but not exactly,
    /// the inverse of `kud`.
    pub fn visp_pixel_to_meter(&self, uv: [f64; 2]) -> [f64; 2] {
        let xd = (uv[0] - self.u0) / self.px;
        let yd = (uv[1] - self.v0) / self.py;
        match self.distortion {
            Distortion::Visp { kdu, .. } => {
                let s = 1.0 + kdu * (xd * xd + yd * yd);
                [xd * s, yd * s]
            }
            _ => self.pixel_to_normalized(uv),
        }
    }

    /// Where a pixel of this (distorted) camera lands in the same camera without distortion.
    pub fn undistort_pixel(&self, uv: [f64; 2]) -> [f64; 2] {
        self.undistorted()
            .normalized_to_pixel(self.pixel_to_normalized(uv))
    }

    /// The 3×3 camera matrix K, row-major.
    pub fn matrix(&self) -> [[f64; 3]; 3] {
        [
            [self.px, 0.0, self.u0],
            [0.0, self.py, self.v0],
            [0.0, 0.0, 1.0],
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cameras() -> Vec<Camera> {
        vec![
            Camera::from_visp(547.7, 542.1, 338.7, 234.5, None).unwrap(),
            Camera::from_visp(600.0, 590.0, 320.0, 240.0, Some((-0.2, 0.21))).unwrap(),
            Camera::from_opencv(520.0, 515.0, 318.0, 245.0, [-0.28, 0.07, 1e-3, -5e-4, 0.01])
                .unwrap(),
        ]
    }

    fn grid() -> impl Iterator<Item = [f64; 2]> {
        (0..=16).flat_map(|i| (0..=12).map(move |j| [i as f64 * 40.0, j as f64 * 40.0]))
    }

    #[test]
    fn pixel_normalized_round_trip_is_exact_to_1e_12_px() {
        for cam in cameras() {
            for uv in grid() {
                let back = cam.normalized_to_pixel(cam.pixel_to_normalized(uv));
                let err = (back[0] - uv[0]).hypot(back[1] - uv[1]);
                assert!(err < 1e-12, "{cam:?} at {uv:?}: {err}");
            }
        }
    }

    #[test]
    fn project_unproject_round_trip_is_exact() {
        for cam in cameras() {
            for uv in grid() {
                let ray = cam.unproject(uv);
                let p = [ray[0] * 2.5, ray[1] * 2.5, 2.5];
                let back = cam.project(p).unwrap();
                assert!((back[0] - uv[0]).hypot(back[1] - uv[1]) < 1e-12);
            }
        }
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let c = Coeffs {
            k1: -0.28,
            k2: 0.07,
            k3: 0.01,
            p1: 1e-3,
            p2: -5e-4,
        };
        let (x, y, h) = (0.31, -0.22, 1e-6);
        let (_, j) = c.apply(x, y);
        let (px, _) = c.apply(x + h, y);
        let (mx, _) = c.apply(x - h, y);
        let (py, _) = c.apply(x, y + h);
        let (my, _) = c.apply(x, y - h);
        let fd = [
            (px[0] - mx[0]) / (2.0 * h),
            (py[0] - my[0]) / (2.0 * h),
            (px[1] - mx[1]) / (2.0 * h),
            (py[1] - my[1]) / (2.0 * h),
        ];
        for k in 0..4 {
            assert!(
                (j[k] - fd[k]).abs() < 1e-8,
                "entry {k}: {} vs {}",
                j[k],
                fd[k]
            );
        }
    }

    #[test]
    fn visp_kdu_approximates_the_exact_inverse() {
        let cam = Camera::from_visp(600.0, 590.0, 320.0, 240.0, Some((-0.2, 0.21))).unwrap();
        let uv = [560.0, 400.0];
        let exact = cam.pixel_to_normalized(uv);
        let visp = cam.visp_pixel_to_meter(uv);
        let gap = (exact[0] - visp[0]).hypot(exact[1] - visp[1]);
        assert!(gap > 0.0 && gap < 0.01, "gap {gap}");
    }

    #[test]
    fn fovy_camera_matches_mujoco_conventions() {
        let cam = Camera::from_fovy(320, 240, 60f64.to_radians()).unwrap();
        assert!((cam.px - 120.0 / 30f64.to_radians().tan()).abs() < 1e-12);
        assert_eq!([cam.u0, cam.v0], [159.5, 119.5]);
        let top = cam
            .project([0.0, -(30f64.to_radians().tan()), 1.0])
            .unwrap();
        assert!(
            (top[1] - -0.5).abs() < 1e-12,
            "the top edge of the image is v = -0.5"
        );
    }

    #[test]
    fn invalid_parameters_are_rejected_by_name() {
        let err = Camera::from_visp(-1.0, 500.0, 320.0, 240.0, None).unwrap_err();
        assert!(err.to_string().starts_with("camera parameter px:"));
        let err = Camera::from_opencv(500.0, 500.0, 320.0, f64::NAN, [0.0; 5]).unwrap_err();
        assert!(err.to_string().starts_with("camera parameter v0:"));
        let err =
            Camera::from_visp(500.0, 500.0, 320.0, 240.0, Some((f64::INFINITY, 0.0))).unwrap_err();
        assert!(err.to_string().starts_with("camera parameter kud:"));
        assert!(matches!(
            Camera::from_visp(500.0, 500.0, 320.0, 240.0, None)
                .unwrap()
                .project([0.0, 0.0, -1.0]),
            Err(VisionError::BehindCamera { .. })
        ));
    }
}
