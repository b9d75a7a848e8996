//! Plans the query of each obstacle scene under `datasets/scenes/` and prints cost, length,
//! backward fraction, switches, roadmap sizes and times. With `--fov-deg H` the robot's half-angle
//! is replaced by H.
//!
//! ```sh
//! cargo run --release -p vigil-planner --example plan_scenes
//! cargo run --release -p vigil-planner --example plan_scenes -- --fov-deg 45
//! ```

use std::time::Instant;

use vigil_planner::plan::{PlanOptions, Planner, Status};
use vigil_planner::scene::Scene;
use vigil_planner::synthesis::Pose;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let fov = args.iter().position(|a| a == "--fov-deg").map(|i| {
        args[i + 1]
            .parse::<f64>()
            .expect("--fov-deg takes a number")
    });
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../datasets/scenes");
    for name in [
        "obstacles.toml",
        "two_landmarks.toml",
        "four_landmarks.toml",
        "paper_fig7_free.toml",
        "paper_fig7_obstacles.toml",
        "paper_fig7_hard.toml",
        "paper_fig6_three_landmarks.toml",
    ] {
        let mut scene = Scene::from_file(root.join(name)).unwrap_or_else(|e| panic!("{e}"));
        if let Some(h) = fov {
            scene.robot.fov = (-h.to_radians(), h.to_radians());
        }
        let t = Instant::now();
        let planner = Planner::new(&scene).unwrap_or_else(|e| panic!("{name}: {e}"));
        let build_ms = t.elapsed().as_secs_f64() * 1e3;
        let (start, goal) = planner.scene_query().expect("shipped scenes have a query");
        let options = PlanOptions::from_scene(&scene);
        let report = |label: &str, start: Pose| {
            let t = Instant::now();
            let plan = planner
                .plan(start, goal, &options)
                .unwrap_or_else(|e| panic!("{e}"));
            let query_ms = t.elapsed().as_secs_f64() * 1e3;
            let maps: Vec<String> = plan
                .stats
                .roadmaps
                .iter()
                .map(|r| format!("{} {}n/{}e/{}c", r.landmark, r.nodes, r.edges, r.connectors))
                .collect();
            match &plan.status {
                Status::Ok => println!(
                    "{name} {label}: cost {:.3} m, length {:.3} m, backward {:.1} %, switches {}, segments {}, subdivisions {} (depth {} ≤ bound {}), shortcuts {}/{}, build {build_ms:.1} ms (free space {:.1}, roadmaps {:.1}, connectors {:.1}), query {query_ms:.2} ms [{}]",
                    plan.cost,
                    plan.length,
                    100.0 * plan.backward_fraction,
                    plan.stats.switches,
                    plan.pieces.len(),
                    plan.stats.subdivisions,
                    plan.stats.depth_reached,
                    plan.stats.depth_bound,
                    plan.stats.shortcuts_accepted,
                    plan.stats.shortcuts_tried,
                    plan.stats.free_space_ms,
                    plan.stats.roadmap_ms,
                    plan.stats.connector_ms,
                    maps.join(", ")
                ),
                Status::NoPath { reason } => println!(
                    "{name} {label}: no path ({reason}); build {build_ms:.1} ms, query {query_ms:.2} ms"
                ),
            }
        };
        report("query", start);
    }
}
