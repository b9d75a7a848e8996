//! Specification of `servo_control_law` (vpServo on point features) against the IBVS law
//! written out here: v = −λ L⁺ (s − s*), L the stacked point interaction matrices.

use vigil_visp::{Error, InteractionMatrix, ServoPoint, servo_control_law};

fn point(x: f64, y: f64, z: f64) -> ServoPoint {
    ServoPoint { x, y, z }
}

/// The 2×6 interaction matrix of a normalised image point (Chaumette & Hutchinson 2006).
fn point_interaction(p: &ServoPoint) -> [[f64; 6]; 2] {
    let (x, y, z) = (p.x, p.y, p.z);
    [
        [-1.0 / z, 0.0, x / z, x * y, -(1.0 + x * x), y],
        [0.0, -1.0 / z, y / z, 1.0 + y * y, -x * y, -x],
    ]
}

/// Solves the 6×6 system `a x = b` by Gaussian elimination with partial pivoting.
fn solve6(mut a: [[f64; 6]; 6], mut b: [f64; 6]) -> [f64; 6] {
    for col in 0..6 {
        let pivot = (col..6)
            .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
            .unwrap();
        a.swap(col, pivot);
        b.swap(col, pivot);
        let pivot_row = a[col];
        let pivot_b = b[col];
        for (row, rhs) in a.iter_mut().zip(b.iter_mut()).skip(col + 1) {
            let f = row[col] / pivot_row[col];
            for (x, p) in row[col..].iter_mut().zip(&pivot_row[col..]) {
                *x -= f * p;
            }
            *rhs -= f * pivot_b;
        }
    }
    let mut x = [0.0; 6];
    for row in (0..6).rev() {
        let rest: f64 = (row + 1..6).map(|k| a[row][k] * x[k]).sum();
        x[row] = (b[row] - rest) / a[row][row];
    }
    x
}

/// v = −λ (LᵀL)⁻¹ Lᵀ e, valid for L of full column rank (≥ 3 points in general position).
fn expected_velocity(l: &[[f64; 6]], e: &[f64], gain: f64) -> [f64; 6] {
    let mut ltl = [[0.0; 6]; 6];
    let mut lte = [0.0; 6];
    for (row, &err) in l.iter().zip(e) {
        for i in 0..6 {
            lte[i] += row[i] * err;
            for j in 0..6 {
                ltl[i][j] += row[i] * row[j];
            }
        }
    }
    solve6(ltl, lte).map(|v| -gain * v)
}

fn scene() -> (Vec<ServoPoint>, Vec<ServoPoint>) {
    let current = vec![
        point(-0.12, -0.08, 0.9),
        point(0.15, -0.11, 1.1),
        point(0.13, 0.14, 1.0),
        point(-0.1, 0.12, 0.8),
    ];
    let desired = vec![
        point(-0.1, -0.1, 0.5),
        point(0.1, -0.1, 0.5),
        point(0.1, 0.1, 0.5),
        point(-0.1, 0.1, 0.5),
    ];
    (current, desired)
}

fn check(kind: InteractionMatrix, l: impl Fn(usize) -> [[f64; 6]; 2]) {
    let (current, desired) = scene();
    let gain = 0.7;
    let step = servo_control_law(&current, &desired, kind, gain).unwrap();
    let rows: Vec<[f64; 6]> = (0..current.len()).flat_map(l).collect();
    let e: Vec<f64> = current
        .iter()
        .zip(&desired)
        .flat_map(|(s, d)| [s.x - d.x, s.y - d.y])
        .collect();
    for (k, (got, want)) in step.error.iter().zip(&e).enumerate() {
        assert!((got - want).abs() < 1e-15, "{kind:?} e[{k}]");
    }
    for (k, (got, want)) in step
        .interaction
        .iter()
        .zip(rows.iter().flatten())
        .enumerate()
    {
        assert!(
            (got - want).abs() < 1e-12,
            "{kind:?} L[{}][{}]",
            k / 6,
            k % 6
        );
    }
    let v = expected_velocity(&rows, &e, gain);
    for k in 0..6 {
        assert!(
            (step.velocity[k] - v[k]).abs() < 1e-9,
            "{kind:?} v[{k}]: {step:?} vs {v:?}"
        );
    }
}

#[test]
fn the_current_interaction_matrix_gives_the_ibvs_velocity() {
    let (current, _) = scene();
    check(InteractionMatrix::Current, |k| {
        point_interaction(&current[k])
    });
}

#[test]
fn the_desired_interaction_matrix_gives_the_ibvs_velocity() {
    let (_, desired) = scene();
    check(InteractionMatrix::Desired, |k| {
        point_interaction(&desired[k])
    });
}

#[test]
fn the_mean_interaction_matrix_averages_current_and_desired() {
    let (current, desired) = scene();
    check(InteractionMatrix::Mean, |k| {
        let (a, b) = (
            point_interaction(&current[k]),
            point_interaction(&desired[k]),
        );
        std::array::from_fn(|r| std::array::from_fn(|c| (a[r][c] + b[r][c]) / 2.0))
    });
}

#[test]
fn mismatched_point_lists_are_rejected() {
    let (current, desired) = scene();
    let err =
        servo_control_law(&current, &desired[..3], InteractionMatrix::Current, 0.5).unwrap_err();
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

#[test]
fn a_point_behind_the_camera_is_rejected() {
    let (mut current, desired) = scene();
    current[0].z = -1.0;
    assert!(servo_control_law(&current, &desired, InteractionMatrix::Current, 0.5).is_err());
}
