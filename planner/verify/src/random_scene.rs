//! Random small scenes, deterministic per seed, for the planner's property and completeness
//! tests: a bounds rectangle, 0–3 random simple polygons, 1–4 landmarks (free-standing or on
//! an obstacle face), a random field of view, range and Q, and a start and goal on the
//! lattice of [`crate::lattice`] that pass the scene file's validation
//! (`Scene::from_toml_str`) and the plan checker's rules (disc free, some landmark seen).
//! Seeds ≡ 2 (mod 3) also get a camera riding off the centre and a detector's size rule
//! (`camera_offset` in [0.05, 0.2] m, focal length 200 px, `min_landmark_px` in [8, 16] px)
//! and half their free-standing landmarks are tag columns (four faces, 60° each),
//! drawn from a second generator so that the rest of each scene does not depend on them.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::fmt::Write;

use vigil_planner::scene::Scene;

use crate::lattice::{GridParams, Lattice};
use crate::plan_check::{Pose3, World};

/// A random scene and its query (start and goal are lattice nodes of `GridParams::default()`).
#[derive(Clone, Debug)]
pub struct RandomScene {
    /// The seed it was made from.
    pub seed: u64,
    /// The TOML text (what `vigil check-scene` would read).
    pub toml: String,
    /// The validated scene (its `query` holds start and goal).
    pub scene: Scene,
    /// Start pose (x, y, θ), metres and radians.
    pub start: Pose3,
    /// Goal pose.
    pub goal: Pose3,
}

/// Most draws of a start or goal before the scene is redrawn.
const TRIES: usize = 400;

/// The random scene of `seed`.
pub fn random_scene(seed: u64) -> RandomScene {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let grid = GridParams::default();
    let dirs = grid.directions();
    let mut camera_rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed_ca3e_0ff5_e700);
    loop {
        let w = grid.pitch * f64::from(rng.random_range(30..=50));
        let h = grid.pitch * f64::from(rng.random_range(30..=40));
        let mut toml = String::new();
        writeln!(toml, "[bounds]\nmin = [0.0, 0.0]\nmax = [{w}, {h}]\n").unwrap();
        let half = rng.random_range(30.0..60.0f64);
        let fov = if rng.random_bool(0.5) {
            format!("{half}")
        } else {
            format!(
                "[{}, {}]",
                -rng.random_range(20.0..60.0f64),
                rng.random_range(20.0..60.0f64)
            )
        };
        let range = if rng.random_bool(0.5) {
            format!(
                "range = [{}, {}]\n",
                rng.random_range(0.2..0.5f64),
                rng.random_range(2.5..6.0f64)
            )
        } else {
            String::new()
        };
        let camera = if seed % 3 == 2 {
            format!(
                "camera_offset = {}\ncamera_focal_px = 200.0\nmin_landmark_px = {}\n",
                camera_rng.random_range(0.05..0.2f64),
                camera_rng.random_range(8.0..16.0f64)
            )
        } else {
            String::new()
        };
        writeln!(
            toml,
            "[robot]\nradius = 0.25\nfov_deg = {fov}\n{range}{camera}step_length = 0.2\nstep_width = 0.19\n"
        )
        .unwrap();
        let q = if rng.random_bool(0.5) {
            1.0
        } else {
            rng.random_range(1.0..4.0f64)
        };
        writeln!(toml, "[planner]\nq_backward = {q}\nseed = {seed}\n").unwrap();
        let mut polygons = Vec::new();
        for _ in 0..rng.random_range(0..=3) {
            let c = [
                rng.random_range(0.5..w - 0.5),
                rng.random_range(0.5..h - 0.5),
            ];
            let n = rng.random_range(3..=7);
            let mut angles: Vec<f64> = (0..n)
                .map(|_| rng.random_range(0.0..std::f64::consts::TAU))
                .collect();
            angles.sort_by(f64::total_cmp);
            let poly: Vec<[f64; 2]> = angles
                .iter()
                .map(|a| {
                    let r = rng.random_range(0.2..0.7f64);
                    [c[0] + r * a.cos(), c[1] + r * a.sin()]
                })
                .collect();
            polygons.push(poly);
        }
        let n_landmarks = rng.random_range(1..=4);
        for i in 0..n_landmarks {
            let on_face = !polygons.is_empty() && rng.random_bool(0.3);
            let xy = if on_face {
                let poly = &polygons[rng.random_range(0..polygons.len())];
                let e = rng.random_range(0..poly.len());
                let (a, b) = (poly[e], poly[(e + 1) % poly.len()]);
                let t = rng.random_range(0.3..0.7f64);
                [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
            } else {
                [rng.random_range(0.0..w), rng.random_range(0.0..h)]
            };
            // with the camera rules, half the free-standing landmarks are tag columns
            let ids = if seed % 3 == 2 && !on_face && camera_rng.random_bool(0.5) {
                format!(
                    "ids = [{}, {}, {}, {}]",
                    4 * i,
                    4 * i + 1,
                    4 * i + 2,
                    4 * i + 3
                )
            } else {
                format!("id = {i}")
            };
            writeln!(
                toml,
                "[[landmark]]\nname = \"l{i}\"\nposition = [{}, {}, 1.2]\nkind = \"apriltag\"\nfamily = \"tag36h11\"\n{ids}\nsize = 0.2\n",
                xy[0], xy[1]
            )
            .unwrap();
        }
        for poly in &polygons {
            let vertices: Vec<String> = poly
                .iter()
                .map(|p| format!("[{}, {}]", p[0], p[1]))
                .collect();
            writeln!(toml, "[[obstacle]]\npolygon = [{}]\n", vertices.join(", ")).unwrap();
        }
        let Ok(scene) = Scene::from_toml_str(&toml, format!("random-{seed}.toml")) else {
            continue;
        };
        let world = World::from_scene(&scene);
        let lattice = Lattice::new(&world, grid);
        let tol = grid.sampling.tolerance;
        let draw = |rng: &mut ChaCha8Rng| -> Option<Pose3> {
            for _ in 0..TRIES {
                let i = rng.random_range(0..=(w / grid.pitch).round() as i32);
                let j = rng.random_range(0..=(h / grid.pitch).round() as i32);
                let k = rng.random_range(0..dirs.len());
                let pose = lattice.pose((i, j, k));
                let free = world.disc_violation([pose[0], pose[1]], &tol).is_none();
                let seen = (0..world.landmarks.len())
                    .any(|l| world.sight_violation(l, pose, &tol).is_none());
                if free && seen {
                    return Some(pose);
                }
            }
            None
        };
        let (Some(start), Some(goal)) = (draw(&mut rng), draw(&mut rng)) else {
            continue;
        };
        let deg = |p: Pose3| format!("[{}, {}, {}]", p[0], p[1], p[2].to_degrees());
        writeln!(
            toml,
            "[query]\nstart = {}\ngoal = {}",
            deg(start),
            deg(goal)
        )
        .unwrap();
        let Ok(scene) = Scene::from_toml_str(&toml, format!("random-{seed}.toml")) else {
            continue;
        };
        return RandomScene {
            seed,
            toml,
            scene,
            start,
            goal,
        };
    }
}
