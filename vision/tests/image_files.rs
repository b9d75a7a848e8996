//! Loading image files: the formats vigil reads, and a clear error for each way a file can be
//! unusable.

use std::path::{Path, PathBuf};

use vigil_vision::{GrayImage, VisionError};

const TAG36_11: &str =
    "/usr/share/visp-images-data/ViSP-images/AprilTag/benchmark/640x480/tag36_11_640x480.png";

/// A fresh scratch directory for one test.
fn scratch(test: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("image_files")
        .join(test);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

#[test]
fn rgba_png_loads_as_its_grey_levels() {
    let image = GrayImage::load(TAG36_11).unwrap();
    assert_eq!((image.width(), image.height()), (640, 480));
    assert_eq!(image.data().len(), 640 * 480);
    // The benchmark image is grey stored as RGBA: black tag borders and white paper survive.
    assert!(*image.data().iter().min().unwrap() < 40);
    assert!(*image.data().iter().max().unwrap() > 200);
}

#[test]
fn pgm_and_png_of_the_same_pixels_load_identically() {
    let dir = scratch("pgm_png");
    let pixels: Vec<u8> = (0..12u8).map(|v| v * 20).collect();
    let mut pgm = b"P5\n4 3\n255\n".to_vec();
    pgm.extend_from_slice(&pixels);
    let from_pgm = GrayImage::load(write(&dir, "a.pgm", &pgm)).unwrap();
    let png_path = dir.join("a.png");
    image::save_buffer(&png_path, &pixels, 4, 3, image::ExtendedColorType::L8).unwrap();
    let from_png = GrayImage::load(&png_path).unwrap();
    assert_eq!(from_pgm, from_png);
    assert_eq!(from_pgm.data(), pixels.as_slice());
}

#[test]
fn colour_ppm_and_jpeg_load_as_luma() {
    let dir = scratch("ppm_jpeg");
    // Uniform colour patches: luma is exact for PPM and within JPEG's rounding for JPEG.
    let (w, h) = (16u32, 8u32);
    let rgb: Vec<u8> = (0..w * h).flat_map(|_| [200u8, 100, 50]).collect();
    for name in ["a.ppm", "a.jpg"] {
        let path = dir.join(name);
        image::save_buffer(&path, &rgb, w, h, image::ExtendedColorType::Rgb8).unwrap();
        let gray = GrayImage::load(&path).unwrap();
        assert_eq!((gray.width(), gray.height()), (w, h), "{name}");
        // Rec. 709 luma of (200, 100, 50): 0.2126·200 + 0.7152·100 + 0.0722·50 = 117.6.
        for &v in gray.data() {
            assert!((i32::from(v) - 118).abs() <= 2, "{name}: {v}");
        }
    }
}

#[test]
fn a_missing_file_is_reported_as_missing() {
    let err = GrayImage::load("/nonexistent/frame_0001.png").unwrap_err();
    assert!(matches!(err, VisionError::ImageNotFound { .. }));
    assert_eq!(
        err.to_string(),
        "image file /nonexistent/frame_0001.png: no such file"
    );
}

#[test]
fn a_directory_is_reported_as_unreadable() {
    let dir = scratch("directory");
    let err = GrayImage::load(&dir).unwrap_err();
    assert!(matches!(err, VisionError::ImageRead { .. }), "{err}");
    assert!(
        err.to_string()
            .starts_with(&format!("image file {}: cannot read", dir.display()))
    );
}

#[test]
fn an_empty_file_is_reported_as_empty() {
    let path = write(&scratch("empty"), "empty.png", b"");
    let err = GrayImage::load(&path).unwrap_err();
    assert!(matches!(err, VisionError::ImageEmptyFile { .. }));
    assert_eq!(
        err.to_string(),
        format!("image file {}: empty file (0 bytes)", path.display())
    );
}

#[test]
fn a_truncated_png_is_a_decode_error_naming_the_file() {
    let bytes = std::fs::read(TAG36_11).unwrap();
    let dir = scratch("truncated");
    for keep in [8, 40, bytes.len() / 2] {
        let path = write(&dir, &format!("cut_{keep}.png"), &bytes[..keep]);
        let err = GrayImage::load(&path).unwrap_err();
        assert!(
            matches!(err, VisionError::ImageDecode { .. }),
            "{keep}: {err}"
        );
        assert!(
            err.to_string()
                .starts_with(&format!("image file {}: cannot decode: ", path.display())),
            "{err}"
        );
    }
}

#[test]
fn corrupt_bytes_are_a_decode_error() {
    let dir = scratch("corrupt");
    let mut bytes = std::fs::read(TAG36_11).unwrap();
    for b in &mut bytes[100..400] {
        *b ^= 0x5a;
    }
    for (name, contents) in [
        ("flipped.png", bytes.as_slice()),
        ("text.png", b"this is not an image\n".as_slice()),
        ("short.pgm", b"P5\n4 3\n255\n\x00\x01".as_slice()),
    ] {
        let err = GrayImage::load(write(&dir, name, contents)).unwrap_err();
        assert!(
            matches!(err, VisionError::ImageDecode { .. }),
            "{name}: {err}"
        );
        assert!(err.to_string().contains(name), "{err}");
    }
}

#[test]
fn a_zero_size_image_is_rejected() {
    let dir = scratch("zero_size");
    for (name, contents, size) in [
        ("zero_width.pgm", b"P5\n0 3\n255\n".as_slice(), "0×3"),
        ("zero_height.pgm", b"P5\n3 0\n255\n".as_slice(), "3×0"),
    ] {
        let path = write(&dir, name, contents);
        let err = GrayImage::load(&path).unwrap_err();
        assert!(
            matches!(err, VisionError::ImageZeroSize { .. }),
            "{name}: {err}"
        );
        assert_eq!(
            err.to_string(),
            format!(
                "image file {}: zero-size image ({size} pixels)",
                path.display()
            )
        );
    }
}
