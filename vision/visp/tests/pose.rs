//! Specification of ViSP pose vectors and pose files.

mod common;

use common::*;
use vigil_visp::{read_pose_file, transform_from_pose_vector};

#[test]
fn a_pose_vector_is_a_translation_and_a_theta_u_rotation() {
    let theta_u = [0.3, -0.2, 0.9];
    let angle = theta_u.iter().map(|v| v * v).sum::<f64>().sqrt();
    let axis = theta_u.map(|v| v / angle);
    let expected = rotation(axis, angle);
    let t =
        transform_from_pose_vector([0.1, -0.2, 0.5, theta_u[0], theta_u[1], theta_u[2]]).unwrap();
    let t = rows(&t);
    for r in 0..3 {
        for c in 0..3 {
            assert!((t[r][c] - expected[r][c]).abs() < 1e-12, "R[{r}][{c}]");
        }
    }
    assert_eq!([t[0][3], t[1][3], t[2][3]], [0.1, -0.2, 0.5]);
    assert_eq!(t[3], [0.0, 0.0, 0.0, 1.0]);
}

#[test]
fn the_cube_pose_file_puts_the_cube_half_a_metre_in_front_of_the_camera() {
    let t = read_pose_file(&mbt().join("cube.0.pos")).unwrap();
    assert_eq!(
        <[f64; 3]>::from(t.translation.vector),
        [0.02231950571, 0.1071368004, 0.5071128378]
    );
    let (_, angle) = pose_step(&t, &transform_from_pose_vector([0.0; 6]).unwrap());
    let expected =
        (2.100485509f64.powi(2) + 1.146812236f64.powi(2) + 0.4560126437f64.powi(2)).sqrt();
    assert!((angle - expected).abs() < 1e-9, "{angle} vs {expected}");
}
