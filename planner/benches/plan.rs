//! Benchmark of the obstacle planner on the paper's scenarios (`docs/results.md`): per scene the
//! roadmap build (`Planner::new`) and one query with the roadmaps prebuilt (`Planner::plan`), and
//! the exhaustive lattice planner of `vigil-planner-verify` (0.1 m, 32 headings) as the baseline
//! on the same queries. Lattice poses are on a 0.1 m grid with 32 headings, so each scene's
//! `[query]` is snapped to the nearest lattice heading that keeps a landmark in view (the
//! positions of these scenes already lie on the grid) and both planners answer the snapped query.
//!
//! A third group, `voronoi`, times the roadmaps' segment Voronoi diagram on each scene's first
//! free space: Boost.Polygon, which the planner uses, against `boostvoronoi`, its Rust port.
//!
//! After criterion's report (build and query groups; the lattice is too slow for repeated
//! sampling), it prints a table: median build and query times of repeated runs, one timed lattice
//! solve per scene, the ratios lattice / query and lattice / (build + query), and the two
//! costs. Numbers and the command are in `bench/README.md` ("Planner").
//!
//! ```sh
//! cargo bench -p vigil-planner --bench plan
//! ```

use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

use criterion::{BenchmarkId, Criterion};
use vigil_planner::plan::{PlanOptions, Planner, Status};
use vigil_planner::scene::Scene;
use vigil_planner::synthesis::{Pose, wrap};
use vigil_planner_verify::lattice::{GridParams, Lattice};
use vigil_planner_verify::plan_check::World;

/// The paper's scenarios: label, scene file under `datasets/scenes/`.
const SCENES: [(&str, &str); 10] = [
    ("fig7-free", "paper_fig7_free.toml"),
    ("fig7-obstacles", "paper_fig7_obstacles.toml"),
    ("fig7-hard", "paper_fig7_hard.toml"),
    ("fig6-three", "paper_fig6_three_landmarks.toml"),
    ("fig9-two", "two_landmarks.toml"),
    ("fig9-columns", "fig9_columns.toml"),
    ("fig10-four", "four_landmarks.toml"),
    ("fig10-wide", "fig10_wide_fov.toml"),
    ("fig11-wall", "paper_fig11_closet_wall.toml"),
    ("fig12-screen", "paper_fig12_closet_screen.toml"),
];

struct Case {
    label: &'static str,
    scene: Scene,
    planner: Planner,
    options: PlanOptions,
    start: Pose,
    goal: Pose,
}

/// The lattice headings, nearest to `theta` first.
fn lattice_headings(theta: f64) -> Vec<f64> {
    let mut hs: Vec<f64> = GridParams::default()
        .directions()
        .into_iter()
        .map(GridParams::heading)
        .collect();
    hs.sort_by(|a, b| wrap(a - theta).abs().total_cmp(&wrap(b - theta).abs()));
    hs
}

fn cases() -> Vec<Case> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../datasets/scenes");
    SCENES
        .iter()
        .map(|&(label, file)| {
            let scene = Scene::from_file(root.join(file)).unwrap_or_else(|e| panic!("{e}"));
            let planner = Planner::new(&scene).unwrap_or_else(|e| panic!("{file}: {e}"));
            let options = PlanOptions::from_scene(&scene);
            let (s, g) = planner
                .scene_query()
                .expect("the paper's scenes have a query");
            // The nearest lattice headings for which the query is well formed and solved.
            let snapped = lattice_headings(s.theta)
                .into_iter()
                .take(4)
                .flat_map(|ts| {
                    lattice_headings(g.theta)
                        .into_iter()
                        .take(4)
                        .map(move |tg| (Pose::new(s.x, s.y, ts), Pose::new(g.x, g.y, tg)))
                })
                .find(|&(a, b)| {
                    matches!(planner.plan(a, b, &options), Ok(p) if matches!(p.status, Status::Ok))
                })
                .unwrap_or_else(|| panic!("{file}: no lattice heading near the query is solved"));
            Case {
                label,
                scene,
                planner,
                options,
                start: snapped.0,
                goal: snapped.1,
            }
        })
        .collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn time_ms(reps: usize, mut f: impl FnMut()) -> f64 {
    median(
        (0..reps)
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed().as_secs_f64() * 1e3
            })
            .collect(),
    )
}

