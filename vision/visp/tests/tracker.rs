//! Specification of `MbtTracker` on Debian's `mbt/cube` sequence.

mod common;

use common::*;
use nalgebra::Isometry3;
use vigil_visp::{
    DEFAULT_LOST_THRESHOLD_DEG, Features, MbtTracker, PointCorrespondence, TrackResult,
    read_pose_file,
};

fn cube_tracker(features: Features) -> MbtTracker {
    MbtTracker::new(&mbt().join("cube.xml"), &mbt().join("cube.cao"), features).unwrap()
}

fn cube_init_pose() -> Isometry3<f64> {
    read_pose_file(&mbt().join("cube.0.pos")).unwrap()
}

/// Tracks `frames` from the initial pose of the sequence, returning every frame's result.
fn track_cube(features: Features, frames: &[Pgm]) -> Vec<TrackResult> {
    let mut tracker = cube_tracker(features);
    tracker
        .init_from_pose(frames[0].view(), &cube_init_pose())
        .unwrap();
    frames
        .iter()
        .map(|f| tracker.track(f.view()).unwrap())
        .collect()
}

/// Largest translation (metres) and rotation (radians) between consecutive results.
fn largest_steps(results: &[TrackResult]) -> (f64, f64) {
    results.windows(2).fold((0.0f64, 0.0f64), |(dt, dr), pair| {
        let (t, r) = pose_step(&pair[0].c_m_o, &pair[1].c_m_o);
        (dt.max(t), dr.max(r))
    })
}

/// Prints the projection-error distribution and the largest pose steps.
fn summary(label: &str, results: &[TrackResult]) {
    let errors: Vec<f64> = results.iter().map(|r| r.projection_error).collect();
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    let max = errors.iter().cloned().fold(f64::MIN, f64::max);
    let min = errors.iter().cloned().fold(f64::MAX, f64::min);
    let (dt, dr) = largest_steps(results);
    println!(
        "{label}: {} frames, projection error mean {mean:.2}° min {min:.2}° max {max:.2}°, \
         largest step {:.1} mm / {:.2}°",
        results.len(),
        dt * 1e3,
        dr.to_degrees()
    );
}

/// The eight corners of `mbt/cube.cao` (object frame, metres).
const CUBE_CORNERS: [[f64; 3]; 8] = [
    [0.0, 0.0, 0.0],
    [-0.084, 0.0, 0.0],
    [-0.084, 0.084, 0.0],
    [0.0, 0.084, 0.0],
    [0.0, 0.0, 0.084],
    [-0.084, 0.0, 0.084],
    [-0.084, 0.084, 0.084],
    [0.0, 0.084, 0.084],
];

/// Wrong initial poses: the sequence's initial pose turned about the object origin or shifted
/// in the camera frame, by amounts ViSP does not recover from.
fn wrong_initial_poses() -> Vec<(String, Isometry3<f64>)> {
    let start = cube_init_pose();
    let mut poses = Vec::new();
    for (name, axis) in [
        ("x", [1.0, 0.0, 0.0]),
        ("y", [0.0, 1.0, 0.0]),
        ("z", [0.0, 0.0, 1.0]),
    ] {
        for degrees in [20.0f64, 30.0] {
            let r = rotation(axis, degrees.to_radians());
            poses.push((
                format!("{degrees}° about {name}"),
                perturb(&start, r, [0.0; 3]),
            ));
        }
    }
    let identity = rotation([1.0, 0.0, 0.0], 0.0);
    for (name, shift) in [
        ("2 cm along x", [0.02, 0.0, 0.0]),
        ("5 cm along x", [0.05, 0.0, 0.0]),
        ("3 cm along y", [0.0, 0.03, 0.0]),
        ("10 cm along z", [0.0, 0.0, 0.1]),
    ] {
        poses.push((name.to_string(), perturb(&start, identity, shift)));
    }
    poses
}

#[test]
fn every_cube_frame_is_tracked_without_loss_with_edges_and_klt() {
    let frames = cube_frames(CUBE_FRAMES);
    let results = track_cube(Features::EdgesAndKlt, &frames);
    summary("edges + KLT", &results);
    for (k, r) in results.iter().enumerate() {
        assert!(!r.lost, "frame {k} lost: {r:?}");
    }
}

#[test]
fn the_cube_pose_moves_by_small_steps_between_consecutive_frames() {
    let frames = cube_frames(CUBE_FRAMES);
    let (dt, dr) = largest_steps(&track_cube(Features::EdgesAndKlt, &frames));
    assert!(dt < 0.010, "a {:.1} mm step between frames", dt * 1e3);
    assert!(dr < 5f64.to_radians(), "a {:.2}° step", dr.to_degrees());
}

#[test]
fn edge_only_tracking_agrees_with_edges_and_klt_over_the_first_150_frames() {
    let frames = cube_frames(150);
    let edges = track_cube(Features::Edges, &frames);
    let both = track_cube(Features::EdgesAndKlt, &frames);
    summary("edges, first 150 frames", &edges);
    for (k, (a, b)) in edges.iter().zip(&both).enumerate() {
        assert!(!a.lost, "frame {k} lost with edges only");
        let (t, r) = pose_step(&a.c_m_o, &b.c_m_o);
        assert!(
            t < 0.015 && r < 5f64.to_radians(),
            "frame {k}: {t} m, {r} rad apart"
        );
    }
}

