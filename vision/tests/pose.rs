//! Tag poses against the ground truth of ViSP's AprilTag benchmark (`cMo_<id>.txt`, camera
//! px = py = 700, u0 = 320, v0 = 240), with ViSP's own test tolerances (catchAprilTag.cpp).

use std::path::Path;

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use vigil_vision::GrayImage;
use vigil_vision::apriltag::{
    Detector, DetectorOptions, Family, LIBAPRILTAG_TO_PIXEL_CENTRE, estimate_pose,
};
use vigil_vision::camera::Camera;

const BENCHMARK: &str = "/usr/share/visp-images-data/ViSP-images/AprilTag/benchmark/640x480";

const FILES: [(&str, Family); 8] = [
    ("tag16_05", Family::Tag16h5),
    ("tag21_07", Family::TagCircle21h7),
    ("tag25_09", Family::Tag25h9),
    ("tag36_11", Family::Tag36h11),
    ("tag41_12", Family::TagStandard41h12),
    ("tag48_12", Family::TagCustom48h12),
    ("tag49_12", Family::TagCircle49h12),
    ("tag52_13", Family::TagStandard52h13),
];

/// ViSP's thresholds per id: RMS of the translation error components (m) and of the θu error
/// components (rad).
const TRANSLATION_TOLERANCE: [f64; 5] = [0.025, 0.09, 0.05, 0.13, 0.09];
const ROTATION_TOLERANCE: [f64; 5] = [0.04, 0.075, 0.07, 0.18, 0.13];

/// A 4×4 row-major homogeneous matrix file.
fn read_pose(path: &Path) -> Isometry3<f64> {
    let text = std::fs::read_to_string(path).unwrap();
    let v: Vec<f64> = text
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(v.len(), 16, "{}", path.display());
    let r = Matrix3::new(v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10]);
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix(&r));
    Isometry3::from_parts(Translation3::new(v[3], v[7], v[11]), rotation)
}

/// The side of the detected square: the benchmark prints every tag image 0.25 m wide (ids
/// 0–2) or 0.125 m (ids 3–4); the detected square is `width_at_border / total_width` of it.
fn tag_size(family: Family, id: u32) -> f64 {
    let grid = family.grid();
    let printed = if id < 3 { 0.25 } else { 0.125 };
    printed * f64::from(grid.width_at_border) / f64::from(grid.total_width)
}

fn rms(v: Vector3<f64>) -> f64 {
    (v.norm_squared() / 3.0).sqrt()
}

#[test]
fn poses_match_visps_ground_truth_within_visps_tolerances() {
    // ViSP computed the benchmark's poses from libapriltag's corners with u0 = 320, v0 = 240,
    // both in libapriltag's convention: the same camera in vigil's.
    let d = LIBAPRILTAG_TO_PIXEL_CENTRE;
    let camera = Camera::from_visp(700.0, 700.0, 320.0 + d, 240.0 + d, None).unwrap();
    let truth: Vec<Isometry3<f64>> = (0..5)
        .map(|id| read_pose(&Path::new(BENCHMARK).join(format!("cMo_{id}.txt"))))
        .collect();
    let mut worst_translation: f64 = 0.0;
    let mut worst_rotation: f64 = 0.0;
    for (stem, family) in FILES {
        let image =
            GrayImage::load(Path::new(BENCHMARK).join(format!("{stem}_640x480.png"))).unwrap();
        let found = Detector::new(family, DetectorOptions::default())
            .unwrap()
            .detect(image.view());
        assert_eq!(found.len(), 5, "{family}");
        for detection in &found {
            let id = detection.id as usize;
            let poses =
                estimate_pose(&detection.corners, tag_size(family, detection.id), &camera).unwrap();
            let best = poses.best();
            let t_err = rms(best.c_m_o.translation.vector - truth[id].translation.vector);
            let r_err = rms(best.c_m_o.rotation.scaled_axis() - truth[id].rotation.scaled_axis());
            println!(
                "{family:>16} id {id}: translation {t_err:.5} m, θu {r_err:.5} rad, \
                 reprojection {:.3} px (alternative {:.3} px)",
                best.error, poses.solutions[1].error
            );
            assert!(
                t_err < TRANSLATION_TOLERANCE[id],
                "{family} id {id}: {t_err} m"
            );
            assert!(
                r_err < ROTATION_TOLERANCE[id],
                "{family} id {id}: {r_err} rad"
            );
            assert!(best.error < 0.5, "{family} id {id}: {} px", best.error);
            let other = &poses.solutions[1];
            let other_r_err =
                rms(other.c_m_o.rotation.scaled_axis() - truth[id].rotation.scaled_axis());
            assert!(
                other_r_err > r_err,
                "{family} id {id}: the alternative is closer to the truth"
            );
            worst_translation = worst_translation.max(t_err);
            worst_rotation = worst_rotation.max(r_err);
        }
    }
    println!("worst: translation {worst_translation:.5} m, θu {worst_rotation:.5} rad");
}
