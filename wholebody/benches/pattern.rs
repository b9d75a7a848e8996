//! Pattern generation for a 20-step walk (goal ≤ 2 ms), and the preview-control loop against
//! two baselines in the same run: the same algorithm with dynamically sized nalgebra matrices,
//! and a naïve loop that rebuilds the preview gains Gd(j) = −(r + B̃ᵀPB̃)⁻¹B̃ᵀ(A_cᵀ)ʲ⁻¹P e₁ at
//! every sample instead of precomputing them.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{DMatrix, DVector, Vector3};
use vigil_wholebody::pattern::{
    AxisTrajectory, Foot, Footstep, PatternGenerator, PatternParams, PreviewController,
    walk_footsteps, zmp_reference,
};

fn twenty_steps() -> Vec<Footstep> {
    let mut strides = vec![[0.2, 0.05]; 19];
    strides.push([0.0, 0.0]);
    walk_footsteps([0.0, 0.0, 0.0], 0.19, Foot::Left, &strides)
}

/// The reference ZMP (x, y) with its preview tail, and the number of samples.
fn references(generator: &PatternGenerator, steps: &[Footstep]) -> (Vec<f64>, Vec<f64>, usize) {
    let params = generator.params();
    let period = params.preview.sample_period;
    let phases = params.timing.schedule(steps.len(), period).unwrap();
    let (mut x, mut y) = (Vec::new(), Vec::new());
    zmp_reference(
        steps,
        &phases,
        params.zmp_transfer,
        params.timing.step_samples(period),
        generator.controller().horizon(),
        &mut x,
        &mut y,
    );
    let samples = phases.last().unwrap().end();
    (x, y, samples)
}

/// Baseline 1: the same control law written with heap-allocated nalgebra matrices.
fn track_dynamic(c: &PreviewController, reference: &[f64], samples: usize) -> Vec<f64> {
    let model = c.model();
    let a = DMatrix::from_column_slice(3, 3, model.a.as_slice());
    let b = DVector::from_column_slice(model.b.as_slice());
    let cz = DMatrix::from_row_slice(1, 3, model.c.as_slice());
    let gx = DMatrix::from_row_slice(1, 3, c.gain_state().as_slice());
    let gd = DVector::from_column_slice(c.gain_preview());
    let r = DVector::from_column_slice(reference);
    let n = c.horizon();
    let offset = gx[0] * reference[0] + gd.dot(&r.rows(0, n));
    let mut x = DVector::from_column_slice(&[reference[0], 0.0, 0.0]);
    let (mut error_sum, mut com) = (0.0, Vec::with_capacity(samples));
    for (k, target) in reference[..samples].iter().enumerate() {
        error_sum += (&cz * &x)[0] - target;
        let preview = gd.dot(&r.rows(k + 1, n));
        let u = -c.gain_integral() * error_sum - (&gx * &x)[0] - preview + offset;
        com.push(x[0]);
        x = &a * &x + &b * u;
    }
    com
}

/// Baseline 2: no precomputed preview gains; Gd(j) is rebuilt from P and A_c at every sample.
fn track_naive(c: &PreviewController, reference: &[f64], samples: usize) -> Vec<f64> {
    let (_, bt) = c.augmented();
    let p = c.riccati().p;
    let s = c.params().r + (bt.transpose() * p * bt)[0];
    let act = c.closed_loop().transpose();
    let model = c.model();
    let n = c.horizon();
    let preview_sum = |k: usize| {
        let mut v = p.column(0).into_owned();
        let mut sum = 0.0;
        for j in 1..=n {
            sum -= (bt.transpose() * v)[0] / s * reference[k + j];
            v = act * v;
        }
        sum
    };
    let gx = c.gain_state();
    let offset = gx[0] * reference[0] + preview_sum_shifted(c, reference);
    let mut x = Vector3::new(reference[0], 0.0, 0.0);
    let (mut error_sum, mut com) = (0.0, Vec::with_capacity(samples));
    for (k, target) in reference[..samples].iter().enumerate() {
        error_sum += model.zmp(&x) - target;
        let u = -c.gain_integral() * error_sum - (gx * x)[0] - preview_sum(k) + offset;
        com.push(x[0]);
        x = model.step(&x, u);
    }
    com
}

/// Σⱼ Gd(j) p_ref(j − 1), the from-rest constant of the summed control law.
fn preview_sum_shifted(c: &PreviewController, reference: &[f64]) -> f64 {
    c.gain_preview()
        .iter()
        .zip(reference)
        .map(|(g, r)| g * r)
        .sum()
}

fn bench(criterion: &mut Criterion) {
    let generator = PatternGenerator::new(PatternParams::default()).unwrap();
    let steps = twenty_steps();
    let (ref_x, ref_y, samples) = references(&generator, &steps);
    let controller = generator.controller();

    // The baselines compute the same trajectory.
    let pattern = generator.generate(&steps).unwrap();
    for (axis, reference) in [(0, &ref_x), (1, &ref_y)] {
        for (name, com) in [
            ("dynamic", track_dynamic(controller, reference, samples)),
            ("naive", track_naive(controller, reference, samples)),
        ] {
            let worst = com
                .iter()
                .zip(&pattern.com)
                .map(|(a, b)| (a - b[axis]).abs())
                .fold(0.0, f64::max);
            assert!(
                worst < 1e-9,
                "{name} baseline differs by {worst} m on axis {axis}"
            );
        }
    }
    println!(
        "20-step walk: {samples} samples of {} s, preview N = {}",
        generator.params().preview.sample_period,
        controller.horizon()
    );

    criterion.bench_function("pattern/generate 20-step walk", |b| {
        b.iter(|| generator.generate(black_box(&steps)).unwrap())
    });
    criterion.bench_function("pattern/controller setup (DARE + gains)", |b| {
        b.iter(|| PreviewController::new(black_box(&PatternParams::default().preview)).unwrap())
    });

    let mut group = criterion.benchmark_group("pattern/preview loop x+y");
    let mut out = AxisTrajectory::default();
    group.bench_function("precomputed gains, fixed-size", |b| {
        b.iter(|| {
            controller.track(black_box(&ref_x), samples, &mut out);
            controller.track(black_box(&ref_y), samples, &mut out);
        })
    });
    group.bench_function("baseline: dynamic nalgebra", |b| {
        b.iter(|| {
            (
                track_dynamic(controller, black_box(&ref_x), samples),
                track_dynamic(controller, black_box(&ref_y), samples),
            )
        })
    });
    group.sample_size(10);
    group.bench_function("baseline: gains rebuilt every sample", |b| {
        b.iter(|| {
            (
                track_naive(controller, black_box(&ref_x), samples),
                track_naive(controller, black_box(&ref_y), samples),
            )
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
