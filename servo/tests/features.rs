//! Point features as a specification: the interaction matrix is the image motion of a point
//! under a camera screw (central differences of the projection), a tag's corners in the order
//! the pose estimator of vigil-vision assumes, the centroid's matrix, the depth choices, and bad
//! input rejected by name, never a NaN.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vigil_servo::ServoError;
use vigil_servo::feature::{DepthChoice, ImagePoint, PointFeatures, centroid, tag_corners};
use vigil_servo::law::{Law, LawOptions};
use vigil_vision::apriltag::estimate_pose;
use vigil_vision::camera::Camera;

/// The point `p` (optical frame) seen from the camera moved by the screw `xi` (v, ω) for `h`
/// seconds: `exp(−ξ h) p`.
fn moved(p: &Point3<f64>, xi: &[f64; 6], h: f64) -> Point3<f64> {
    let motion = Isometry3::from_parts(
        Translation3::new(xi[0] * h, xi[1] * h, xi[2] * h),
        UnitQuaternion::from_scaled_axis(Vector3::new(xi[3], xi[4], xi[5]) * h),
    );
    // A constant screw integrated exactly would be exp; to second order in h the central
    // difference is the same, and that is all the derivative needs.
    motion.inverse_transform_point(p)
}

#[test]
fn the_interaction_matrix_is_the_image_motion_under_a_camera_screw() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut worst = 0.0_f64;
    for _ in 0..200 {
        let p = Point3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(0.5..4.0),
        );
        let f = ImagePoint::from_camera_point(&p, || "p".into()).unwrap();
        let l = f.interaction();
        for k in 0..6 {
            let mut xi = [0.0; 6];
            xi[k] = 1.0;
            let h = 1e-6;
            let s = |h: f64| {
                let q = moved(&p, &xi, h);
                [q.x / q.z, q.y / q.z]
            };
            let (a, b) = (s(h), s(-h));
            for r in 0..2 {
                let numeric = (a[r] - b[r]) / (2.0 * h);
                worst = worst.max((numeric - l[r][k]).abs());
            }
        }
    }
    println!("point interaction matrix vs central differences: {worst:.1e}");
    assert!(worst < 1e-7, "{worst:e}");
}

#[test]
fn tag_corners_are_in_the_order_the_pose_estimator_assumes() {
    let camera = Camera::from_fovy(640, 480, 1.0).unwrap();
    let c_m_o = Isometry3::from_parts(
        Translation3::new(0.05, -0.03, 0.8),
        UnitQuaternion::from_euler_angles(3.0, 0.2, -0.3),
    );
    let size = 0.16;
    let corners = tag_corners(size).map(|p| {
        let c = c_m_o * p;
        camera.project([c.x, c.y, c.z]).unwrap()
    });
    let poses = estimate_pose(&corners, size, &camera).unwrap();
    let best = poses.best().c_m_o;
    let dt = (best.translation.vector - c_m_o.translation.vector).norm();
    let dr = best.rotation.angle_to(&c_m_o.rotation);
    println!("tag pose from our corners: {dt:.1e} m, {dr:.1e} rad");
    assert!(dt < 1e-9 && dr < 1e-9, "{dt:e} m {dr:e} rad");
}

#[test]
fn the_centroid_matrix_is_the_mean_of_the_point_matrices() {
    let points: Vec<ImagePoint> = [(0.1, -0.2, 1.0), (-0.3, 0.05, 2.0), (0.2, 0.3, 0.7)]
        .iter()
        .map(|&(x, y, z)| ImagePoint { x, y, z })
        .collect();
    let (c, l) = centroid(&points);
    assert!((c[0] - 0.0).abs() < 1e-15 && (c[1] - 0.05).abs() < 1e-15);
    // The centroid's motion under a screw equals the mean of the points' motions.
    let xi = [0.3, -0.1, 0.2, 0.05, -0.2, 0.1];
    for (r, row) in l.iter().enumerate() {
        let ours: f64 = row.iter().zip(&xi).map(|(a, b)| a * b).sum();
        let mean: f64 = points
            .iter()
            .map(|p| (0..6).map(|k| p.interaction()[r][k] * xi[k]).sum::<f64>())
            .sum::<f64>()
            / 3.0;
        assert!((ours - mean).abs() < 1e-15);
    }
}

