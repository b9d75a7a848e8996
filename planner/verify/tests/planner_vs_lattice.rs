//! The obstacle planner (`vigil_planner::plan`) against the plan checker and the lattice
//! planner on random scenes (`vigil_planner_verify::random_scene`):
//! - soundness (`PLANNER_SCENES`, default 500; the full run uses 2000): every plan with status
//!   Ok passes the plan checker at 1 mm / 0.1° with its reported cost recounted, and its
//!   footprints' soles stay outside the obstacles;
//! - completeness (`LATTICE_SCENES`, default 100; the full run uses 2000): the planner finds a
//!   path whenever the lattice does, and says "no path" only where the lattice finds none;
//!   the confusion table and the planner / lattice cost ratio (median, max) are printed with
//!   `--nocapture`. The lattice plans on the scene's rules tightened by the planner's polygonal
//!   approximation margins (`approximation_margins`): the planner's free space is
//!   conservative by at most those margins, so it is complete for paths that keep them; the
//!   scenes the exact lattice solves only inside the margins are counted apart.
//!
//! `cargo test -p vigil-planner-verify --test planner_vs_lattice -- --nocapture`.

use vigil_planner::footprints::Sole;
use vigil_planner::freespace::{CORNER_SIDES, RANGE_SIDES};
use vigil_planner::plan::{Plan, PlanOptions, Planner, Status};
use vigil_planner::synthesis::Pose;
use vigil_planner_verify::lattice::{GridParams, Lattice};
use vigil_planner_verify::plan_check::{Sampling, World, check_plan};
use vigil_planner_verify::random_scene::{RandomScene, random_scene};

