//! Specification of `MbtTracker` against ground truth: Debian's simulated `mbt-depth/Castle-simu`
//! sequence (40 rendered frames with the true camera pose of each).

mod common;

use std::path::PathBuf;

use common::*;
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion};
use vigil_visp::{Features, MbtTracker, TrackResult};

fn castle() -> PathBuf {
    visp_images().join("mbt-depth/Castle-simu")
}

/// `CameraPose/Camera_%03d.txt`: the true cMo, four rows of four numbers.
fn true_pose(index: usize) -> Isometry3<f64> {
    let text = std::fs::read_to_string(castle().join(format!("CameraPose/Camera_{index:03}.txt")))
        .unwrap();
    let v: Vec<f64> = text
        .split_whitespace()
        .map(|w| w.parse().unwrap())
        .collect();
    // The files print 6-7 digits: the nearest rotation, not a check of orthonormality.
    let r = Rotation3::from_matrix(&Matrix3::from_fn(|i, j| v[4 * i + j]));
    Isometry3::from_parts(
        Translation3::new(v[3], v[7], v[11]),
        UnitQuaternion::from_rotation_matrix(&r),
    )
}

const FRAMES: usize = 40;

/// Tracks the whole sequence from the true pose of the first frame; per frame, the result and
/// its translation (metres) and rotation (radians) error against the truth.
fn track_castle(features: Features) -> Vec<(TrackResult, f64, f64)> {
    let mut tracker = MbtTracker::new(
        &castle().join("Config/chateau.xml"),
        &castle().join("Models/chateau.cao"),
        features,
    )
    .unwrap();
    let frames: Vec<Pgm> = (1..=FRAMES)
        .map(|k| read_pgm(&castle().join(format!("Images/Image_{k:04}.pgm"))))
        .collect();
    tracker
        .init_from_pose(frames[0].view(), &true_pose(1))
        .unwrap();
    frames
        .iter()
        .enumerate()
        .map(|(k, frame)| {
            let r = tracker.track(frame.view()).unwrap();
            let (t, a) = pose_step(&r.c_m_o, &true_pose(k + 1));
            (r, t, a)
        })
        .collect()
}

#[test]
fn edges_and_klt_track_the_castle_within_7_mm_and_4_degrees_of_the_truth() {
    let results = track_castle(Features::EdgesAndKlt);
    let mean_t = results.iter().map(|r| r.1).sum::<f64>() / FRAMES as f64;
    let max_t = results.iter().map(|r| r.1).fold(0.0, f64::max);
    let max_a = results.iter().map(|r| r.2).fold(0.0, f64::max);
    println!(
        "castle, edges + KLT: error vs truth mean {:.2} mm, max {:.2} mm, max {:.2}°",
        mean_t * 1e3,
        max_t * 1e3,
        max_a.to_degrees()
    );
    for (k, (r, t, a)) in results.iter().enumerate() {
        assert!(
            *t < 0.007 && *a < 4f64.to_radians(),
            "frame {}: {:.2} mm, {:.2}° off ({r:?})",
            k + 1,
            t * 1e3,
            a.to_degrees()
        );
    }
}

#[test]
fn every_castle_frame_far_from_the_truth_is_reported_lost() {
    // Edge-only tracking slips from frame 28 on and ends 36 mm / 21° off.
    let mut false_alarms = Vec::new();
    for features in [Features::Edges, Features::EdgesAndKlt] {
        for (k, (r, t, a)) in track_castle(features).iter().enumerate() {
            let off = *t > 0.01 || *a > 5f64.to_radians();
            assert!(
                !off || r.lost,
                "{features:?} frame {}: off but not lost",
                k + 1
            );
            if r.lost && !off {
                false_alarms.push(format!(
                    "{features:?} frame {} ({:.1}°, {:.1} mm, {:.1}°)",
                    k + 1,
                    r.projection_error,
                    t * 1e3,
                    a.to_degrees()
                ));
            }
        }
    }
    println!("castle: lost although within 1 cm and 5° of the truth: {false_alarms:?}");
    // Both at frame 28, the frame from which edge-only tracking diverges.
    assert!(false_alarms.len() <= 2, "{false_alarms:?}");
}
