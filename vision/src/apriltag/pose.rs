//! Tag pose from its four corners: homography initialisation (IPPE, which yields both planar
//! solutions in closed form), then Gauss–Newton refinement of each on the reprojection error.
//!
//! A planar square seen in perspective has two poses that explain its corners almost equally
//! well (a rotation "flip" about an axis in the tag plane); near fronto-parallel views the two
//! errors are close and the better one can switch between frames (AprilTag issue #71). Both are
//! returned, sorted by error, and [`TagPoses::closest_to`] picks the one consistent with a
//! previous pose when tracking.
//!
//! Frames. Computation happens in libapriltag's tag frame (x right and y down on the printed
//! tag, z into it; the corners of [`super::Detection::corners`] at (−s/2, s/2), (s/2, s/2),
//! (s/2, −s/2), (−s/2, −s/2)). Results are in **ViSP's tag frame** (x right, y up, z out of the
//! tag towards the viewer), converted in one place, [`visp_from_apriltag`]:
//! `R_visp = R_apriltag · diag(1, −1, −1)`.

use nalgebra::{
    Isometry3, Matrix2, Matrix3, Matrix6, Rotation3, SMatrix, SVector, Translation3,
    UnitQuaternion, Vector2, Vector3, Vector6,
};

use crate::VisionError;
use crate::camera::Camera;

/// One pose hypothesis of a tag.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TagPose {
    /// `cMo`: the tag frame (ViSP convention, see the module doc) expressed in the camera's
    /// optical frame (x right, y down, z forward), metres.
    pub c_m_o: Isometry3<f64>,
    /// RMS distance, in undistorted pixels, between the corners and their reprojection.
    pub error: f64,
}

/// Both planar pose solutions of a tag, the better (lower error) first. When the view has a
/// single minimum (near fronto-parallel, noisy corners) both refinements can end at the same
/// pose, and the two solutions are then equal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TagPoses {
    /// `[best, alternative]`, sorted by [`TagPose::error`].
    pub solutions: [TagPose; 2],
}

impl TagPoses {
    /// The solution with the lowest reprojection error.
    pub fn best(&self) -> &TagPose {
        &self.solutions[0]
    }

    /// The solution whose rotation is closest (smallest angle) to `previous`'s: the
    /// disambiguation to use while tracking, when the two errors are close.
    pub fn closest_to(&self, previous: &Isometry3<f64>) -> &TagPose {
        let angle = |p: &TagPose| p.c_m_o.rotation.angle_to(&previous.rotation);
        let [a, b] = &self.solutions;
        if angle(b) < angle(a) { b } else { a }
    }
}

/// The one place where libapriltag's tag frame becomes ViSP's: a rotation of π about the tag's
/// x axis, `R_visp = R_apriltag · diag(1, −1, −1)` (the translation is unchanged).
pub fn visp_from_apriltag(c_m_apriltag: &Isometry3<f64>) -> Isometry3<f64> {
    let flip = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    Isometry3::from_parts(c_m_apriltag.translation, c_m_apriltag.rotation * flip)
}

/// Both poses of a square tag of side `tag_size` (metres: the side of the detected square,
/// see [`super::TagGrid`]) whose corners, in libapriltag's order, are at pixels `corners` of
/// `camera`, both in vigil's pixel-centre convention (as [`super::Detector::detect`] returns
/// them).
pub fn estimate_pose(
    corners: &[[f64; 2]; 4],
    tag_size: f64,
    camera: &Camera,
) -> Result<TagPoses, VisionError> {
    check_inputs(corners, tag_size)?;
    let problem = Problem::new(corners, tag_size, camera);
    let (model, image) = (problem.model, problem.image);
    let h = homography(&model, &image).ok_or_else(|| VisionError::DegenerateCorners {
        reason: format!("no homography maps a square onto {corners:?} (collinear corners?)"),
    })?;
    let mut solutions = ippe(&h).map(|rotation| {
        let translation = problem.translation_for(&rotation);
        let refined = problem.refine(Isometry3::from_parts(translation.into(), rotation.into()));
        TagPose {
            c_m_o: visp_from_apriltag(&refined),
            error: problem.rms_error(&refined),
        }
    });
    if solutions
        .iter()
        .any(|s| !s.error.is_finite() || s.c_m_o.translation.z <= 0.0)
    {
        return Err(VisionError::DegenerateCorners {
            reason: format!("no pose in front of the camera explains {corners:?}"),
        });
    }
    solutions.sort_by(|a, b| a.error.total_cmp(&b.error));
    Ok(TagPoses { solutions })
}

