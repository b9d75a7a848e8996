//! The random scenes and the lattice planner: deterministic scenes that the scene rules
//! accept, lattice paths that the plan checker accepts at 1 mm, lattice costs never below the
//! free-space optimum of the synthesis, and "no path" where a wall cuts the scene in two.
//!
//! `LATTICE_SCENES=N` sets the number of random scenes (default 12); run with `--nocapture`
//! for the counts.

use std::f64::consts::PI;

use vigil_planner::scene::Scene;
use vigil_planner::synthesis::{Fov, Pose, Query, shortest};
use vigil_planner_verify::lattice::{GridParams, Lattice};
use vigil_planner_verify::plan_check::{Sampling, World, check_plan};
use vigil_planner_verify::random_scene::random_scene;

fn scene_count() -> u64 {
    std::env::var("LATTICE_SCENES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(12)
}

#[test]
fn random_scenes_are_deterministic_and_valid() {
    for seed in 0..20 {
        let a = random_scene(seed);
        let b = random_scene(seed);
        assert_eq!(a.toml, b.toml, "seed {seed}");
        let again = Scene::from_toml_str(&a.toml, "again.toml").expect("the scene rules accept it");
        assert_eq!(again.landmarks.len(), a.scene.landmarks.len());
        assert!((1..=4).contains(&a.scene.landmarks.len()));
        let world = World::from_scene(&a.scene);
        let lattice = Lattice::new(&world, GridParams::default());
        assert!(lattice.node(a.start).is_some() && lattice.node(a.goal).is_some());
    }
    assert_ne!(random_scene(1).toml, random_scene(2).toml);
}

#[test]
fn lattice_paths_pass_the_plan_checker_at_1_mm() {
    let (mut found, mut none) = (0, 0);
    for seed in 0..scene_count() {
        let rs = random_scene(seed);
        let world = World::from_scene(&rs.scene);
        let lattice = Lattice::new(&world, GridParams::default());
        match lattice.solve(rs.start, rs.goal).unwrap() {
            Some(path) => {
                found += 1;
                let report = check_plan(
                    &world,
                    rs.start,
                    rs.goal,
                    &path.pieces,
                    path.cost,
                    &Sampling::default(),
                );
                assert!(
                    report.is_valid(),
                    "seed {seed}: {:?}\n{}",
                    report.violations,
                    rs.toml
                );
                assert!((report.cost - path.cost).abs() <= 1e-9 * path.cost.max(1.0));
            }
            None => none += 1,
        }
    }
    println!(
        "lattice on {} random scenes: {found} paths (all pass the checker), {none} without",
        found + none
    );
    assert!(found > 0, "no random scene had a lattice path");
}

/// A free scene (bounds far away), one landmark at the origin.
fn free_world(fov_deg: f64, q: f64) -> World {
    let text = format!(
        "[bounds]\nmin = [-3.0, -3.0]\nmax = [3.0, 3.0]\n[robot]\nradius = 0.25\nfov_deg = {fov_deg}\nstep_length = 0.2\nstep_width = 0.19\n[planner]\nq_backward = {q}\n[[landmark]]\nname = \"l\"\nposition = [0.0, 0.0, 1.0]\nkind = \"apriltag\"\nfamily = \"tag36h11\"\nid = 0\nsize = 0.2\n"
    );
    World::from_scene(&Scene::from_toml_str(&text, "free.toml").unwrap())
}

#[test]
fn lattice_costs_are_never_below_the_free_space_optimum() {
    for (fov_deg, q) in [(45.0, 1.0), (35.0, 2.0)] {
        let world = free_world(fov_deg, q);
        let lattice = Lattice::new(&world, GridParams::default());
        let fov = Fov::symmetric(f64::to_radians(fov_deg));
        // start (0, −1.5) facing the landmark; goals at lattice nodes, the lattice heading nearest to facing it
        let start = [0.0, -1.5, PI / 2.0];
        for goal in [
            [1.2f64, 0.6, 0.0],
            [-1.0, -1.0, 0.0],
            [0.0, 2.0, 0.0],
            [-2.0, 0.5, 0.0],
        ] {
            // the lattice heading closest to facing the landmark
            let facing = (-goal[1]).atan2(-goal[0]);
            let dirs = GridParams::default().directions();
            let k = (0..dirs.len())
                .min_by(|&a, &b| {
                    let da = (GridParams::heading(dirs[a]) - facing).sin().abs()
                        + (1.0 - (GridParams::heading(dirs[a]) - facing).cos());
                    let db = (GridParams::heading(dirs[b]) - facing).sin().abs()
                        + (1.0 - (GridParams::heading(dirs[b]) - facing).cos());
                    da.total_cmp(&db)
                })
                .unwrap();
            let goal = [goal[0], goal[1], GridParams::heading(dirs[k])];
            let path = lattice
                .solve(start, goal)
                .unwrap()
                .expect("a free scene has a lattice path");
            let query = Query {
                r_min: Some(1e-3),
                ..Query::new(
                    Pose::new(start[0], start[1], start[2]),
                    Pose::new(goal[0], goal[1], goal[2]),
                    [0.0, 0.0],
                    fov,
                    q,
                )
            };
            let optimum = shortest(&query).unwrap().cost();
            assert!(
                path.cost >= optimum * (1.0 - 1e-9),
                "goal {goal:?}: lattice {} below the optimum {optimum}",
                path.cost
            );
            assert!(
                path.cost < optimum * 1.6 + 0.3,
                "goal {goal:?}: lattice {} vs optimum {optimum}",
                path.cost
            );
        }
    }
}

#[test]
fn a_wall_across_the_scene_leaves_no_lattice_path() {
    let scene = |wall_top: f64| {
        let text = format!(
            "[bounds]\nmin = [0.0, 0.0]\nmax = [4.0, 3.0]\n[robot]\nradius = 0.25\nfov_deg = 60.0\nstep_length = 0.2\nstep_width = 0.19\n{}{}[[obstacle]]\npolygon = [[1.9, 0.0], [2.1, 0.0], [2.1, {wall_top}], [1.9, {wall_top}]]\n",
            "[[landmark]]\nname = \"west\"\nposition = [0.5, 2.8, 1.0]\nkind = \"apriltag\"\nfamily = \"tag36h11\"\nid = 0\nsize = 0.2\n",
            "[[landmark]]\nname = \"east\"\nposition = [3.5, 2.8, 1.0]\nkind = \"apriltag\"\nfamily = \"tag36h11\"\nid = 1\nsize = 0.2\n",
        );
        World::from_scene(&Scene::from_toml_str(&text, "wall.toml").unwrap())
    };
    // start facing the west landmark, goal facing the east one (lattice headings (−1, 3), (1, 3))
    let start = [1.0, 1.5, 3f64.atan2(-1.0)];
    let goal = [3.0, 1.5, 3f64.atan2(1.0)];
    let open = scene(1.5);
    let path = Lattice::new(&open, GridParams::default())
        .solve(start, goal)
        .unwrap()
        .expect("a 1.5 m gap above the wall is passable");
    let report = check_plan(
        &open,
        start,
        goal,
        &path.pieces,
        path.cost,
        &Sampling::default(),
    );
    assert!(report.is_valid(), "{:?}", report.violations);
    assert!(path.pieces.iter().any(|(_, l)| *l == 0) && path.pieces.iter().any(|(_, l)| *l == 1));
    let walled = scene(3.0);
    assert_eq!(
        Lattice::new(&walled, GridParams::default())
            .solve(start, goal)
            .unwrap(),
        None
    );
}