#[test]
fn edge_only_drift_at_the_end_of_the_sequence_is_reported_lost() {
    // Near the end the cube passes the (unmodelled) tube and edge-only tracking slips onto its
    // contours; an overlay of frame 217 shows the model turned off the cube.
    let frames = cube_frames(CUBE_FRAMES);
    let results = track_cube(Features::Edges, &frames);
    summary("edges, whole sequence", &results);
    assert!(
        results[CUBE_FRAMES - 1].lost,
        "{:?}",
        results[CUBE_FRAMES - 1]
    );
}

/// A result is off the cube when it is more than 1 cm or 5° from the reference track (edges + KLT from
/// the sequence's initial pose, which an overlay shows on the cube throughout).
fn is_off(result: &TrackResult, reference: &TrackResult) -> bool {
    let (t, r) = pose_step(&result.c_m_o, &reference.c_m_o);
    t > 0.01 || r > 5f64.to_radians()
}

#[test]
fn the_lost_threshold_separates_tracked_frames_from_broken_ones() {
    let frames = cube_frames(CUBE_FRAMES);
    let reference = track_cube(Features::EdgesAndKlt, &frames);
    let mut on: Vec<f64> = reference
        .iter()
        .chain(&track_cube(Features::Edges, &frames[..150]))
        .map(|r| r.projection_error)
        .collect();
    let mut off = Vec::new();
    for features in [Features::Edges, Features::EdgesAndKlt] {
        for (_, pose) in wrong_initial_poses() {
            let mut tracker = cube_tracker(features);
            tracker.init_from_pose(frames[0].view(), &pose).unwrap();
            for (frame, truth) in frames[..10].iter().zip(&reference) {
                let r = tracker.track(frame.view()).unwrap();
                if is_off(&r, truth) {
                    off.push(r.projection_error);
                } else {
                    on.push(r.projection_error);
                }
            }
        }
    }
    on.sort_by(f64::total_cmp);
    off.sort_by(f64::total_cmp);
    let pct = |v: &[f64], p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
    println!(
        "on the cube: {} frames, median {:.1}°, 99th pct {:.1}°, max {:.1}°; \
         off: {} frames, min {:.1}°, 1st pct {:.1}°, median {:.1}°; threshold {DEFAULT_LOST_THRESHOLD_DEG}°",
        on.len(),
        pct(&on, 0.5),
        pct(&on, 0.99),
        on[on.len() - 1],
        off.len(),
        off[0],
        pct(&off, 0.01),
        pct(&off, 0.5),
    );
    assert!(
        on[on.len() - 1] < DEFAULT_LOST_THRESHOLD_DEG,
        "a false alarm"
    );
    // Projection error cannot see every wrong pose: edge-only tracking started 3 cm off along y
    // settles 4 cm off with a 17.5° error on frame 5. Allow 1% such misses.
    let missed = off
        .iter()
        .filter(|&&e| e <= DEFAULT_LOST_THRESHOLD_DEG)
        .count();
    assert!(
        missed * 100 <= off.len(),
        "{missed} of {} wrong poses not lost",
        off.len()
    );
}

#[test]
fn a_blank_frame_is_reported_lost_with_visps_reason() {
    let frames = cube_frames(2);
    for features in [Features::Edges, Features::EdgesAndKlt] {
        let mut tracker = cube_tracker(features);
        tracker
            .init_from_pose(frames[0].view(), &cube_init_pose())
            .unwrap();
        assert!(!tracker.track(frames[0].view()).unwrap().lost);
        let blank = vec![128u8; 640 * 480];
        let r = tracker
            .track(vigil_vision::GrayView::new(&blank, 640, 480, 640).unwrap())
            .unwrap();
        assert!(r.lost, "{features:?}: {r:?}");
        let reason = r.failure.unwrap_or_default();
        assert!(reason.contains("Not enough"), "{features:?}: {reason}");
    }
}

#[test]
fn reinitialising_at_the_last_good_pose_after_a_loss_resumes_tracking() {
    let frames = cube_frames(20);
    let mut tracker = cube_tracker(Features::EdgesAndKlt);
    tracker
        .init_from_pose(frames[0].view(), &cube_init_pose())
        .unwrap();
    let mut last_good = cube_init_pose();
    for frame in &frames[..10] {
        last_good = tracker.track(frame.view()).unwrap().c_m_o;
    }
    let blank = vec![0u8; 640 * 480];
    let blank = vigil_vision::GrayView::new(&blank, 640, 480, 640).unwrap();
    assert!(tracker.track(blank).unwrap().lost);
    // KLT has dropped its points: without re-initialisation the next real frame fails too.
    assert!(tracker.track(frames[10].view()).unwrap().lost);
    tracker
        .init_from_pose(frames[10].view(), &last_good)
        .unwrap();
    for (k, frame) in frames[10..].iter().enumerate() {
        let r = tracker.track(frame.view()).unwrap();
        assert!(!r.lost, "frame {} after re-initialisation: {r:?}", k + 10);
    }
}