/// Rejects a non-positive tag size and non-finite corners.
fn check_inputs(corners: &[[f64; 2]; 4], tag_size: f64) -> Result<(), VisionError> {
    if !(tag_size.is_finite() && tag_size > 0.0) {
        return Err(VisionError::TagSize { size: tag_size });
    }
    if corners.iter().flatten().any(|v| !v.is_finite()) {
        return Err(VisionError::DegenerateCorners {
            reason: format!("non-finite corner in {corners:?}"),
        });
    }
    Ok(())
}

/// The pose of a tag refined from `guess` (`cMo`, ViSP tag frame) instead of from the
/// homography: while tracking, the prediction can lead to the right one of two planar minima
/// when noise has merged both homography seeds into the wrong one. Same inputs and errors as
/// [`estimate_pose`].
pub fn refine_pose(
    corners: &[[f64; 2]; 4],
    tag_size: f64,
    camera: &Camera,
    guess: &Isometry3<f64>,
) -> Result<TagPose, VisionError> {
    check_inputs(corners, tag_size)?;
    let problem = Problem::new(corners, tag_size, camera);
    // `visp_from_apriltag` is its own inverse (a rotation of π about x).
    let refined = problem.refine(visp_from_apriltag(guess));
    let error = problem.rms_error(&refined);
    if !error.is_finite() || refined.translation.z <= 0.0 {
        return Err(VisionError::DegenerateCorners {
            reason: format!("no pose in front of the camera near the guess explains {corners:?}"),
        });
    }
    Ok(TagPose {
        c_m_o: visp_from_apriltag(&refined),
        error,
    })
}

/// The homography `H` (with `H[2][2] = 1`) mapping the model's (x, y) to normalized image
/// points, from the four correspondences; `None` if they are degenerate.
fn homography(model: &[Vector3<f64>; 4], image: &[Vector2<f64>; 4]) -> Option<Matrix3<f64>> {
    let mut a = SMatrix::<f64, 8, 8>::zeros();
    let mut b = SVector::<f64, 8>::zeros();
    for (k, (m, p)) in model.iter().zip(image).enumerate() {
        let (x, y, u, v) = (m.x, m.y, p.x, p.y);
        a.row_mut(2 * k)
            .copy_from_slice(&[x, y, 1.0, 0.0, 0.0, 0.0, -u * x, -u * y]);
        a.row_mut(2 * k + 1)
            .copy_from_slice(&[0.0, 0.0, 0.0, x, y, 1.0, -v * x, -v * y]);
        b[2 * k] = u;
        b[2 * k + 1] = v;
    }
    let h = a.lu().solve(&b)?;
    let h = Matrix3::new(h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7], 1.0);
    h.iter().all(|v| v.is_finite()).then_some(h)
}

/// IPPE (Collins & Bartoli, 2014): the two rotations of a plane whose homography (model plane
/// centred on the origin → normalized image) is `h`, from the homography's Jacobian at the
/// origin.
fn ippe(h: &Matrix3<f64>) -> [Rotation3<f64>; 2] {
    let v = Vector2::new(h[(0, 2)], h[(1, 2)]) / h[(2, 2)];
    let jacobian = Matrix2::new(
        h[(0, 0)] - h[(2, 0)] * v.x,
        h[(0, 1)] - h[(2, 1)] * v.x,
        h[(1, 0)] - h[(2, 0)] * v.y,
        h[(1, 1)] - h[(2, 1)] * v.y,
    ) / h[(2, 2)];
    // Rv turns the optical axis onto the ray through the origin's image.
    let ray = Vector3::new(v.x, v.y, 1.0).normalize();
    let rv = Rotation3::rotation_between(&Vector3::z(), &ray).unwrap_or_else(Rotation3::identity);
    let rvm = rv.matrix();
    let b = Matrix2::new(
        rvm[(0, 0)] - v.x * rvm[(2, 0)],
        rvm[(0, 1)] - v.x * rvm[(2, 1)],
        rvm[(1, 0)] - v.y * rvm[(2, 0)],
        rvm[(1, 1)] - v.y * rvm[(2, 1)],
    );
    let a = b.try_inverse().unwrap_or_else(Matrix2::identity) * jacobian;
    let gamma = a.singular_values().max();
    let r22 = a / gamma;
    let m = Matrix2::identity() - r22.transpose() * r22;
    let b0 = m[(0, 0)].max(0.0).sqrt();
    let b1 = m[(1, 1)].max(0.0).sqrt() * if m[(0, 1)] < 0.0 { -1.0 } else { 1.0 };
    [1.0, -1.0].map(|sign| {
        let c1 = Vector3::new(r22[(0, 0)], r22[(1, 0)], sign * b0);
        let c2 = Vector3::new(r22[(0, 1)], r22[(1, 1)], sign * b1);
        let c3 = c1.cross(&c2);
        let local = Matrix3::from_columns(&[c1, c2, c3]);
        // Re-orthonormalise against rounding.
        rv * Rotation3::from_matrix(&local)
    })
}

