//! Specification: bad input gives errors that name the input, never aborts.

mod common;

use std::path::{Path, PathBuf};

use common::*;
use vigil_vision::GrayView;
use vigil_visp::{Error, Features, MbtTracker, PointCorrespondence, read_pose_file};

fn scratch(name: &str, contents: &str) -> PathBuf {
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("vigil-visp-{name}"));
    std::fs::write(&path, contents).unwrap();
    path
}

fn cube_tracker() -> MbtTracker {
    MbtTracker::new(
        &mbt().join("cube.xml"),
        &mbt().join("cube.cao"),
        Features::Edges,
    )
    .unwrap()
}

#[test]
fn a_missing_settings_file_is_an_io_error_naming_it() {
    let missing = mbt().join("no-such.xml");
    let err = MbtTracker::new(&missing, &mbt().join("cube.cao"), Features::Edges).unwrap_err();
    assert!(
        matches!(err, Error::Io { ref path, .. } if *path == missing),
        "{err}"
    );
    assert!(err.to_string().contains("no-such.xml"), "{err}");
}

#[test]
fn a_missing_model_file_is_an_io_error_naming_it() {
    let missing = mbt().join("no-such.cao");
    let err = MbtTracker::new(&mbt().join("cube.xml"), &missing, Features::Edges).unwrap_err();
    assert!(
        matches!(err, Error::Io { ref path, .. } if *path == missing),
        "{err}"
    );
}

#[test]
fn malformed_settings_xml_is_a_settings_error() {
    let bad = scratch("bad-settings.xml", "<conf><ecm><mask>5</mask");
    let err = MbtTracker::new(&bad, &mbt().join("cube.cao"), Features::Edges).unwrap_err();
    println!("{err}");
    assert!(
        matches!(err, Error::Settings { ref path, .. } if *path == bad),
        "{err}"
    );
}

#[test]
fn a_malformed_cao_model_is_a_model_error() {
    let bad = scratch("bad-model.cao", "V1\n8\n0 0 0\nthis is not a number\n");
    let err = MbtTracker::new(&mbt().join("cube.xml"), &bad, Features::Edges).unwrap_err();
    println!("{err}");
    assert!(
        matches!(err, Error::Model { ref path, .. } if *path == bad),
        "{err}"
    );
}

#[test]
fn a_cao_face_with_an_unknown_point_index_is_a_model_error() {
    // The same square with index 3 in the face loads (see the next test).
    let bad = scratch(
        "bad-index.cao",
        "V1\n4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0\n0\n1\n4 0 1 2 9\n0\n0\n",
    );
    let err = MbtTracker::new(&mbt().join("cube.xml"), &bad, Features::Edges).unwrap_err();
    println!("{err}");
    assert!(
        matches!(err, Error::Model { ref path, .. } if *path == bad),
        "{err}"
    );
}

#[test]
fn a_well_formed_square_model_loads() {
    let square = scratch(
        "square.cao",
        "V1\n4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0\n0\n1\n4 0 1 2 3\n0\n0\n",
    );
    MbtTracker::new(&mbt().join("cube.xml"), &square, Features::Edges).unwrap();
}

#[test]
fn a_pose_file_without_six_numbers_is_a_pose_file_error() {
    let short = scratch("short.pos", "0.1 0.2 0.5\n1 2\n");
    let err = read_pose_file(&short).unwrap_err();
    assert!(matches!(err, Error::PoseFile { .. }), "{err}");
    assert!(err.to_string().contains("found 5"), "{err}");
    let word = scratch("word.pos", "0.1 0.2 0.5 1 2 x\n");
    let err = read_pose_file(&word).unwrap_err();
    assert!(err.to_string().contains("value 6"), "{err}");
}

#[test]
fn a_missing_pose_file_is_an_io_error() {
    let err = read_pose_file(&mbt().join("no-such.pos")).unwrap_err();
    assert!(matches!(err, Error::Io { .. }), "{err}");
}

#[test]
fn tracking_before_any_initialisation_is_an_error() {
    let frame = cube_frame(0);
    let err = cube_tracker().track(frame.view()).unwrap_err();
    assert!(err.to_string().contains("not initialised"), "{err}");
}

#[test]
fn tracking_a_frame_of_another_size_is_an_error() {
    let frame = cube_frame(0);
    let mut tracker = cube_tracker();
    tracker
        .init_from_pose_file(frame.view(), &mbt().join("cube.0.pos"))
        .unwrap();
    let small = vec![0u8; 320 * 240];
    let err = tracker
        .track(GrayView::new(&small, 320, 240, 320).unwrap())
        .unwrap_err();
    assert!(err.to_string().contains("320x240"), "{err}");
}

#[test]
fn a_pose_with_a_non_finite_entry_is_rejected() {
    let frame = cube_frame(0);
    let mut broken = read_pose_file(&mbt().join("cube.0.pos")).unwrap();
    broken.translation.vector.x = f64::NAN;
    let err = cube_tracker()
        .init_from_pose(frame.view(), &broken)
        .unwrap_err();
    assert!(
        matches!(err, Error::InvalidInput { input: "cMo", .. }),
        "{err}"
    );
}

#[test]
fn fewer_than_four_correspondences_are_rejected() {
    let frame = cube_frame(0);
    let point = PointCorrespondence {
        pixel: [100.0, 100.0],
        object: [0.0, 0.0, 0.0],
    };
    let err = cube_tracker()
        .init_from_points(frame.view(), &[point; 3])
        .unwrap_err();
    assert!(
        matches!(
            err,
            Error::InvalidInput {
                input: "points",
                ..
            }
        ),
        "{err}"
    );
}
