//! Plans on the shipped scenes, checked by dense sampling against the scene's rules evaluated
//! directly (no polygon of the planner involved).

use super::{PlanOptions, Planner, Status};
use crate::freespace::geometry::{point_segment_distance, segments_meet};
use crate::scene::Scene;
use crate::synthesis::{Kind, Pose, bearing};

fn scene(name: &str) -> Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../datasets/scenes")
        .join(name);
    Scene::from_file(path).unwrap()
}

/// Violations of the rules at `pose` guided by landmark `k`.
fn violation(s: &Scene, k: usize, pose: Pose) -> Option<String> {
    let p = [pose.x, pose.y];
    let r = s.robot.radius;
    let b = &s.bounds;
    if p[0] < b.min[0] + r || p[0] > b.max[0] - r || p[1] < b.min[1] + r || p[1] > b.max[1] - r {
        return Some("disc leaves the bounds".into());
    }
    let l = &s.landmarks[k];
    let lp = [l.position[0], l.position[1]];
    let d = (p[0] - lp[0]).hypot(p[1] - lp[1]);
    if d < s.robot.range.0 || d > s.robot.range.1 {
        return Some(format!("out of range {d}"));
    }
    if !l.faces(p) {
        return Some("behind the facing".into());
    }
    let phi = bearing(pose, lp);
    if phi < s.robot.fov.0 - 1e-9 || phi > s.robot.fov.1 + 1e-9 {
        return Some(format!("bearing {phi} outside the field of view"));
    }
    for (i, o) in s.obstacles.iter().enumerate() {
        let v = &o.polygon;
        for j in 0..v.len() {
            let (a, c) = (v[j], v[(j + 1) % v.len()]);
            if point_segment_distance(p, a, c) < r {
                return Some(format!("disc touches obstacle[{i}]"));
            }
            if point_segment_distance(lp, a, c) > 1e-3 && segments_meet(p, lp, a, c) {
                return Some(format!("occluded by obstacle[{i}]"));
            }
        }
    }
    None
}

fn check(s: &Scene, plan: &super::Plan, start: Pose, goal: Pose) {
    assert_eq!(plan.status, Status::Ok);
    let first = plan.pieces.first().unwrap().segment.start;
    let last = plan.pieces.last().unwrap().segment.end;
    assert_eq!((first.x, first.y), (start.x, start.y));
    assert!((last.x - goal.x).hypot(last.y - goal.y) < 1e-9);
    let mut cost = 0.0;
    for (i, piece) in plan.pieces.iter().enumerate() {
        let seg = &piece.segment;
        if i > 0 {
            let prev = plan.pieces[i - 1].segment.end;
            assert!(
                (prev.x - seg.start.x).hypot(prev.y - seg.start.y) < 1e-9,
                "gap at {i}"
            );
        }
        let l = s.landmarks[piece.landmark].position;
        let n = match seg.kind {
            Kind::Rotate => 50,
            _ => (seg.length / 0.002).ceil() as usize + 1,
        };
        for j in 0..=n {
            let pose = seg.pose_at(j as f64 / n as f64, [l[0], l[1]]);
            if let Some(v) = violation(s, piece.landmark, pose) {
                panic!("segment {i} ({:?}) at {j}/{n}: {v}", seg.kind);
            }
        }
        cost += seg.cost;
    }
    assert!((cost - plan.cost).abs() < 1e-9);
}

#[test]
fn plans_on_the_shipped_scenes_keep_every_rule() {
    // The shipped scenes at their own field of view (±30°, inside the head camera's ±37.6°).
    for (name, switches) in [
        ("obstacles.toml", 0),
        ("two_landmarks.toml", 1),
        ("four_landmarks.toml", 3),
    ] {
        let s = scene(name);
        let planner = Planner::new(&s).unwrap();
        let (start, goal) = planner.scene_query().unwrap();
        let plan = planner
            .plan(start, goal, &PlanOptions::from_scene(&s))
            .unwrap();
        assert!(
            matches!(plan.status, Status::Ok),
            "{name}: {:?}",
            plan.status
        );
        check(&s, &plan, start, goal);
        assert!(
            plan.stats.switches >= switches,
            "{name}: the scene needs {switches} switches, the plan has {}",
            plan.stats.switches
        );
        let again = planner
            .plan(start, goal, &PlanOptions::from_scene(&s))
            .unwrap();
        assert_eq!(plan.pieces, again.pieces, "same seed, same plan");
        let json = plan.to_json();
        assert_eq!(json["status"], "ok");
        assert_eq!(
            json["segments"].as_array().unwrap().len(),
            plan.pieces.len()
        );
    }
}