/// The corners of one tag: model points (libapriltag's tag frame), their normalized image
/// points, and the focal lengths that turn normalized residuals into pixels.
struct Problem {
    model: [Vector3<f64>; 4],
    image: [Vector2<f64>; 4],
    scale: Vector2<f64>,
}

impl Problem {
    /// The correspondences of a tag of side `tag_size` seen at `corners` by `camera`.
    fn new(corners: &[[f64; 2]; 4], tag_size: f64, camera: &Camera) -> Problem {
        let image = corners.map(|uv| Vector2::from(camera.pixel_to_normalized(uv)));
        let model = vigil_geom::tag::apriltag_corners(tag_size).map(|p| p.coords);
        Problem {
            model,
            image,
            scale: Vector2::new(camera.px, camera.py),
        }
    }

    /// The least-squares translation for a given rotation: each point gives two equations
    /// linear in t, `(R·X + t)_x = x (R·X + t)_z` and the same for y.
    fn translation_for(&self, rotation: &Rotation3<f64>) -> Vector3<f64> {
        let mut ata = Matrix3::zeros();
        let mut atb = Vector3::zeros();
        for (m, p) in self.model.iter().zip(&self.image) {
            let q = rotation * m;
            for (row, rhs) in [
                (Vector3::new(1.0, 0.0, -p.x), p.x * q.z - q.x),
                (Vector3::new(0.0, 1.0, -p.y), p.y * q.z - q.y),
            ] {
                ata += row * row.transpose();
                atb += row * rhs;
            }
        }
        ata.try_inverse()
            .map_or(Vector3::new(0.0, 0.0, 1.0), |inv| inv * atb)
    }

    /// Residuals in pixels (x and y of each corner) of `pose` (camera ← libapriltag tag).
    fn residuals(&self, pose: &Isometry3<f64>) -> [Vector2<f64>; 4] {
        std::array::from_fn(|k| {
            let p = pose * nalgebra::Point3::from(self.model[k]);
            (Vector2::new(p.x / p.z, p.y / p.z) - self.image[k]).component_mul(&self.scale)
        })
    }

    fn rms_error(&self, pose: &Isometry3<f64>) -> f64 {
        let sum: f64 = self.residuals(pose).iter().map(|r| r.norm_squared()).sum();
        (sum / 4.0).sqrt()
    }

    /// Levenberg–Marquardt on the pixel reprojection error, with the update
    /// `R ← exp(δω)·R, t ← t + δt`.
    fn refine(&self, mut pose: Isometry3<f64>) -> Isometry3<f64> {
        let mut lambda = 1e-3;
        let mut cost = self.rms_error(&pose);
        for _ in 0..100 {
            let mut jtj = Matrix6::zeros();
            let mut jtr = Vector6::zeros();
            for (m, r) in self.model.iter().zip(self.residuals(&pose)) {
                let q = pose.rotation * m;
                let p = q + pose.translation.vector;
                let (iz, x, y) = (1.0 / p.z, p.x / p.z, p.y / p.z);
                let d_proj = SMatrix::<f64, 2, 3>::new(
                    self.scale.x * iz,
                    0.0,
                    -self.scale.x * x * iz,
                    0.0,
                    self.scale.y * iz,
                    -self.scale.y * y * iz,
                );
                let mut d_pose = SMatrix::<f64, 3, 6>::zeros();
                d_pose
                    .fixed_view_mut::<3, 3>(0, 0)
                    .copy_from(&(-q.cross_matrix()));
                d_pose
                    .fixed_view_mut::<3, 3>(0, 3)
                    .copy_from(&Matrix3::identity());
                let j = d_proj * d_pose;
                jtj += j.transpose() * j;
                jtr += j.transpose() * r;
            }
            let mut damped = jtj;
            for i in 0..6 {
                damped[(i, i)] *= 1.0 + lambda;
            }
            let Some(step) = damped.cholesky().map(|c| c.solve(&(-jtr))) else {
                break;
            };
            let rotation = UnitQuaternion::from_scaled_axis(step.fixed_rows::<3>(0).into_owned())
                * pose.rotation;
            let translation = Translation3::from(pose.translation.vector + step.fixed_rows::<3>(3));
            let candidate = Isometry3::from_parts(translation, rotation);
            let candidate_cost = self.rms_error(&candidate);
            if candidate_cost < cost {
                let converged = cost - candidate_cost < 1e-12 * (1.0 + cost);
                pose = candidate;
                cost = candidate_cost;
                lambda = (lambda / 10.0).max(1e-12);
                if converged || step.norm() < 1e-14 {
                    break;
                }
            } else {
                lambda *= 10.0;
                if lambda > 1e8 {
                    break;
                }
            }
        }
        pose
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> Camera {
        Camera::from_visp(700.0, 700.0, 320.0, 240.0, None).unwrap()
    }

    /// The pixels of a tag of side `size` at pose `c_m_o` (ViSP tag frame).
    fn project(c_m_o: &Isometry3<f64>, size: f64) -> [[f64; 2]; 4] {
        vigil_geom::tag::tag_corners(size).map(|corner| {
            let p = c_m_o * corner;
            camera().project([p.x, p.y, p.z]).unwrap()
        })
    }

    fn pose(axis: Vector3<f64>, angle: f64, t: Vector3<f64>) -> Isometry3<f64> {
        Isometry3::from_parts(
            t.into(),
            UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle),
        )
    }

