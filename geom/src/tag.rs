//! The corner model of a square tag: its corners in its own frame and their order, the order
//! of libapriltag's detection corners (`docs/vision.md`).
//!
//! Two tag frames are in use, both centred on the tag. libapriltag's (the detector's
//! homography and the pose computation): x right and y down on the printed tag, z into it.
//! ViSP's (every pose `cMo` the crates return): x right, y up, z out of the tag towards the
//! viewer; it is libapriltag's turned by π about x, which negates y and z. Corner `k` of
//! either list is the point the detector reports as corner `k`: for an upright tag
//! bottom-left, bottom-right, top-right, top-left (counter-clockwise on screen).

use nalgebra::Point3;

/// The corners in libapriltag's tag frame on the square spanning −1…1 (the tag coordinates
/// of the detector's homography), in detection order.
pub const UNIT_CORNERS: [[f64; 2]; 4] = [[-1.0, 1.0], [1.0, 1.0], [1.0, -1.0], [-1.0, -1.0]];

/// The four corners of a square tag of side `size` (metres) in libapriltag's tag frame, in
/// detection order.
pub fn apriltag_corners(size: f64) -> [Point3<f64>; 4] {
    let h = size / 2.0;
    UNIT_CORNERS.map(|[x, y]| Point3::new(x * h, y * h, 0.0))
}

/// The four corners of a square tag of side `size` (metres) in ViSP's tag frame, in detection
/// order: `tag_corners(size)[k]` projected through a tag pose `cMo` lands on detection corner
/// `k`.
pub fn tag_corners(size: f64) -> [Point3<f64>; 4] {
    apriltag_corners(size).map(|p| Point3::new(p.x, -p.y, -p.z))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn visp_corners_run_bottom_left_counter_clockwise() {
        // ViSP frame: x right, y up; the detector's order for an upright tag is bottom-left,
        // bottom-right, top-right, top-left.
        let c = tag_corners(0.2);
        let expected = [(-0.1, -0.1), (0.1, -0.1), (0.1, 0.1), (-0.1, 0.1)];
        for (p, (x, y)) in c.iter().zip(expected) {
            assert_eq!((p.x, p.y, p.z), (x, y, 0.0));
        }
    }

    #[test]
    fn apriltag_corners_are_the_homography_square_scaled() {
        let c = apriltag_corners(2.0);
        for (p, [x, y]) in c.iter().zip(UNIT_CORNERS) {
            assert_eq!((p.x, p.y), (x, y));
        }
        // Turning by π about x maps one list onto the other, corner by corner.
        let turn = nalgebra::Rotation3::from_axis_angle(
            &nalgebra::Vector3::x_axis(),
            std::f64::consts::PI,
        );
        for (a, v) in apriltag_corners(0.3).iter().zip(tag_corners(0.3)) {
            assert!((turn * a - v).norm() < 1e-15);
        }
    }
}