fn count(var: &str, default: u64) -> u64 {
    std::env::var(var)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn pose(p: [f64; 3]) -> Pose {
    Pose::new(p[0], p[1], p[2])
}

/// `world` with its rules tightened by the most the planner's polygons give away: the
/// dilation's corner polygons (circumscribed `CORNER_SIDES`-gons) by `r (1/cos(π/n) − 1)` on
/// the radius, the minimum-range disc (circumscribed) and the maximum-range circle (inscribed,
/// `RANGE_SIDES`-gons) by `r (1/cos(π/n) − 1)` and `r (1 − cos(π/n))`.
fn approximation_margins(world: &World) -> World {
    use std::f64::consts::PI;
    let outer = |r: f64, n: usize| r * (1.0 / (PI / n as f64).cos() - 1.0);
    let inner = |r: f64, n: usize| r * (1.0 - (PI / n as f64).cos());
    let mut strict = world.clone();
    strict.radius += outer(world.radius, CORNER_SIDES);
    let (lo, hi) = world.range;
    let lo = lo.max(world.radius);
    // the shadows' dilation by the camera offset exceeds it like the obstacles' does, and the
    // size rule's disc (radius D/2 − e) is an inscribed polygon
    let size_margin = world.detection.map_or(0.0, |(focal, min_px)| {
        let widest = world.landmarks.iter().map(|l| l.width).fold(0.0, f64::max);
        inner(0.5 * widest * focal / min_px, RANGE_SIDES)
    });
    strict.camera_offset += outer(world.camera_offset, CORNER_SIDES) + size_margin;
    strict.range = (
        lo + outer(lo, RANGE_SIDES),
        if hi.is_finite() {
            hi - inner(hi, RANGE_SIDES)
        } else {
            hi
        },
    );
    strict
}

/// The plan of a random scene's query (panics on bad input: random scenes are well formed).
fn plan(rs: &RandomScene) -> Plan {
    let planner = Planner::new(&rs.scene)
        .unwrap_or_else(|e| panic!("seed {}: Planner::new failed: {e}\n{}", rs.seed, rs.toml));
    let options = PlanOptions::from_scene(&rs.scene);
    planner
        .plan(pose(rs.start), pose(rs.goal), &options)
        .unwrap_or_else(|e| panic!("seed {}: plan failed: {e}\n{}", rs.seed, rs.toml))
}

/// Everything wrong with an Ok plan: checker violations, soles in obstacles, no footprints.
fn soundness_failures(rs: &RandomScene, world: &World, plan: &Plan) -> Vec<String> {
    let seed = rs.seed;
    let mut failures = Vec::new();
    let pieces: Vec<_> = plan
        .pieces
        .iter()
        .map(|p| (p.segment, p.landmark))
        .collect();
    let report = check_plan(
        world,
        rs.start,
        rs.goal,
        &pieces,
        plan.cost,
        &Sampling::default(),
    );
    if !report.is_valid() {
        failures.push(format!("seed {seed}: {:?}", report.violations));
    }
    let sole = Sole::default();
    for (i, f) in plan.footprints.iter().enumerate() {
        for (k, o) in rs.scene.obstacles.iter().enumerate() {
            if sole.overlaps_polygon(f, &o.polygon) {
                failures.push(format!("seed {seed}: footprint {i} overlaps obstacle {k}"));
            }
        }
    }
    if plan.footprints.len() < 2 {
        failures.push(format!("seed {seed}: {} footprints", plan.footprints.len()));
    }
    failures
}

#[test]
fn every_plan_passes_the_plan_checker() {
    let n = count("PLANNER_SCENES", 500);
    let (mut checked, mut no_path, mut failures) = (0, 0, Vec::new());
    for seed in 0..n {
        let rs = random_scene(seed);
        let world = World::from_scene(&rs.scene);
        let plan = plan(&rs);
        match plan.status {
            Status::Ok => {
                checked += 1;
                failures.extend(soundness_failures(&rs, &world, &plan));
            }
            Status::NoPath { .. } => no_path += 1,
        }
    }
    println!(
        "{n} random scenes: {checked} plans checked, {no_path} no path, {} violations",
        failures.len()
    );
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn the_planner_finds_a_path_whenever_the_lattice_does() {
    let n = count("LATTICE_SCENES", 100);
    // confusion[planner found][lattice found]
    let mut confusion = [[0usize; 2]; 2];
    let mut ratios = Vec::new();
    let mut failures = Vec::new();
    let mut within_margins = Vec::new();
    for seed in 0..n {
        let rs = random_scene(seed);
        let world = World::from_scene(&rs.scene);
        let plan = plan(&rs);
        let found = matches!(plan.status, Status::Ok);
        if found {
            failures.extend(soundness_failures(&rs, &world, &plan));
        }
        let strict = approximation_margins(&world);
        let lattice = Lattice::new(&strict, GridParams::default())
            .solve(rs.start, rs.goal)
            .expect("random scenes put start and goal on the lattice");
        if lattice.is_none()
            && !found
            && Lattice::new(&world, GridParams::default())
                .solve(rs.start, rs.goal)
                .expect("random scenes put start and goal on the lattice")
                .is_some()
        {
            within_margins.push(seed);
        }
        match (&plan.status, &lattice) {
            (Status::Ok, Some(path)) if path.cost > 0.0 => {
                ratios.push((plan.cost / path.cost, seed))
            }
            (Status::NoPath { reason }, Some(_)) => failures.push(format!(
                "seed {seed}: the lattice has a path, the planner says: {reason}"
            )),
            _ => {}
        }
        confusion[usize::from(found)][usize::from(lattice.is_some())] += 1;
    }
    ratios.sort_by(|a, b| a.0.total_cmp(&b.0));
    let pct = |q: f64| {
        ratios
            .get(((ratios.len() as f64 - 1.0) * q).round() as usize)
            .map_or(f64::NAN, |r| r.0)
    };
    let (median, p90, p99) = (pct(0.5), pct(0.9), pct(0.99));
    let (max, max_seed) = ratios.last().copied().unwrap_or((f64::NAN, 0));
    println!("{n} random scenes (lattice 0.1 m, 32 headings)");
    println!("| | lattice: path | lattice: none |");
    println!("|---|---|---|");
    println!(
        "| planner: path | {} | {} |",
        confusion[1][1], confusion[1][0]
    );
    println!(
        "| planner: no path | {} | {} |",
        confusion[0][1], confusion[0][0]
    );
    println!(
        "{} scenes the planner misses have lattice paths only inside the approximation \
         margins (seeds {within_margins:?})",
        within_margins.len()
    );
    println!(
        "cost planner / lattice over {} scenes: median {median:.4}, 90th percentile {p90:.4}, \
         99th {p99:.4}, max {max:.4} (seed {max_seed}); {} failures",
        ratios.len(),
        failures.len()
    );
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// Scenes the 2000-scene run found the planner missing, each fixed: a switching region whose
/// grid points all fell between the 24 strided connectors (seed 855: three switches), and a
/// goal 0.28 mm beyond the minimum range that the circumscribed 24-gon of r_min removed
/// (seed 1612; the minimum-range disc is now a 96-gon), and a roadmap split in two by the
/// 5 cm simplification of the Voronoi diagram's input (seed 1984: the build falls back to the
/// 1 cm input for that landmark).
#[test]
fn the_scenes_the_planner_once_missed_are_solved_and_pass_the_checker() {
    for seed in [855, 1612, 1984] {
        let rs = random_scene(seed);
        let world = World::from_scene(&rs.scene);
        let plan = plan(&rs);
        assert!(
            matches!(plan.status, Status::Ok),
            "seed {seed}: {:?}",
            plan.status
        );
        let failures = soundness_failures(&rs, &world, &plan);
        assert!(failures.is_empty(), "{failures:?}");
    }
}

/// A short query across a gaze switch (seed 1125: 0.42 m of lattice path from a pose only
/// landmark 0 guides to one only landmark 1 guides) was answered through a 2.5 m roadmap
/// detour, as shortcuts could not cross a switch. The switch-moving shortcut
/// (`plan::refine`) brings it within the lattice's cost; the plan still passes the checker.
#[test]
fn a_short_query_across_a_switch_takes_no_detour() {
    let rs = random_scene(1125);
    let world = World::from_scene(&rs.scene);
    let plan = plan(&rs);
    assert!(matches!(plan.status, Status::Ok), "{:?}", plan.status);
    assert!(plan.stats.switches >= 1);
    let failures = soundness_failures(&rs, &world, &plan);
    assert!(failures.is_empty(), "{failures:?}");
    let lattice = Lattice::new(&world, GridParams::default())
        .solve(rs.start, rs.goal)
        .expect("random scenes put start and goal on the lattice")
        .expect("the lattice solves seed 1125");
    assert!(
        plan.cost <= 1.05 * lattice.cost,
        "planner {} m against the lattice's {} m",
        plan.cost,
        lattice.cost
    );
}