#[test]
fn a_start_hidden_from_every_landmark_is_no_path_naming_the_occluder() {
    let s = scene("obstacles.toml");
    let planner = Planner::new(&s).unwrap();
    let q = s.query.unwrap();
    // Just south of the partition wall (obstacle[0]), facing the closet behind it.
    let (x, y) = (3.5, 2.1);
    let l = s.landmarks[0].position;
    let start = Pose::new(x, y, (l[1] - y).atan2(l[0] - x));
    let plan = planner
        .plan(
            start,
            Pose::new(q.goal[0], q.goal[1], q.goal[2]),
            &PlanOptions::from_scene(&s),
        )
        .unwrap();
    let Status::NoPath { reason } = &plan.status else {
        panic!("expected no path")
    };
    assert!(
        reason.contains("start") && reason.contains("occluded by obstacle[0]"),
        "{reason}"
    );
    assert_eq!(plan.to_json()["status"], "no_path");
}

#[test]
fn without_a_switching_region_the_multi_landmark_queries_have_no_path() {
    // At ±15° no free point sees two landmarks within the aperture (the closest pairs subtend
    // about 45° from anywhere in the rooms), so start and goal stay apart.
    for name in ["two_landmarks.toml", "four_landmarks.toml"] {
        let mut s = scene(name);
        s.robot.fov = (-15f64.to_radians(), 15f64.to_radians());
        let planner = Planner::new(&s).unwrap();
        let (a, b) = planner.scene_query().unwrap();
        let plan = planner.plan(a, b, &PlanOptions::from_scene(&s)).unwrap();
        let Status::NoPath { reason } = &plan.status else {
            panic!("{name}: expected no path")
        };
        assert!(
            reason.starts_with("start and goal lie in different components"),
            "{reason}"
        );
    }
}

#[test]
fn a_bad_start_is_an_error() {
    let s = scene("two_landmarks.toml");
    let planner = Planner::new(&s).unwrap();
    let err = planner
        .plan(
            Pose::new(5.0, 4.0, 0.0),
            Pose::new(8.5, 1.5, 1.0),
            &PlanOptions::from_scene(&s),
        )
        .unwrap_err();
    assert!(
        err.to_string()
            .contains("start: (5, 4) lies inside obstacle[0]"),
        "{err}"
    );
}

#[test]
fn shortcuts_never_raise_the_cost_and_a_zero_time_limit_is_reported() {
    let mut s = scene("two_landmarks.toml");
    s.robot.fov = (-45f64.to_radians(), 45f64.to_radians());
    let planner = Planner::new(&s).unwrap();
    let (a, b) = planner.scene_query().unwrap();
    let base = PlanOptions::from_scene(&s);
    let none = PlanOptions {
        shortcut_iterations: 0,
        ..base
    };
    let plain = planner.plan(a, b, &none).unwrap();
    let short = planner.plan(a, b, &base).unwrap();
    assert!(
        short.cost <= plain.cost + 1e-9,
        "{} > {}",
        short.cost,
        plain.cost
    );
    assert_eq!(plain.stats.shortcuts_tried, 0);
    check(&s, &plain, a, b);
    let rushed = PlanOptions {
        time_limit: std::time::Duration::ZERO,
        ..base
    };
    let plan = planner.plan(a, b, &rushed).unwrap();
    assert!(plan.stats.time_limit_hit);
    let Status::NoPath { reason } = &plan.status else {
        panic!("a zero time limit cannot finish the subdivision")
    };
    assert!(reason.contains("time limit"), "{reason}");
}

#[test]
fn a_split_roadmap_inside_one_piece_is_named_as_such() {
    let names = ["l0", "l1"];
    let name = |k: usize| names[k];
    let tolerance = |_| 0.01;
    // Shared (landmark, piece): the roadmap is what is split.
    let reason = super::no_path_reason(
        &[(0, Some(0)), (1, Some(2))],
        &[(0, Some(0))],
        name,
        tolerance,
    );
    assert!(
        reason.starts_with("start and goal lie in the same piece of l0's free space (piece 0)")
            && reason.contains("roadmap does not connect them")
            && reason.contains("0.01 m"),
        "{reason}"
    );
    // Different pieces, or an unknown one on both sides: different components.
    for (start, goal) in [
        (vec![(0, Some(0))], vec![(0, Some(1))]),
        (vec![(0, None)], vec![(0, None)]),
        (vec![(0, Some(1))], vec![(1, Some(1))]),
    ] {
        let reason = super::no_path_reason(&start, &goal, name, tolerance);
        assert!(
            reason.starts_with("start and goal lie in different components"),
            "{reason}"
        );
    }
}