#[test]
fn init_from_points_recovers_the_pose_that_projects_them() {
    let frame = cube_frame(0);
    let mut tracker = cube_tracker(Features::Edges);
    let cam = tracker.intrinsics();
    let truth_pose = cube_init_pose();
    let truth = rows(&truth_pose);
    // Pinhole projection written here, independently of ViSP.
    let points: Vec<PointCorrespondence> = CUBE_CORNERS
        .iter()
        .map(|&p| {
            let c: [f64; 3] = std::array::from_fn(|r| {
                (0..3).map(|k| truth[r][k] * p[k]).sum::<f64>() + truth[r][3]
            });
            PointCorrespondence {
                pixel: [cam.u0 + cam.px * c[0] / c[2], cam.v0 + cam.py * c[1] / c[2]],
                object: p,
            }
        })
        .collect();
    let found = tracker.init_from_points(frame.view(), &points).unwrap();
    let (t, r) = pose_step(&found, &truth_pose);
    assert!(
        t < 1e-6 && r < 1e-6,
        "{t} m, {r} rad from the projecting pose"
    );
    let (t, r) = pose_step(&tracker.pose(), &truth_pose);
    assert!(t < 1e-6 && r < 1e-6, "tracker pose {t} m, {r} rad off");
    assert!(!tracker.track(frame.view()).unwrap().lost);
}

#[test]
fn the_camera_comes_from_the_settings_file() {
    let cam = cube_tracker(Features::Edges).intrinsics();
    assert_eq!(
        (cam.px, cam.py, cam.u0, cam.v0),
        (547.7367575, 542.0744058, 338.7036994, 234.5083345)
    );
}

#[test]
fn a_wrong_initial_pose_is_reported_lost_on_every_frame() {
    let frames = cube_frames(10);
    let wrong = perturb(
        &cube_init_pose(),
        rotation([0.0, 1.0, 0.0], 20f64.to_radians()),
        [0.05, 0.0, 0.0],
    );
    for features in [Features::Edges, Features::EdgesAndKlt] {
        let mut tracker = cube_tracker(features);
        tracker.init_from_pose(frames[0].view(), &wrong).unwrap();
        for (k, frame) in frames.iter().enumerate() {
            let r = tracker.track(frame.view()).unwrap();
            assert!(r.lost, "{features:?}, frame {k}: {r:?}");
        }
    }
}

#[test]
fn degenerate_initial_poses_give_lost_frames_not_crashes() {
    let frames = cube_frames(3);
    let start = cube_init_pose();
    let identity = rotation([1.0, 0.0, 0.0], 0.0);
    for (name, shift) in [
        ("behind the camera", [0.0, 0.0, -1.0]),
        ("at the camera centre", [0.0, 0.0, -start.translation.z]),
        ("100 m away", [0.0, 0.0, 100.0]),
        ("far off to the side", [5.0, 0.0, 0.0]),
    ] {
        for features in [Features::Edges, Features::EdgesAndKlt] {
            let mut tracker = cube_tracker(features);
            let pose = perturb(&start, identity, shift);
            tracker.init_from_pose(frames[0].view(), &pose).unwrap();
            for frame in &frames {
                let r = tracker.track(frame.view()).unwrap();
                assert!(r.lost && r.failure.is_some(), "{name}, {features:?}: {r:?}");
            }
        }
    }
}

#[test]
fn a_frame_with_row_padding_is_tracked_like_the_packed_frame() {
    let frame = cube_frame(0);
    let stride = frame.width as usize + 17;
    let mut padded = vec![0u8; stride * frame.height as usize];
    for (row, src) in padded
        .chunks_mut(stride)
        .zip(frame.pixels.chunks(frame.width as usize))
    {
        row[..src.len()].copy_from_slice(src);
    }
    let padded_view =
        vigil_vision::GrayView::new(&padded, frame.width, frame.height, stride as u32).unwrap();
    let mut packed_tracker = cube_tracker(Features::Edges);
    let mut padded_tracker = cube_tracker(Features::Edges);
    packed_tracker
        .init_from_pose(frame.view(), &cube_init_pose())
        .unwrap();
    padded_tracker
        .init_from_pose(padded_view, &cube_init_pose())
        .unwrap();
    assert_eq!(
        packed_tracker.track(frame.view()).unwrap(),
        padded_tracker.track(padded_view).unwrap()
    );
}

#[test]
fn debians_visp_has_the_klt_tracker() {
    assert!(vigil_visp::klt_available());
}

#[test]
fn trackers_on_two_threads_give_the_results_of_one_thread() {
    let frames = cube_frames(20);
    let alone = track_cube(Features::EdgesAndKlt, &frames);
    let (a, b) = std::thread::scope(|s| {
        let a = s.spawn(|| track_cube(Features::EdgesAndKlt, &frames));
        let b = s.spawn(|| track_cube(Features::EdgesAndKlt, &frames));
        (a.join().unwrap(), b.join().unwrap())
    });
    assert_eq!(a, alone);
    assert_eq!(b, alone);
}
