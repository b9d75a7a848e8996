//! The tag tracker: states across occlusion, no pose without a measurement, flip-free poses
//! for near-fronto-parallel tags, rejected jumps and camera-motion prediction.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vigil_vision::GrayImage;
use vigil_vision::apriltag::{
    Detection, Detector, DetectorOptions, Family, LIBAPRILTAG_TO_PIXEL_CENTRE, estimate_pose,
};
use vigil_vision::camera::Camera;
use vigil_vision::track::{RejectReason, TagTrack, TrackOptions, TrackState, Verdict};

const BENCH: &str =
    "/usr/share/visp-images-data/ViSP-images/AprilTag/benchmark/640x480/tag36_11_640x480.png";

/// The camera of ViSP's AprilTag benchmark (u0 = 320, v0 = 240 in libapriltag's pixel
/// convention), in vigil's.
fn bench_camera() -> Camera {
    let d = LIBAPRILTAG_TO_PIXEL_CENTRE;
    Camera::from_visp(700.0, 700.0, 320.0 + d, 240.0 + d, None).unwrap()
}

/// The benchmark image with a grey patch over the left half of tag `id`'s bounding box.
fn occluded(image: &GrayImage, det: &Detection) -> GrayImage {
    let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for [u, v] in det.corners {
        (x0, y0, x1, y1) = (x0.min(u), y0.min(v), x1.max(u), y1.max(v));
    }
    let mut data = image.data().to_vec();
    let w = image.width() as usize;
    for y in (y0 as usize - 2)..=(y1 as usize + 2) {
        for x in (x0 as usize - 2)..=((x0 + x1) as usize / 2) {
            data[y * w + x] = 128;
        }
    }
    GrayImage::new(image.width(), image.height(), data).unwrap()
}

#[test]
fn an_occluded_tag_is_lost_without_a_pose_then_reacquired() {
    let image = GrayImage::load(BENCH).unwrap();
    let mut detector = Detector::new(Family::Tag36h11, DetectorOptions::default()).unwrap();
    let camera = bench_camera();
    let first = detector.detect(image.view());
    let tag0 = first.iter().find(|d| d.id == 0).unwrap().clone();
    let hidden = occluded(&image, &tag0);
    let mut track = TagTrack::new(Family::Tag36h11, 0, 0.2, TrackOptions::default());
    assert_eq!(track.state(), TrackState::Searching);

    let a = track.update(&first, &camera, None);
    assert_eq!(
        (a.state, a.verdict),
        (TrackState::Tracking, Verdict::Detected)
    );
    let pose = a.pose.unwrap();

    let second = detector.detect(hidden.view());
    assert!(second.iter().all(|d| d.id != 0), "tag 0 must be hidden");
    assert_eq!(second.len(), 4, "the other tags stay visible");
    let b = track.update(&second, &camera, None);
    assert_eq!(
        (b.state, b.verdict),
        (TrackState::Lost, Verdict::NotDetected)
    );
    assert_eq!((b.pose, b.corners), (None, None), "no pose is invented");
    assert_eq!(b.predicted, Some(pose));

    let c = track.update(&detector.detect(image.view()), &camera, None);
    assert_eq!(
        (c.state, c.verdict),
        (TrackState::Reacquired, Verdict::Detected)
    );
    assert!((c.pose.unwrap().translation.vector - pose.translation.vector).norm() < 1e-9);
    let d = track.update(&detector.detect(image.view()), &camera, None);
    assert_eq!(d.state, TrackState::Tracking);
}

/// Corners of a tag of side `size` at pose `c_m_o` (ViSP tag frame), libapriltag's order.
fn project_tag(camera: &Camera, c_m_o: &Isometry3<f64>, size: f64) -> [[f64; 2]; 4] {
    let h = size / 2.0;
    // libapriltag's corners (−1, 1), (1, 1), (1, −1), (−1, −1) in its own tag frame (y down on
    // the print) are, in ViSP's tag frame (y up), (−1, −1), (1, −1), (1, 1), (−1, 1).
    [(-h, -h), (h, -h), (h, h), (-h, h)].map(|(x, y)| {
        let p = c_m_o * nalgebra::Point3::new(x, y, 0.0);
        camera.project([p.x, p.y, p.z]).unwrap()
    })
}

fn detection(corners: [[f64; 2]; 4]) -> Detection {
    let c = corners
        .iter()
        .fold([0.0, 0.0], |a, p| [a[0] + p[0] / 4.0, a[1] + p[1] / 4.0]);
    Detection {
        family: Family::Tag36h11,
        id: 3,
        hamming: 0,
        decision_margin: 50.0,
        center: c,
        corners,
        homography: [[0.0; 3]; 3],
    }
}

