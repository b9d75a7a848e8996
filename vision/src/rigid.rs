//! The one pose type of vigil, [`nalgebra::Isometry3<f64>`], to and from the row-major 4×4
//! homogeneous matrices that files, ViSP and Python exchange.
//!
//! A pose `ᵃMᵦ` maps points from frame b to frame a (e.g. `cMo`: object frame → camera optical
//! frame), translation in metres.

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion};

use crate::VisionError;

/// Largest deviation from orthonormality (|RᵀR − I| entry-wise) accepted in a rotation block.
pub const ORTHONORMALITY_TOLERANCE: f64 = 1e-6;

/// The pose of a row-major homogeneous matrix `m[row][col]`. Errors (naming the entry) if an
/// entry is not finite, the last row is not `[0, 0, 0, 1]` or the rotation block is not a
/// proper rotation within [`ORTHONORMALITY_TOLERANCE`].
pub fn isometry_from_rows(m: &[[f64; 4]; 4]) -> Result<Isometry3<f64>, VisionError> {
    let bad = |reason: String| Err(VisionError::Transform { reason });
    if let Some((k, v)) = m.iter().flatten().enumerate().find(|(_, v)| !v.is_finite()) {
        return bad(format!("entry [{}][{}] is {v}, not finite", k / 4, k % 4));
    }
    if m[3] != [0.0, 0.0, 0.0, 1.0] {
        return bad(format!("last row is {:?}, not [0, 0, 0, 1]", m[3]));
    }
    let r = Matrix3::from_fn(|i, j| m[i][j]);
    let gap = (r.transpose() * r - Matrix3::identity()).amax();
    if gap > ORTHONORMALITY_TOLERANCE {
        return bad(format!(
            "rotation block is not orthonormal (|RᵀR − I| up to {gap:.2e})"
        ));
    }
    if r.determinant() < 0.0 {
        return bad("rotation block is a reflection (determinant −1)".to_string());
    }
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Ok(Isometry3::from_parts(
        Translation3::new(m[0][3], m[1][3], m[2][3]),
        rotation,
    ))
}

/// The row-major homogeneous matrix of a pose.
pub fn rows_from_isometry(pose: &Isometry3<f64>) -> [[f64; 4]; 4] {
    let h = pose.to_homogeneous();
    std::array::from_fn(|r| std::array::from_fn(|c| h[(r, c)]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn rows_round_trip_to_1e_15() {
        let pose = Isometry3::from_parts(
            Translation3::new(0.1, -0.2, 0.7),
            UnitQuaternion::from_scaled_axis(Vector3::new(0.3, -1.2, 2.0)),
        );
        let back = isometry_from_rows(&rows_from_isometry(&pose)).unwrap();
        assert!((back.to_homogeneous() - pose.to_homogeneous()).amax() < 1e-15);
    }

    #[test]
    fn bad_matrices_are_rejected_with_the_reason() {
        let mut m = rows_from_isometry(&Isometry3::identity());
        m[1][2] = f64::NAN;
        let err = isometry_from_rows(&m).unwrap_err().to_string();
        assert!(err.contains("entry [1][2]"), "{err}");
        let mut m = rows_from_isometry(&Isometry3::identity());
        m[0][0] = 2.0;
        let err = isometry_from_rows(&m).unwrap_err().to_string();
        assert!(err.contains("not orthonormal"), "{err}");
        let mut m = rows_from_isometry(&Isometry3::identity());
        m[2][2] = -1.0;
        let err = isometry_from_rows(&m).unwrap_err().to_string();
        assert!(err.contains("reflection"), "{err}");
        let mut m = rows_from_isometry(&Isometry3::identity());
        m[3][0] = 1.0;
        let err = isometry_from_rows(&m).unwrap_err().to_string();
        assert!(err.contains("last row"), "{err}");
    }
}
