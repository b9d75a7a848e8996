//! The detector's contract with its caller: buffers, strides, options and degenerate input.

use vigil_vision::apriltag::{Detector, DetectorOptions, Family};
use vigil_vision::{GrayImage, GrayView, VisionError};

const TAG36_11: &str =
    "/usr/share/visp-images-data/ViSP-images/AprilTag/benchmark/640x480/tag36_11_640x480.png";

fn benchmark_image() -> GrayImage {
    GrayImage::load(TAG36_11).unwrap()
}

#[test]
fn blurring_options_never_modify_the_callers_pixels() {
    let image = benchmark_image();
    let before = image.clone();
    for sigma in [0.8, -0.8] {
        let options = DetectorOptions {
            sigma,
            ..DetectorOptions::default()
        };
        let found = Detector::new(Family::Tag36h11, options)
            .unwrap()
            .detect(image.view());
        assert_eq!(found.len(), 5, "sigma {sigma}");
        assert!(image == before, "sigma {sigma} changed the input image");
    }
}

#[test]
fn a_padded_stride_view_gives_the_same_detections_as_the_contiguous_image() {
    let image = benchmark_image();
    let (w, h) = (image.width(), image.height());
    let stride = w + 37;
    let mut padded = vec![17u8; (stride * h) as usize];
    for y in 0..h as usize {
        let row = &image.data()[y * w as usize..(y + 1) * w as usize];
        padded[y * stride as usize..y * stride as usize + w as usize].copy_from_slice(row);
    }
    let view = GrayView::new(&padded, w, h, stride).unwrap();
    let mut detector = Detector::new(Family::Tag36h11, DetectorOptions::default()).unwrap();
    assert_eq!(detector.detect(view), detector.detect(image.view()));
}

#[test]
fn a_detector_is_reusable_across_frames() {
    let image = benchmark_image();
    let mut detector = Detector::new(Family::Tag36h11, DetectorOptions::default()).unwrap();
    let first = detector.detect(image.view());
    for _ in 0..3 {
        assert_eq!(detector.detect(image.view()), first);
    }
}

#[test]
fn a_detector_can_move_to_another_thread() {
    let image = benchmark_image();
    let mut detector = Detector::new(Family::Tag36h11, DetectorOptions::default()).unwrap();
    let found = std::thread::spawn(move || detector.detect(image.view()))
        .join()
        .unwrap();
    assert_eq!(found.len(), 5);
}

#[test]
fn the_wrong_family_finds_nothing() {
    let image = benchmark_image();
    for family in [Family::Tag25h9, Family::TagStandard41h12] {
        let found = Detector::new(family, DetectorOptions::default())
            .unwrap()
            .detect(image.view());
        assert!(found.is_empty(), "{family} found {found:?}");
    }
}

/// libapriltag 3.3 itself crashes (SIGSEGV) on images of fewer than 3 rows, and on larger ones
/// once decimated below 3 rows: the detector must return no detections instead.
#[test]
fn tiny_and_uniform_images_give_no_detections() {
    for decimate in [1.0, 1.5, 2.0, 4.0] {
        let options = DetectorOptions {
            decimate,
            ..DetectorOptions::default()
        };
        let mut detector = Detector::new(Family::Tag36h11, options).unwrap();
        for (w, h) in [
            (1, 1),
            (2, 3),
            (3, 2),
            (4, 4),
            (7, 5),
            (16, 1),
            (1, 16),
            (40, 8),
            (40, 12),
        ] {
            for value in [0u8, 255] {
                let data = vec![value; w * h];
                let view = GrayView::new(&data, w as u32, h as u32, w as u32).unwrap();
                assert!(
                    detector.detect(view).is_empty(),
                    "{w}×{h} of {value}, decimate {decimate}"
                );
            }
        }
    }
}

#[test]
fn out_of_range_options_are_rejected_naming_the_field() {
    let cases: [(DetectorOptions, &str); 6] = [
        (
            DetectorOptions {
                decimate: 0.5,
                ..DetectorOptions::default()
            },
            "AprilTag detector option decimate = 0.5: must be a finite number ≥ 1",
        ),
        (
            DetectorOptions {
                sigma: f32::NAN,
                ..DetectorOptions::default()
            },
            "AprilTag detector option sigma = NaN: must be finite",
        ),
        (
            DetectorOptions {
                threads: 0,
                ..DetectorOptions::default()
            },
            "AprilTag detector option threads = 0: must be at least 1 (and fit a C int)",
        ),
        (
            DetectorOptions {
                decode_sharpening: -1.0,
                ..DetectorOptions::default()
            },
            "AprilTag detector option decode_sharpening = -1: must be a finite number ≥ 0",
        ),
        (
            DetectorOptions {
                max_hamming: Some(4),
                ..DetectorOptions::default()
            },
            "AprilTag detector option max_hamming = 4: libapriltag corrects at most 3 bits",
        ),
        (
            DetectorOptions {
                max_hamming: Some(2),
                ..DetectorOptions::default()
            },
            "AprilTag detector option max_hamming = 2: tagStandard52h13's decode table would \
             take 5.9 GiB (limit 1 GiB)",
        ),
    ];
    for (options, message) in cases {
        let err = Detector::new(Family::TagStandard52h13, options)
            .err()
            .unwrap();
        assert!(matches!(err, VisionError::InvalidOption { .. }));
        assert_eq!(err.to_string(), message);
    }
}

#[test]
fn decode_table_sizes_follow_libapriltag_3_3() {
    // 587 codes × (1 + 36 + 36·35) patterns × 3 slots × 16 bytes.
    assert_eq!(Family::Tag36h11.decode_table_bytes(2), 587 * 1297 * 48);
    assert_eq!(Family::Tag16h5.decode_table_bytes(0), 30 * 48);
}
