//! Image sequences: order, metadata, ViSP's datasets and clear errors.

use std::path::{Path, PathBuf};

use vigil_vision::VisionError;
use vigil_vision::sequence::Sequence;

/// A fresh folder of tiny PGM frames with the given names.
fn folder(tag: &str, names: &[&str]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vigil-seq-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for n in names {
        let mut pgm = b"P5\n2 2\n255\n".to_vec();
        pgm.extend_from_slice(&[0, 64, 128, 255]);
        std::fs::write(dir.join(n), pgm).unwrap();
    }
    dir
}

fn names(seq: &Sequence) -> Vec<String> {
    seq.frames
        .iter()
        .map(|f| f.path.file_name().unwrap().to_string_lossy().into_owned())
        .collect()
}

#[test]
fn a_folder_is_read_in_natural_order_ignoring_other_files() {
    let dir = folder("order", &["f10.pgm", "f2.pgm", "f1.pgm"]);
    std::fs::write(dir.join("notes.txt"), "not an image").unwrap();
    let seq = Sequence::open(dir.to_string_lossy()).unwrap();
    assert_eq!(names(&seq), ["f1.pgm", "f2.pgm", "f10.pgm"]);
    assert_eq!(seq.image(2).unwrap().width(), 2);
    assert!(seq.camera.is_none());
}

#[test]
fn a_printf_pattern_takes_the_consecutive_run_from_the_first_index() {
    let dir = folder(
        "printf",
        &[
            "im0001.pgm",
            "im0002.pgm",
            "im0003.pgm",
            "im0005.pgm",
            "im01.pgm",
        ],
    );
    let seq = Sequence::open(dir.join("im%04d.pgm").to_string_lossy()).unwrap();
    assert_eq!(names(&seq), ["im0001.pgm", "im0002.pgm", "im0003.pgm"]);
}

#[test]
fn a_glob_selects_matching_images() {
    let dir = folder("glob", &["a1.pgm", "a2.pgm", "b1.pgm"]);
    let seq = Sequence::open(dir.join("a*.pgm").to_string_lossy()).unwrap();
    assert_eq!(names(&seq), ["a1.pgm", "a2.pgm"]);
}

#[test]
fn timestamps_and_camera_beside_the_images_are_read() {
    let dir = folder("meta", &["f0.pgm", "f1.pgm", "f2.pgm"]);
    std::fs::write(
        dir.join("timestamps.txt"),
        "# t in s\n0.0\nf1.pgm 0.033\n0.066 # last\n",
    )
    .unwrap();
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/data/cameras/opencv_calib.yml"),
        dir.join("camera.yml"),
    )
    .unwrap();
    let seq = Sequence::open(dir.to_string_lossy()).unwrap();
    let stamps: Vec<f64> = seq.frames.iter().map(|f| f.stamp.unwrap()).collect();
    assert_eq!(stamps, [0.0, 0.033, 0.066]);
    assert_eq!(seq.camera.unwrap().px, 520.0);
}

#[test]
fn malformed_timestamps_name_the_line() {
    let dir = folder("badstamps", &["f0.pgm", "f1.pgm"]);
    let ts = dir.join("timestamps.txt");
    std::fs::write(&ts, "0.0\nsoon\n").unwrap();
    let err = Sequence::open(dir.to_string_lossy()).unwrap_err();
    assert_eq!(
        err.to_string(),
        format!(
            "{}:2: expected a finite number of seconds, got \"soon\"",
            ts.display()
        )
    );
    std::fs::write(&ts, "0.5\n0.1\n").unwrap();
    let err = Sequence::open(dir.to_string_lossy()).unwrap_err();
    assert!(
        err.to_string()
            .ends_with("stamps decrease from frame 0 to frame 1"),
        "{err}"
    );
    std::fs::write(&ts, "0.5\n").unwrap();
    let err = Sequence::open(dir.to_string_lossy()).unwrap_err();
    assert!(err.to_string().contains("frame 1"), "{err}");
}

#[test]
fn empty_missing_and_malformed_specs_are_errors() {
    let dir = folder("empty", &[]);
    assert!(matches!(
        Sequence::open(dir.to_string_lossy()),
        Err(VisionError::SequenceEmpty { .. })
    ));
    let err = Sequence::open("/no/such/folder").unwrap_err();
    assert!(
        err.to_string()
            .starts_with("image sequence /no/such/folder: cannot list"),
        "{err}"
    );
    let err = Sequence::open(dir.join("im%4s.pgm").to_string_lossy()).unwrap_err();
    assert!(err.to_string().contains("expected %d or %0Nd"), "{err}");
}

#[test]
fn a_corrupt_frame_is_reported_with_its_file() {
    let dir = folder("corrupt", &["f0.pgm"]);
    std::fs::write(dir.join("f1.pgm"), b"P5\n640 480\n255\n\x01\x02").unwrap();
    let seq = Sequence::open(dir.to_string_lossy()).unwrap();
    let err = seq.image(1).unwrap_err().to_string();
    assert!(err.contains("f1.pgm"), "{err}");
    assert!(matches!(
        seq.image(7),
        Err(VisionError::NoSuchFrame { index: 7, len: 2 })
    ));
}

#[test]
fn visp_mbt_cube_has_all_frames_and_the_tracker_camera() {
    let seq = Sequence::visp_mbt_cube().unwrap();
    assert!(seq.len() > 200, "{} frames", seq.len());
    assert!(seq.frames[0].path.ends_with("image0000.pgm"));
    let cam = seq.camera.unwrap();
    assert_eq!((cam.px, cam.u0), (547.7367575, 338.7036994));
    let img = seq.image(0).unwrap();
    assert!(img.width() > 0 && img.height() > 0);
}

#[test]
fn visp_castle_simu_carries_a_ground_truth_pose_per_frame() {
    let seq = Sequence::visp_castle_simu().unwrap();
    assert_eq!(seq.len(), 40);
    let first = seq.frames[0].ground_truth.unwrap();
    assert_eq!(first[0][3], 0.05000004917383194);
    assert_eq!(first[3], [0.0, 0.0, 0.0, 1.0]);
    assert!(seq.frames.iter().all(|f| f.ground_truth.is_some()));
    assert_eq!(seq.camera.unwrap().px, 700.0);
}
