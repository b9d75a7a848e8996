//! Regression against ViSP's AprilTag benchmark (Debian `visp-images-data`): eight rendered
//! 640×480 images, one per family, each with five tags and ground-truth corners.

use std::path::{Path, PathBuf};

use vigil_vision::GrayImage;
use vigil_vision::apriltag::{Detector, DetectorOptions, Family, LIBAPRILTAG_TO_PIXEL_CENTRE};

const BENCHMARK: &str = "/usr/share/visp-images-data/ViSP-images/AprilTag/benchmark/640x480";

/// The benchmark's file stem (`tag36_11`) for each family it covers (all but tag36h10).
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

/// Reads a `corners_tagXX_YY.txt` file: for each tag a line with its id, then four lines
/// `u v`, in libapriltag's corner order and pixel convention, converted to vigil's.
fn ground_truth(path: &Path) -> Vec<(u32, [[f64; 2]; 4])> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(
        lines.len() % 5,
        0,
        "{}: not id + 4 corners per tag",
        path.display()
    );
    lines
        .chunks(5)
        .map(|chunk| {
            let id = chunk[0].trim().parse().unwrap();
            let mut corners = [[0.0; 2]; 4];
            for (corner, line) in corners.iter_mut().zip(&chunk[1..]) {
                let uv: Vec<f64> = line
                    .split_whitespace()
                    .map(|x| x.parse().unwrap())
                    .collect();
                *corner = [
                    uv[0] + LIBAPRILTAG_TO_PIXEL_CENTRE,
                    uv[1] + LIBAPRILTAG_TO_PIXEL_CENTRE,
                ];
            }
            (id, corners)
        })
        .collect()
}

fn benchmark_file(name: &str) -> PathBuf {
    Path::new(BENCHMARK).join(name)
}

struct Errors {
    mean: f64,
    max: f64,
}

/// Detects `stem`'s image with `options` and returns the per-corner Euclidean errors against
/// its ground truth, after checking that exactly the ground truth's ids were found.
fn corner_errors(stem: &str, family: Family, options: DetectorOptions) -> Errors {
    let image = GrayImage::load(benchmark_file(&format!("{stem}_640x480.png"))).unwrap();
    let truth = ground_truth(&benchmark_file(&format!("corners_{stem}.txt")));
    let mut detector = Detector::new(family, options).unwrap();
    let found = detector.detect(image.view());
    let mut ids: Vec<u32> = found.iter().map(|d| d.id).collect();
    ids.sort();
    let mut expected: Vec<u32> = truth.iter().map(|(id, _)| *id).collect();
    expected.sort();
    assert_eq!(ids, expected, "{stem}: ids found");
    assert_eq!(expected, [0, 1, 2, 3, 4], "{stem}: ground-truth ids");
    let mut errors = Vec::new();
    for (id, corners) in &truth {
        let detection = found.iter().find(|d| d.id == *id).unwrap();
        assert_eq!(detection.family, family);
        for (got, want) in detection.corners.iter().zip(corners) {
            errors.push((got[0] - want[0]).hypot(got[1] - want[1]));
        }
    }
    Errors {
        mean: errors.iter().sum::<f64>() / errors.len() as f64,
        max: errors.iter().copied().fold(0.0, f64::max),
    }
}

#[test]
fn every_family_finds_all_five_tags_within_a_hundredth_of_a_pixel_at_decimate_1() {
    let mut failures = Vec::new();
    for (stem, family) in FILES {
        let errors = corner_errors(stem, family, DetectorOptions::default());
        println!(
            "{family:>16}: mean corner error {:.5} px, max {:.5} px",
            errors.mean, errors.max
        );
        if errors.mean > 0.01 {
            failures.push(format!("{family}: mean {:.4} px", errors.mean));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

#[test]
fn decimate_2_still_finds_all_tags_within_half_a_pixel() {
    for (stem, family) in [
        ("tag36_11", Family::Tag36h11),
        ("tag41_12", Family::TagStandard41h12),
    ] {
        let options = DetectorOptions {
            decimate: 2.0,
            ..DetectorOptions::default()
        };
        let errors = corner_errors(stem, family, options);
        println!(
            "{family:>16} decimate 2: mean corner error {:.5} px, max {:.5} px",
            errors.mean, errors.max
        );
        assert!(errors.max < 0.5, "{family}: max {:.3} px", errors.max);
    }
}

#[test]
fn two_threads_give_the_same_detections_as_one() {
    let image = GrayImage::load(benchmark_file("tag36_11_640x480.png")).unwrap();
    let one = Detector::new(Family::Tag36h11, DetectorOptions::default())
        .unwrap()
        .detect(image.view());
    let two = Detector::new(
        Family::Tag36h11,
        DetectorOptions {
            threads: 2,
            ..DetectorOptions::default()
        },
    )
    .unwrap()
    .detect(image.view());
    assert_eq!(one, two);
}
