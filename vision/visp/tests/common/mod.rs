//! Shared test helpers: Debian's ViSP dataset paths and a binary-PGM reader.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion};
use vigil_vision::GrayView;

/// Debian `visp-images-data`.
pub fn visp_images() -> PathBuf {
    PathBuf::from("/usr/share/visp-images-data/ViSP-images")
}

/// `mbt/` of the dataset: `cube.xml`, `cube.cao`, `cube.0.pos`, `cube/image%04d.pgm`.
pub fn mbt() -> PathBuf {
    visp_images().join("mbt")
}

/// Number of frames in `mbt/cube`.
pub const CUBE_FRAMES: usize = 218;

/// An owned 8-bit grayscale image.
pub struct Pgm {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<u8>,
}

impl Pgm {
    pub fn view(&self) -> GrayView<'_> {
        GrayView::new(&self.pixels, self.width, self.height, self.width).unwrap()
    }
}

/// Reads a binary (P5) PGM with maxval 255.
pub fn read_pgm(path: &Path) -> Pgm {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut fields = Vec::new();
    let mut at = 0;
    while fields.len() < 4 {
        while bytes[at].is_ascii_whitespace() {
            at += 1;
        }
        if bytes[at] == b'#' {
            while bytes[at] != b'\n' {
                at += 1;
            }
            continue;
        }
        let start = at;
        while !bytes[at].is_ascii_whitespace() {
            at += 1;
        }
        fields.push(String::from_utf8_lossy(&bytes[start..at]).into_owned());
    }
    assert_eq!(fields[0], "P5", "{}: not a binary PGM", path.display());
    assert_eq!(fields[3], "255", "{}: maxval is not 255", path.display());
    let width: u32 = fields[1].parse().unwrap();
    let height: u32 = fields[2].parse().unwrap();
    let pixels = bytes[at + 1..].to_vec();
    assert_eq!(
        pixels.len(),
        (width * height) as usize,
        "{}",
        path.display()
    );
    Pgm {
        width,
        height,
        pixels,
    }
}

/// Frame `index` of `mbt/cube`.
pub fn cube_frame(index: usize) -> Pgm {
    read_pgm(&mbt().join(format!("cube/image{index:04}.pgm")))
}

/// The first `count` frames of `mbt/cube`.
pub fn cube_frames(count: usize) -> Vec<Pgm> {
    (0..count).map(cube_frame).collect()
}

/// Translation distance (metres) and rotation angle (radians) between two poses.
pub fn pose_step(a: &Isometry3<f64>, b: &Isometry3<f64>) -> (f64, f64) {
    let translation = (a.translation.vector - b.translation.vector).norm();
    (translation, a.rotation.angle_to(&b.rotation))
}

/// The row-major homogeneous matrix of a pose (`m[row][col]`).
pub fn rows(p: &Isometry3<f64>) -> [[f64; 4]; 4] {
    vigil_vision::rows_from_isometry(p)
}

/// Rotation by `angle` radians about the unit `axis`, as a 3×3 row-major matrix (Rodrigues).
pub fn rotation(axis: [f64; 3], angle: f64) -> [[f64; 3]; 3] {
    let [x, y, z] = axis;
    let (s, c) = angle.sin_cos();
    let t = 1.0 - c;
    [
        [t * x * x + c, t * x * y - s * z, t * x * z + s * y],
        [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
        [t * x * z - s * y, t * y * z + s * x, t * z * z + c],
    ]
}

/// `t` moved by `translation` (metres, camera frame) and turned by `r` about the object origin.
pub fn perturb(t: &Isometry3<f64>, r: [[f64; 3]; 3], translation: [f64; 3]) -> Isometry3<f64> {
    let r = Rotation3::from_matrix_unchecked(Matrix3::from_fn(|i, j| r[i][j]));
    let [x, y, z] = translation;
    Isometry3::from_parts(
        Translation3::from(t.translation.vector + nalgebra::Vector3::new(x, y, z)),
        t.rotation * UnitQuaternion::from_rotation_matrix(&r),
    )
}
