//! Benchmark of the oracle (`vigil_planner_verify::oracle`) against the synthesis it checks, in the
//! same run: for each (Φ, Q), one lattice build + Dijkstra, the lattice's per-goal read-out
//! (`LatticeCosts::cost_to`), the direct optimiser per goal, and `synthesis::shortest` per
//! goal as the baseline. After criterion's report, prints medians of repeated timings and the
//! ratios to the synthesis. Numbers and the command are in `bench/README.md` ("Oracle").

use criterion::{BenchmarkId, Criterion};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;
use std::hint::black_box;
use std::time::{Duration, Instant};
use vigil_planner::synthesis::{Fov, Pose, Query, shortest};
use vigil_planner_verify::oracle::{Lattice, LatticeParams, direct_cost};

const GOALS: usize = 60;

/// Unit-frame goals: r log-uniform in [0.15, 3], uniform polar angle.
fn goals() -> Vec<[f64; 2]> {
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    (0..GOALS)
        .map(|_| {
            let r = rng.random_range(0.15f64.ln()..3.0f64.ln()).exp();
            let beta = rng.random_range(-PI..PI);
            [r * beta.cos(), r * beta.sin()]
        })
        .collect()
}

fn queries(goals: &[[f64; 2]], fov: Fov, q: f64) -> Vec<Query> {
    goals
        .iter()
        .map(|g| {
            let goal = Pose::new(g[0], g[1], (-g[1]).atan2(-g[0]));
            Query::new(Pose::new(1.0, 0.0, PI), goal, [0.0, 0.0], fov, q)
        })
        .collect()
}

fn settings() -> Vec<(&'static str, Fov, f64)> {
    vec![
        ("phi30_q1", Fov::symmetric(30f64.to_radians()), 1.0),
        ("phi45_q2.3", Fov::symmetric(45f64.to_radians()), 2.3),
        ("phi60_q5", Fov::symmetric(60f64.to_radians()), 5.0),
        (
            "asym-20+35_q2.3",
            Fov::new((-20f64).to_radians(), 35f64.to_radians()).unwrap(),
            2.3,
        ),
    ]
}

fn bench(c: &mut Criterion) {
    let goals = goals();
    let params = LatticeParams::default();
    let mut group = c.benchmark_group("oracle");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(8));
    for (name, fov, q) in settings() {
        let qs = queries(&goals, fov, q);
        group.bench_function(BenchmarkId::new("synthesis_60_goals", name), |b| {
            b.iter(|| {
                qs.iter()
                    .map(|x| shortest(black_box(x)).unwrap().cost())
                    .sum::<f64>()
            })
        });
        group.bench_function(BenchmarkId::new("lattice_build_solve", name), |b| {
            b.iter(|| {
                let lattice = Lattice::new(fov.min, fov.max, q, black_box(&params));
                lattice.solve().cost_to(goals[0])
            })
        });
        let lattice = Lattice::new(fov.min, fov.max, q, &params);
        let costs = lattice.solve();
        group.bench_function(BenchmarkId::new("lattice_cost_to_60_goals", name), |b| {
            b.iter(|| {
                goals
                    .iter()
                    .map(|g| costs.cost_to(black_box(*g)))
                    .sum::<f64>()
            })
        });
        group.bench_function(BenchmarkId::new("direct_60_goals", name), |b| {
            b.iter(|| {
                goals
                    .iter()
                    .map(|g| direct_cost(fov.min, fov.max, q, black_box(*g)))
                    .sum::<f64>()
            })
        });
    }
    group.finish();
}

/// Median wall time of `runs` calls of `f`.
fn median_time(runs: usize, mut f: impl FnMut() -> f64) -> Duration {
    let mut times: Vec<Duration> = (0..runs)
        .map(|_| {
            let t = Instant::now();
            black_box(f());
            t.elapsed()
        })
        .collect();
    times.sort();
    times[runs / 2]
}

/// The summary table: per (Φ, Q), lattice size, build + solve, read-out and direct per goal,
/// synthesis per goal, and the ratios to the synthesis.
fn summary() {
    let goals = goals();
    let params = LatticeParams::default();
    println!(
        "| setting | nodes | edges | build+solve | cost_to / goal | direct / goal | synthesis / goal | (build+solve)/60 ÷ synthesis | direct ÷ synthesis |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for (name, fov, q) in settings() {
        let qs = queries(&goals, fov, q);
        let synthesis = median_time(21, || qs.iter().map(|x| shortest(x).unwrap().cost()).sum())
            .as_secs_f64()
            / GOALS as f64;
        let lattice = Lattice::new(fov.min, fov.max, q, &params);
        let solve = median_time(3, || {
            Lattice::new(fov.min, fov.max, q, &params)
                .solve()
                .cost_to(goals[0])
        })
        .as_secs_f64();
        let costs = lattice.solve();
        let read = median_time(5, || goals.iter().map(|g| costs.cost_to(*g)).sum()).as_secs_f64()
            / GOALS as f64;
        let direct = median_time(5, || {
            goals
                .iter()
                .map(|g| direct_cost(fov.min, fov.max, q, *g))
                .sum()
        })
        .as_secs_f64()
            / GOALS as f64;
        println!(
            "| {name} | {} | {} | {:.3} s | {:.2} ms | {:.2} ms | {:.2} µs | {:.0} | {:.0} |",
            lattice.nodes(),
            lattice.edges(),
            solve,
            read * 1e3,
            direct * 1e3,
            synthesis * 1e6,
            solve / GOALS as f64 / synthesis,
            direct / synthesis,
        );
    }
}

fn main() {
    let mut criterion = Criterion::default().configure_from_args();
    bench(&mut criterion);
    criterion.final_summary();
    summary();
}