#[test]
fn depth_choices_replace_the_current_depths() {
    let mut current = PointFeatures::new("current", 4);
    let mut desired = PointFeatures::new("desired", 4);
    current
        .set_from_image(&[[0.1, 0.0], [0.0, 0.1]], &[1.0, 3.0])
        .unwrap();
    desired
        .set_from_image(&[[0.0, 0.0], [0.0, 0.0]], &[0.5, 0.6])
        .unwrap();
    let z = |c: &PointFeatures| c.points().iter().map(|p| p.z).collect::<Vec<_>>();
    let mut c = current.clone();
    c.apply_depth(DepthChoice::Mean, &desired).unwrap();
    assert_eq!(z(&c), [2.0, 2.0]);
    let mut c = current.clone();
    c.apply_depth(DepthChoice::Desired, &desired).unwrap();
    assert_eq!(z(&c), [0.5, 0.6]);
    let mut c = current.clone();
    c.apply_depth(DepthChoice::Constant(1.5), &desired).unwrap();
    assert_eq!(z(&c), [1.5, 1.5]);
    assert!(matches!(
        c.apply_depth(DepthChoice::Constant(-1.0), &desired),
        Err(ServoError::Option {
            option: "depth",
            ..
        })
    ));
}

#[test]
fn desired_features_from_a_pose_behind_the_camera_are_rejected_by_point() {
    let mut desired = PointFeatures::new("desired", 4);
    let behind = Isometry3::translation(0.0, 0.0, -1.0);
    let err = desired
        .set_from_pose(&behind, &tag_corners(0.2))
        .unwrap_err();
    println!("{err}");
    assert!(
        matches!(&err, ServoError::Feature { feature, field: "Z", .. } if feature == "desired point 0"),
        "{err}"
    );
    assert!(desired.is_empty());
}

#[test]
fn bad_points_give_an_error_naming_them_never_a_nan_velocity() {
    let good = |n: usize| -> Vec<ImagePoint> {
        (0..n)
            .map(|i| ImagePoint {
                x: 0.1 * i as f64,
                y: -0.05 * i as f64,
                z: 1.0 + 0.1 * i as f64,
            })
            .collect()
    };
    let mut law = Law::new(LawOptions::default(), 4).unwrap();
    let desired = good(4);
    let cases: Vec<(Vec<ImagePoint>, &str, &str)> = vec![
        (
            {
                let mut c = good(4);
                c[2].z = -0.5;
                c
            },
            "current point 2",
            "z",
        ),
        (
            {
                let mut c = good(4);
                c[1].x = f64::NAN;
                c
            },
            "current point 1",
            "x",
        ),
        (
            {
                let mut c = good(4);
                c[3].z = 0.0;
                c
            },
            "current point 3",
            "z",
        ),
        (
            {
                let mut c = good(4);
                c[0].y = f64::INFINITY;
                c
            },
            "current point 0",
            "y",
        ),
    ];
    for (current, feature, field) in cases {
        let err = law.velocity(&current, &desired).unwrap_err();
        println!("{err}");
        match err {
            ServoError::Feature {
                feature: f,
                field: g,
                ..
            } => assert_eq!((f.as_str(), g), (feature, field)),
            other => panic!("{other}"),
        }
    }
    let err = law.velocity(&good(3), &desired).unwrap_err();
    assert!(matches!(err, ServoError::Count { .. }), "{err}");
    let err = law.velocity(&good(5), &good(5)).unwrap_err();
    assert!(matches!(err, ServoError::Count { .. }), "{err}");
    let v = law.velocity(&good(4), &desired).unwrap();
    assert!(v.iter().all(|x| x.is_finite()));
    // A point behind the camera as seen from a pose.
    let mut current = PointFeatures::new("current", 4);
    let err = current
        .set_from_pose(
            &Isometry3::translation(0.0, 0.0, 0.05),
            &[Point3::new(0.0, 0.0, -0.1)],
        )
        .unwrap_err();
    assert!(
        matches!(&err, ServoError::Feature { feature, field: "Z", .. } if feature == "current point 0"),
        "{err}"
    );
}