fn main() {
    let cases = cases();
    let mut c = Criterion::default().configure_from_args();
    {
        let mut group = c.benchmark_group("plan_build");
        group.sample_size(10);
        group.warm_up_time(Duration::from_millis(500));
        group.measurement_time(Duration::from_secs(3));
        for case in &cases {
            group.bench_function(BenchmarkId::from_parameter(case.label), |b| {
                b.iter(|| Planner::new(black_box(&case.scene)).unwrap())
            });
        }
        group.finish();
    }
    {
        let mut group = c.benchmark_group("plan_query");
        group.sample_size(20);
        group.warm_up_time(Duration::from_millis(500));
        group.measurement_time(Duration::from_secs(2));
        for case in &cases {
            group.bench_function(BenchmarkId::from_parameter(case.label), |b| {
                b.iter(|| {
                    case.planner
                        .plan(black_box(case.start), black_box(case.goal), &case.options)
                        .unwrap()
                })
            });
        }
        group.finish();
    }
    {
        // The roadmaps' segment Voronoi diagram on each scene's first free space, its input
        // simplified as the build simplifies it: Boost.Polygon (what the planner uses) against
        // boostvoronoi, the Rust port of the same algorithm, on the same snapped segments.
        use boostvoronoi::prelude::{Builder, Diagram};
        use vigil_planner::roadmap::voronoi::{
            INPUT_TOLERANCE, diagram_edges, simplified_boundary, snapped,
        };
        let mut group = c.benchmark_group("voronoi");
        group.sample_size(20);
        group.warm_up_time(Duration::from_millis(300));
        group.measurement_time(Duration::from_secs(1));
        for case in &cases {
            let region = &case.planner.free_spaces()[0].region;
            let input = snapped(&simplified_boundary(region, INPUT_TOLERANCE));
            group.bench_function(BenchmarkId::new("boost_polygon", case.label), |b| {
                b.iter(|| diagram_edges(black_box(&input)).unwrap())
            });
            group.bench_function(BenchmarkId::new("boostvoronoi", case.label), |b| {
                b.iter(|| {
                    let d: Diagram = Builder::<i32>::default()
                        .with_segments(black_box(&input).iter())
                        .and_then(|b| b.build())
                        .unwrap();
                    d.edges().len()
                })
            });
        }
        group.finish();
    }
    c.final_summary();

    println!();
    println!(
        "| scene (snapped query) | build ms | query ms | build + query ms | lattice ms | lattice / query | lattice / (build + query) | cost planner | cost lattice | planner / lattice |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for case in &cases {
        let build = time_ms(11, || {
            black_box(Planner::new(&case.scene).unwrap());
        });
        let query = time_ms(51, || {
            black_box(
                case.planner
                    .plan(case.start, case.goal, &case.options)
                    .unwrap(),
            );
        });
        let plan = case
            .planner
            .plan(case.start, case.goal, &case.options)
            .unwrap();
        let world = World::from_scene(&case.scene);
        let lattice = Lattice::new(&world, GridParams::default());
        let to3 = |p: Pose| [p.x, p.y, p.theta];
        let t = Instant::now();
        let path = lattice
            .solve(to3(case.start), to3(case.goal))
            .expect("the snapped query is on the lattice");
        let lattice_ms = t.elapsed().as_secs_f64() * 1e3;
        let lattice_cost = path.as_ref().map_or(f64::NAN, |p| p.cost);
        println!(
            "| {} ({:.1},{:.1},{:.1}° → {:.1},{:.1},{:.1}°) | {build:.2} | {query:.3} | {:.2} | {lattice_ms:.0} | {:.0}× | {:.0}× | {:.3} | {} | {} |",
            case.label,
            case.start.x,
            case.start.y,
            case.start.theta.to_degrees(),
            case.goal.x,
            case.goal.y,
            case.goal.theta.to_degrees(),
            build + query,
            lattice_ms / query,
            lattice_ms / (build + query),
            plan.cost,
            path.as_ref()
                .map_or("no path".to_string(), |p| format!("{:.3}", p.cost)),
            path.as_ref().map_or("–".to_string(), |_| format!(
                "{:.3}",
                plan.cost / lattice_cost
            )),
        );
    }
}