/// Over 200 noisy frames of a tag tilted by `tilt` rad at `dist` m (corner noise uniform in
/// ±`noise` px): how often the best single-frame pose is flipped, and how often the tracked one
/// is (or missing).
fn flips(tilt: f64, dist: f64, noise: f64) -> (u32, u32) {
    let camera = Camera::from_fovy(320, 240, 60f64.to_radians()).unwrap();
    let truth = Isometry3::from_parts(
        Translation3::new(0.02, -0.01, dist),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI + tilt),
    );
    let size = 0.2;
    let clean = project_tag(&camera, &truth, size);
    // A flip mirrors the tag's tilt about the line of sight: compare the parts of the tag
    // normals (ViSP tag z, towards the camera) across that line.
    let tilt_of = |p: &Isometry3<f64>| {
        let n = p.rotation * Vector3::z();
        let d = p.translation.vector.normalize();
        n - d * n.dot(&d)
    };
    let true_tilt = tilt_of(&truth);
    let flipped = |p: &Isometry3<f64>| tilt_of(p).dot(&true_tilt) < 0.0;
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut track = TagTrack::new(Family::Tag36h11, 3, size, TrackOptions::default());
    track.update(&[detection(clean)], &camera, None);
    let (mut raw, mut tracked) = (0, 0);
    for _ in 0..200 {
        let noisy = clean.map(|[u, v]| {
            [
                u + rng.random_range(-noise..noise),
                v + rng.random_range(-noise..noise),
            ]
        });
        raw += u32::from(flipped(
            &estimate_pose(&noisy, size, &camera).unwrap().best().c_m_o,
        ));
        let obs = track.update(&[detection(noisy)], &camera, None);
        tracked += u32::from(obs.pose.is_none_or(|p| flipped(&p)));
    }
    (raw, tracked)
}

#[test]
fn tracking_halves_the_pose_flips_of_ambiguous_views_and_never_adds_any() {
    let scenarios = [
        (0.2, 2.0, 0.2),
        (0.3, 3.0, 0.2),
        (0.4, 3.0, 0.2),
        (0.4, 2.0, 0.5),
        (0.3, 2.0, 0.5),
    ];
    let (mut raw_total, mut tracked_total) = (0, 0);
    for (tilt, dist, noise) in scenarios {
        let (raw, tracked) = flips(tilt, dist, noise);
        assert!(
            tracked <= raw,
            "tilt {tilt}, {dist} m, ±{noise} px: {raw} raw, {tracked} tracked"
        );
        raw_total += raw;
        tracked_total += tracked;
    }
    assert!(
        raw_total >= 50,
        "the scenarios must be ambiguous: {raw_total} raw flips"
    );
    assert!(
        2 * tracked_total <= raw_total,
        "{raw_total} raw flips, {tracked_total} tracked"
    );
}

#[test]
fn a_clear_view_never_flips() {
    assert_eq!(flips(0.4, 1.0, 0.5), (0, 0));
}

#[test]
fn a_pose_that_jumps_away_from_the_prediction_is_rejected() {
    let camera = Camera::from_fovy(320, 240, 60f64.to_radians()).unwrap();
    let near = Isometry3::from_parts(
        Translation3::new(0.0, 0.0, 1.0),
        UnitQuaternion::from_euler_angles(std::f64::consts::PI + 0.4, 0.3, 0.0),
    );
    let far = Isometry3::from_parts(Translation3::new(0.3, 0.0, 2.5), near.rotation);
    let mut track = TagTrack::new(Family::Tag36h11, 3, 0.1, TrackOptions::default());
    track.update(
        &[detection(project_tag(&camera, &near, 0.1))],
        &camera,
        None,
    );
    let obs = track.update(&[detection(project_tag(&camera, &far, 0.1))], &camera, None);
    assert!(
        matches!(obs.verdict, Verdict::Rejected(RejectReason::Jump { .. })),
        "{obs:?}"
    );
    assert!(obs.pose.is_none() && obs.corners.is_some());
    assert_eq!(obs.state, TrackState::Lost);
}

#[test]
fn camera_motion_moves_the_prediction() {
    let camera = Camera::from_fovy(320, 240, 60f64.to_radians()).unwrap();
    let pose = Isometry3::from_parts(
        Translation3::new(0.05, 0.0, 1.2),
        UnitQuaternion::from_euler_angles(std::f64::consts::PI + 0.3, -0.2, 0.1),
    );
    let mut track = TagTrack::new(Family::Tag36h11, 3, 0.1, TrackOptions::default());
    track.update(
        &[detection(project_tag(&camera, &pose, 0.1))],
        &camera,
        None,
    );
    let measured = track.last_pose().unwrap();
    let motion = Isometry3::translation(0.0, 0.0, -0.2);
    let obs = track.update(&[], &camera, Some(&motion));
    let predicted = obs.predicted.unwrap();
    assert!((predicted.translation.z - (measured.translation.z - 0.2)).abs() < 1e-12);
    assert_eq!(obs.verdict, Verdict::NotDetected);
}

#[test]
fn the_tag_tracker_follows_every_tag_of_the_family() {
    use vigil_vision::track::TagTracker;
    let image = GrayImage::load(BENCH).unwrap();
    let mut tracker = TagTracker::new(
        Family::Tag36h11,
        0.2,
        bench_camera(),
        DetectorOptions::default(),
        TrackOptions::default(),
    )
    .unwrap();
    let first = tracker.process(image.view(), None);
    assert_eq!(
        first.iter().map(|(id, _)| *id).collect::<Vec<_>>(),
        [0, 1, 2, 3, 4]
    );
    assert!(first.iter().all(|(_, o)| o.verdict == Verdict::Detected));
    let raw = Detector::new(Family::Tag36h11, DetectorOptions::default())
        .unwrap()
        .detect(image.view());
    let tag0 = raw.iter().find(|d| d.id == 0).unwrap();
    let corners = first[0].1.corners.unwrap();
    assert_eq!(corners, tag0.corners, "the detector's corners, unchanged");
    let hidden = occluded(&image, tag0);
    let second = tracker.process(hidden.view(), None);
    assert_eq!(second.len(), 5, "a lost tag keeps its track");
    assert_eq!(second[0].1.state, TrackState::Lost);
    assert!(
        second[1..]
            .iter()
            .all(|(_, o)| o.state == TrackState::Tracking)
    );
}
