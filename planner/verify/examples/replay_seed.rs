//! Replays one random scene of the planner-vs-lattice harness: prints its TOML, the plan's
//! pieces and the plan checker's report, so a failing seed can be studied on its own.
//!
//! ```sh
//! cargo run --release -p vigil-planner-verify --example replay_seed -- 362
//! ```

use vigil_planner::plan::{PlanOptions, Planner};
use vigil_planner::synthesis::Pose;
use vigil_planner_verify::lattice::{GridParams, Lattice};
use vigil_planner_verify::plan_check::{Sampling, World, check_plan};
use vigil_planner_verify::random_scene::random_scene;

fn main() {
    let seed: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .expect("usage: replay_seed SEED");
    let rs = random_scene(seed);
    println!("{}", rs.toml);
    let planner = Planner::new(&rs.scene).expect("random scenes are well formed");
    let start = Pose::new(rs.start[0], rs.start[1], rs.start[2]);
    let goal = Pose::new(rs.goal[0], rs.goal[1], rs.goal[2]);
    let plan = planner
        .plan(start, goal, &PlanOptions::from_scene(&rs.scene))
        .expect("random queries are well formed");
    println!("status {:?}, cost {:.6}", plan.status, plan.cost);
    for (i, p) in plan.pieces.iter().enumerate() {
        let s = &p.segment;
        println!(
            "{i:3} {:?} {:?} len {:.9} landmark {} start ({:.9}, {:.9}, {:.9}) end ({:.9}, {:.9}, {:.9})",
            s.kind,
            s.direction,
            s.length,
            p.landmark,
            s.start.x,
            s.start.y,
            s.start.theta,
            s.end.x,
            s.end.y,
            s.end.theta
        );
    }
    let pieces: Vec<_> = plan
        .pieces
        .iter()
        .map(|p| (p.segment, p.landmark))
        .collect();
    let report = check_plan(
        &World::from_scene(&rs.scene),
        rs.start,
        rs.goal,
        &pieces,
        plan.cost,
        &Sampling::default(),
    );
    println!("checker: {} violations", report.violations.len());
    for v in report.violations.iter().take(20) {
        println!("  {v:?}");
    }
    // The lattice's answer, with its gaze schedule: where it switches landmarks.
    let world = World::from_scene(&rs.scene);
    match Lattice::new(&world, GridParams::default()).solve(rs.start, rs.goal) {
        Ok(Some(path)) => {
            println!(
                "lattice: cost {:.6}, {} pieces, {} nodes settled",
                path.cost,
                path.pieces.len(),
                path.settled
            );
            let mut guiding = usize::MAX;
            for (s, landmark) in &path.pieces {
                if *landmark != guiding {
                    println!(
                        "  landmark {landmark} from ({:.3}, {:.3}, {:.1}°)",
                        s.start.x,
                        s.start.y,
                        s.start.theta.to_degrees()
                    );
                    guiding = *landmark;
                }
            }
        }
        Ok(None) => println!("lattice: no path"),
        Err(e) => println!("lattice: {e:?}"),
    }
}
