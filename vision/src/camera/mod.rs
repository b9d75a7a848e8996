//! Camera models: the pinhole projection with or without lens distortion, in ViSP's and
//! OpenCV's conventions, and loaders for their calibration files.
//!
//! Coordinates: a point in the camera's optical frame (x right, y down, z forward, metres)
//! projects to *normalized* coordinates (x/z, y/z), then to pixels (u right, v down; pixel
//! (0, 0) is the centre of the top-left pixel, as in ViSP and OpenCV).
//!
//! - ViSP (`vpCameraParameters`): `u = u0 + px·x·(1 + kud·r²)`, `v = v0 + py·y·(1 + kud·r²)`,
//!   with r² = x² + y² of the undistorted normalized point; ViSP converts pixels back to metres
//!   with a *separate* coefficient, `x = (u − u0)/px · (1 + kdu·r_d²)`, r_d² of the distorted
//!   normalized point. The two formulas are approximations of each other, not inverses:
//!   [`Camera::unproject`] inverts `kud` exactly (Newton), [`Camera::visp_pixel_to_meter`] applies
//!   ViSP's `kdu` formula as ViSP does.
//! - OpenCV (`cv::projectPoints`): `fx, fy, cx, cy` and `k1, k2, p1, p2, k3` (Brown–Conrady
//!   radial-tangential); [`Camera::unproject`] inverts it by Newton iterations to 1e-15.
//!
//! Files: [`Camera::from_visp_xml`] reads both ViSP layouts (a tracker settings file with a
//! `<camera>` block such as `mbt/cube.xml`, and the `<root><camera>…<model>` files that
//! `vpXmlParserCamera` writes); [`Camera::from_opencv_yaml`] reads OpenCV's calibration YAML
//! (`camera_matrix`, `distortion_coefficients`, `image_width`, `image_height`).

mod model;
#[cfg(feature = "io")]
mod opencv_yaml;
#[cfg(feature = "io")]
mod visp_xml;

pub use model::{Camera, Distortion};
