//! Benchmark of one synthesis query (`vigil_planner::synthesis::shortest`) over random
//! goals, against the lattice oracle's time for the same queries (one Dijkstra each,
//! default `LatticeParams`) as the baseline of the same run. Numbers and the command are
//! in `bench/README.md` (section "Synthesis").

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;
use std::hint::black_box;
use std::time::Instant;
use vigil_planner::synthesis::{Fov, Pose, Query, shortest};
use vigil_planner_verify::oracle::{LatticeParams, lattice_costs};

/// Random unit-frame queries: start (1, 0) facing the landmark, goal at r ∈ [0.25, 4]
/// (log-uniform), uniform polar angle, heading facing the landmark.
fn queries(fov: Fov, q: f64, n: usize) -> Vec<Query> {
    let mut rng = ChaCha8Rng::seed_from_u64(2012);
    (0..n)
        .map(|_| {
            let r = rng.random_range(-4f64.ln()..4f64.ln()).exp();
            let beta = rng.random_range(-PI..PI);
            let goal = Pose::new(r * beta.cos(), r * beta.sin(), beta + PI);
            Query::new(Pose::new(1.0, 0.0, PI), goal, [0.0, 0.0], fov, q)
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let settings = [
        ("phi30_q1", Fov::symmetric(30f64.to_radians()), 1.0),
        ("phi45_q2.3", Fov::symmetric(45f64.to_radians()), 2.3),
        ("phi60_q5", Fov::symmetric(60f64.to_radians()), 5.0),
        (
            "asym-20+35_q2.3",
            Fov::new((-20f64).to_radians(), 35f64.to_radians()).unwrap(),
            2.3,
        ),
    ];
    let mut group = c.benchmark_group("synthesis");
    for (name, fov, q) in settings {
        let qs = queries(fov, q, 1024);
        let mut i = 0;
        group.bench_function(BenchmarkId::new("shortest", name), |b| {
            b.iter(|| {
                i = (i + 1) % qs.len();
                shortest(black_box(&qs[i])).unwrap().cost()
            })
        });
    }
    group.finish();

    let mut group = c.benchmark_group("lattice_oracle");
    group.sample_size(10);
    let (name, fov, q) = settings[0];
    let qs = queries(fov, q, 16);
    let mut i = 0;
    group.bench_function(BenchmarkId::new("lattice_costs", name), |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            let goal = [qs[i].goal.x, qs[i].goal.y];
            lattice_costs(
                fov.min,
                fov.max,
                q,
                black_box(&[goal]),
                &LatticeParams::default(),
            )[0]
        })
    });
    group.finish();
}

/// Median of `runs` timings of `f`, seconds.
fn median_seconds(runs: usize, mut f: impl FnMut()) -> f64 {
    let mut times: Vec<f64> = (0..runs)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[runs / 2]
}

/// The ratio table of the same run: per-query medians of the synthesis (batches of 1024
/// queries) and of the lattice oracle (one Dijkstra per query) for the same 16 queries.
fn ratio(_: &mut Criterion) {
    let fov = Fov::symmetric(30f64.to_radians());
    let qs = queries(fov, 1.0, 16);
    let synthesis = median_seconds(31, || {
        for _ in 0..64 {
            for q in &qs {
                black_box(shortest(black_box(q)).unwrap().cost());
            }
        }
    }) / (64.0 * qs.len() as f64);
    let mut i = 0;
    let lattice = median_seconds(5, || {
        i = (i + 1) % qs.len();
        let goal = [qs[i].goal.x, qs[i].goal.y];
        black_box(lattice_costs(
            fov.min,
            fov.max,
            1.0,
            &[goal],
            &LatticeParams::default(),
        ));
    });
    println!(
        "\nsynthesis vs lattice oracle (Φ = 30°, Q = 1, same queries): synthesis {:.3} µs, lattice {:.1} ms, ratio {:.3e}",
        synthesis * 1e6,
        lattice * 1e3,
        lattice / synthesis
    );
}

criterion_group!(benches, bench, ratio);
criterion_main!(benches);
