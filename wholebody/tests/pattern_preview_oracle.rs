//! Independent checks of the preview controller: the cart-table model integrated forward with
//! the generated jerks, and a brute-force finite-horizon LQ solve of the same cost.

mod pattern_common;

use faer::Mat;
use faer::prelude::*;
use pattern_common::{WIDTH, generator};
use vigil_wholebody::pattern::{
    Foot, PatternGenerator, PatternParams, PreviewParams, Timing, walk_footsteps,
};

#[test]
fn integrating_the_jerks_reproduces_the_com_states_and_the_zmp() {
    let pattern = generator()
        .generate(&pattern_common::turning_walk())
        .unwrap();
    let (t, z, g) = (pattern.sample_period, 0.80, 9.81);
    let mut worst: f64 = 0.0;
    for axis in 0..2 {
        let (mut c, mut v, mut a) = (pattern.com[0][axis], 0.0, 0.0);
        for k in 0..pattern.len() {
            let state = [
                pattern.com[k][axis],
                pattern.com_velocity[k][axis],
                pattern.com_acceleration[k][axis],
            ];
            let zmp = c - z / g * a;
            worst = worst
                .max((state[0] - c).abs())
                .max((state[1] - v).abs())
                .max((state[2] - a).abs())
                .max((pattern.zmp[k][axis] - zmp).abs());
            let j = pattern.com_jerk[k][axis];
            c += v * t + a * t * t / 2.0 + j * t * t * t / 6.0;
            v += a * t + j * t * t / 2.0;
            a += j * t;
        }
    }
    println!("forward integration vs generator: max difference {worst:e}");
    assert!(worst < 1e-9, "{worst:e}");
}

/// The optimal CoM positions of one axis for min Σ Q (p_k − r_k)² + R Σ Δu_k² over the whole
/// reference (full knowledge of the future), from rest at `r[0]`, solved as one least-squares
/// problem by QR.
fn brute_force_com(reference: &[f64], params: &PatternParams) -> Vec<f64> {
    let (t, zc, g) = (
        params.preview.sample_period,
        params.preview.com_height,
        params.preview.gravity,
    );
    let n = reference.len();
    // ZMP and CoM responses to a unit step of jerk starting at sample 0.
    let (mut zmp_step, mut com_step) = (vec![0.0; n], vec![0.0; n]);
    let (mut c, mut v, mut a) = (0.0, 0.0, 0.0);
    for k in 0..n {
        zmp_step[k] = c - zc / g * a;
        com_step[k] = c;
        c += v * t + a * t * t / 2.0 + t * t * t / 6.0;
        v += a * t + t * t / 2.0;
        a += t;
    }
    let (sq, sr) = (params.preview.q.sqrt(), params.preview.r.sqrt());
    let mut lhs = Mat::<f64>::zeros(2 * n, n);
    let mut rhs = Mat::<f64>::zeros(2 * n, 1);
    for k in 0..n {
        for i in 0..k {
            lhs[(k, i)] = sq * zmp_step[k - i];
        }
        rhs[(k, 0)] = sq * (reference[k] - reference[0]);
        lhs[(n + k, k)] = sr;
    }
    let increments = lhs.qr().solve_lstsq(&rhs);
    (0..n)
        .map(|k| {
            reference[0]
                + (0..k)
                    .map(|i| com_step[k - i] * increments[(i, 0)])
                    .sum::<f64>()
        })
        .collect()
}

/// Largest CoM difference (m) between the preview controller with `preview_time` seconds of
/// preview and the full-knowledge optimum, on a short turning walk from rest to rest.
fn difference_from_the_optimum(preview_time: f64) -> f64 {
    let defaults = PatternParams::default();
    let params = PatternParams {
        timing: Timing {
            initial_double_support: 1.8,
            final_double_support: 0.8,
            ..Timing::default()
        },
        preview: PreviewParams {
            preview_time,
            ..defaults.preview
        },
        ..defaults
    };
    let generator = PatternGenerator::new(params).unwrap();
    let steps = walk_footsteps(
        [0.3, -0.2, 0.5],
        WIDTH,
        Foot::Right,
        &[[0.2, 0.1], [0.0, 0.0]],
    );
    let pattern = generator.generate(&steps).unwrap();
    // Extend the reference by 2 s of standing still, so that the finite horizon ends at rest.
    let tail = 400;
    let mut worst: f64 = 0.0;
    for axis in 0..2 {
        let mut reference: Vec<f64> = pattern.zmp_reference.iter().map(|r| r[axis]).collect();
        reference.extend(std::iter::repeat_n(reference[reference.len() - 1], tail));
        let optimum = brute_force_com(&reference, &params);
        for (k, com) in pattern.com.iter().enumerate() {
            worst = worst.max((com[axis] - optimum[k]).abs());
        }
    }
    println!(
        "preview {preview_time} s vs brute-force LQ over {} samples: max CoM difference {worst:.3e} m",
        pattern.len() + tail
    );
    worst
}

#[test]
fn preview_control_with_a_long_preview_is_the_full_knowledge_lq_optimum() {
    let worst = difference_from_the_optimum(4.0);
    assert!(worst < 1e-6, "{worst:e} m");
}

#[test]
fn the_default_preview_stays_within_a_millimetre_of_the_full_knowledge_optimum() {
    let worst = difference_from_the_optimum(1.6);
    assert!(worst < 1e-3, "{worst:e} m");
}
