//! Specification of `detect_apriltags_visp` on ViSP's AprilTag benchmark images, against the
//! ground-truth corners shipped with them.

mod common;

use std::path::PathBuf;

use common::*;
use vigil_vision::GrayView;
use vigil_vision::apriltag::{Family, LIBAPRILTAG_TO_PIXEL_CENTRE};
use vigil_visp::{Error, VISP_FAMILIES, detect_apriltags_visp};

fn benchmark() -> PathBuf {
    visp_images().join("AprilTag/benchmark/640x480")
}

fn read_png(name: &str) -> Pgm {
    let gray = image::open(benchmark().join(name)).unwrap().to_luma8();
    Pgm {
        width: gray.width(),
        height: gray.height(),
        pixels: gray.into_raw(),
    }
}

/// `corners_<family>.txt`: blocks of an id line and four `u v` lines, in libapriltag's pixel
/// convention, converted to vigil's.
fn ground_truth(name: &str) -> Vec<(i32, [[f64; 2]; 4])> {
    let text = std::fs::read_to_string(benchmark().join(name)).unwrap();
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    lines
        .chunks(5)
        .map(|block| {
            let corner = |k: usize| {
                let v: Vec<f64> = block[k]
                    .split_whitespace()
                    .map(|w| w.parse().unwrap())
                    .collect();
                [
                    v[0] + LIBAPRILTAG_TO_PIXEL_CENTRE,
                    v[1] + LIBAPRILTAG_TO_PIXEL_CENTRE,
                ]
            };
            (
                block[0].trim().parse().unwrap(),
                [corner(1), corner(2), corner(3), corner(4)],
            )
        })
        .collect()
}

const FAMILIES: [(Family, &str); 4] = [
    (Family::Tag36h11, "36_11"),
    (Family::Tag25h9, "25_09"),
    (Family::Tag16h5, "16_05"),
    (Family::TagCircle21h7, "21_07"),
];

#[test]
fn every_benchmark_tag_is_found_at_its_ground_truth_corners() {
    for (family, suffix) in FAMILIES {
        let image = read_png(&format!("tag{suffix}_640x480.png"));
        let truth = ground_truth(&format!("corners_tag{suffix}.txt"));
        let mut found = detect_apriltags_visp(image.view(), family, 1.0).unwrap();
        found.sort_by_key(|t| t.id);
        let ids: Vec<i32> = found.iter().map(|t| t.id).collect();
        let expected: Vec<i32> = truth.iter().map(|t| t.0).collect();
        assert_eq!(ids, expected, "{family:?}");
        let mut errors = Vec::new();
        for (tag, (_, corners)) in found.iter().zip(&truth) {
            for (c, g) in tag.corners.iter().zip(corners) {
                errors.push(((c[0] - g[0]).powi(2) + (c[1] - g[1]).powi(2)).sqrt());
            }
        }
        let mean = errors.iter().sum::<f64>() / errors.len() as f64;
        let max = errors.iter().cloned().fold(0.0, f64::max);
        println!(
            "{family:?}: {} tags, corner error mean {mean:.4} px, max {max:.4} px",
            ids.len()
        );
        assert!(max < 0.01, "{family:?}: corner error up to {max} px");
    }
}

#[test]
fn decimation_still_finds_every_tag() {
    let image = read_png("tag36_11_640x480.png");
    let truth = ground_truth("corners_tag36_11.txt");
    let found = detect_apriltags_visp(image.view(), Family::Tag36h11, 2.0).unwrap();
    assert_eq!(found.len(), truth.len());
}

#[test]
fn a_blank_image_has_no_tags() {
    let blank = vec![200u8; 640 * 480];
    let image = GrayView::new(&blank, 640, 480, 640).unwrap();
    let found = detect_apriltags_visp(image, Family::Tag36h11, 1.0).unwrap();
    assert!(found.is_empty());
}

#[test]
fn a_decimation_below_one_is_rejected() {
    let blank = vec![200u8; 64 * 48];
    let image = GrayView::new(&blank, 64, 48, 64).unwrap();
    let err = detect_apriltags_visp(image, Family::Tag36h11, 0.5).unwrap_err();
    assert!(
        matches!(
            err,
            Error::InvalidInput {
                input: "decimate",
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn a_family_visp_does_not_decode_is_rejected_by_name() {
    let blank = vec![200u8; 64 * 48];
    let image = GrayView::new(&blank, 64, 48, 64).unwrap();
    assert_eq!(VISP_FAMILIES.len(), 4);
    let err = detect_apriltags_visp(image, Family::TagStandard41h12, 1.0).unwrap_err();
    let message = err.to_string();
    assert!(
        matches!(
            err,
            Error::InvalidInput {
                input: "family",
                ..
            }
        ) && message.contains("tagStandard41h12"),
        "{message}"
    );
}
