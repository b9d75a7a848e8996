//! The preview controller's Riccati solution, closed loop and preview gains, checked against
//! independent computations.

use nalgebra::{Matrix4, Vector4};
use vigil_wholebody::pattern::{
    PatternError, PreviewController, PreviewParams, dare_residual, solve_dare,
};

fn controller() -> PreviewController {
    PreviewController::new(&PreviewParams::default()).unwrap()
}

fn weight(params: &PreviewParams) -> Matrix4<f64> {
    Matrix4::from_diagonal(&Vector4::new(params.q, 0.0, 0.0, 0.0))
}

#[test]
fn riccati_solution_satisfies_the_dare_to_a_tight_residual() {
    let c = controller();
    let (a, b) = c.augmented();
    let p = c.params();
    let residual = dare_residual(a, b, &weight(p), p.r, &c.riccati().p);
    println!(
        "DARE relative residual {residual:e} after {} Newton steps",
        c.riccati().iterations
    );
    assert!(residual < 1e-12, "{residual:e}");
    assert_eq!(c.riccati().p, c.riccati().p.transpose());
}

#[test]
fn riccati_solution_equals_the_limit_of_the_riccati_difference_equation() {
    let c = controller();
    let (a, b) = c.augmented();
    let params = c.params();
    let q = weight(params);
    let mut p = q;
    for _ in 0..20_000 {
        let s = params.r + (b.transpose() * p * b)[0];
        let bpa = b.transpose() * p * a;
        p = a.transpose() * p * a - bpa.transpose() * bpa / s + q;
    }
    let difference = (p - c.riccati().p).norm() / p.norm();
    println!("doubling+Newton vs 20 000 Riccati iterations: relative difference {difference:e}");
    // P spans six orders of magnitude (0.25 … 4e5): a 1e-16 residual pins it to about 1e-8.
    assert!(difference < 1e-7, "{difference:e}");
}

#[test]
fn closed_loop_is_stable() {
    let c = controller();
    let (a, b) = c.augmented();
    let p = &c.riccati().p;
    let s = c.params().r + (b.transpose() * p * b)[0];
    let gain = b.transpose() * p * a / s;
    assert!((gain[0] - c.gain_integral()).abs() < 1e-9 * gain[0].abs());
    let closed = a - b * gain;
    let mut power = Matrix4::<f64>::identity();
    for _ in 0..2_000 {
        power *= closed;
    }
    println!(
        "spectral radius {:.6}; ‖A_c^2000‖ = {:e}",
        c.spectral_radius(),
        power.norm()
    );
    assert!(c.spectral_radius() < 1.0);
    assert!(power.norm() < 1e-6, "the closed loop does not decay");
}

#[test]
fn preview_gains_follow_their_closed_form_and_decay_over_the_horizon() {
    let c = controller();
    let (_, b) = c.augmented();
    let p = c.riccati().p;
    let s = c.params().r + (b.transpose() * p * b)[0];
    let mut power = Matrix4::<f64>::identity();
    let first = p.column(0).into_owned();
    for (j, &gd) in c.gain_preview().iter().enumerate() {
        let expected = -(b.transpose() * power * first)[0] / s;
        assert!(
            (gd - expected).abs() <= 1e-9 * expected.abs().max(1.0),
            "Gd({})",
            j + 1
        );
        power *= c.closed_loop().transpose();
    }
    assert_eq!(c.horizon(), 320);
    let peak = c.gain_preview().iter().fold(0.0f64, |m, g| m.max(g.abs()));
    let last = c.gain_preview()[c.horizon() - 1].abs();
    println!("|Gd(N)| / max |Gd| = {:e}", last / peak);
    assert!(last / peak < 1e-2);
}

#[test]
fn dare_of_a_scalar_system_matches_its_closed_form() {
    // x⁺ = 2x + u embedded in the 4×4 solver (other states decoupled and stable at 0):
    // p = 4p − 4p²/(r + p) + q with q = r = 1 gives p = 2 + √5.
    let mut a = Matrix4::<f64>::zeros();
    a[(0, 0)] = 2.0;
    let b = Vector4::new(1.0, 0.0, 0.0, 0.0);
    let q = Matrix4::from_diagonal(&Vector4::new(1.0, 0.0, 0.0, 0.0));
    let solution = solve_dare(&a, &b, &q, 1.0).unwrap();
    assert!((solution.p[(0, 0)] - (2.0 + 5f64.sqrt())).abs() < 1e-12);
}

#[test]
fn invalid_controller_parameters_are_named() {
    let params = PreviewParams {
        com_height: -0.8,
        ..PreviewParams::default()
    };
    let error = PreviewController::new(&params).unwrap_err();
    assert!(matches!(
        error,
        PatternError::Parameter {
            name: "com_height",
            ..
        }
    ));
    assert!(error.to_string().contains("com_height"), "{error}");
}

/// Newton's iteration stops at the round-off floor instead of waiting for a change below
/// machine precision: every CoM height a humanoid may have (0.5–0.95 m, 0.5 mm apart) gives a
/// preview controller (71 of these 901 heights stalled at a residual near 1e-16 when only
/// a change below 1e-14 ended the iteration).
#[test]
fn every_com_height_of_a_humanoid_solves() {
    use vigil_wholebody::pattern::{PreviewController, PreviewParams};
    let mut failures = Vec::new();
    for i in 0..=900 {
        let com_height = 0.5 + 0.0005 * f64::from(i);
        let params = PreviewParams {
            com_height,
            ..PreviewParams::default()
        };
        if let Err(e) = PreviewController::new(&params) {
            failures.push(format!("{com_height:.4} m: {e}"));
        }
    }
    assert!(
        failures.is_empty(),
        "{} heights fail: {:?}",
        failures.len(),
        &failures[..failures.len().min(5)]
    );
}