    #[test]
    fn an_exactly_projected_tag_gives_back_its_pose_as_the_best_solution() {
        let truth = pose(
            Vector3::new(1.0, 0.3, -0.2),
            2.6,
            Vector3::new(0.1, -0.05, 1.2),
        );
        let poses = estimate_pose(&project(&truth, 0.2), 0.2, &camera()).unwrap();
        let best = poses.best();
        assert!(best.error < 1e-9, "{}", best.error);
        assert!((best.c_m_o.translation.vector - truth.translation.vector).norm() < 1e-9);
        assert!(best.c_m_o.rotation.angle_to(&truth.rotation) < 1e-9);
        assert!(poses.solutions[1].error > best.error);
    }

    #[test]
    fn the_alternative_solution_is_the_planar_flip() {
        let truth = pose(
            Vector3::new(0.0, 1.0, 0.0),
            std::f64::consts::PI - 0.3,
            Vector3::new(0.0, 0.0, 2.0),
        );
        let poses = estimate_pose(&project(&truth, 0.2), 0.2, &camera()).unwrap();
        let [best, other] = poses.solutions;
        assert!(best.c_m_o.rotation.angle_to(&truth.rotation) < 1e-8);
        // The flip tilts the tag the other way about (nearly) the same in-plane axis.
        let flip = other.c_m_o.rotation.angle_to(&truth.rotation);
        assert!(flip > 0.3, "{flip}");
        assert!(
            other.error < 1.0,
            "the flip explains the corners almost as well: {}",
            other.error
        );
        assert_eq!(poses.closest_to(&other.c_m_o), &other);
        assert_eq!(poses.closest_to(&truth), &best);
    }

    #[test]
    fn visp_frame_is_apriltags_rotated_half_a_turn_about_x() {
        let c_m_a = pose(
            Vector3::new(0.2, 1.0, 0.1),
            0.7,
            Vector3::new(0.1, 0.2, 1.0),
        );
        let c_m_v = visp_from_apriltag(&c_m_a);
        let expected = c_m_a.rotation.to_rotation_matrix().matrix()
            * Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0));
        assert!((c_m_v.rotation.to_rotation_matrix().matrix() - expected).norm() < 1e-12);
        assert_eq!(c_m_v.translation, c_m_a.translation);
    }

    #[test]
    fn bad_sizes_and_collinear_corners_are_rejected() {
        let corners = [
            [100.0, 100.0],
            [200.0, 100.0],
            [200.0, 200.0],
            [100.0, 200.0],
        ];
        for size in [0.0, -0.1, f64::NAN] {
            assert!(matches!(
                estimate_pose(&corners, size, &camera()),
                Err(VisionError::TagSize { .. })
            ));
        }
        let collinear = [
            [100.0, 100.0],
            [200.0, 100.0],
            [300.0, 100.0],
            [400.0, 100.0],
        ];
        assert!(matches!(
            estimate_pose(&collinear, 0.1, &camera()),
            Err(VisionError::DegenerateCorners { .. })
        ));
    }
}
