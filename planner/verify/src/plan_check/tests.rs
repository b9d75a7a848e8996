//! The plan checker passes exact plans and catches one broken rule per hand-made plan.

use std::f64::consts::{FRAC_PI_2, PI};

use super::*;
use vigil_planner::synthesis::{Fov, Pose, Query, shortest};

/// Bounds [−5, 5]², radius 0.3, FOV ±30°, range [0.2, 8], Q = 2, one box obstacle at
/// x ∈ [1, 2], y ∈ [2, 3], one free-standing landmark at the origin.
fn world() -> World {
    World {
        bounds: [[-5.0, -5.0], [5.0, 5.0]],
        radius: 0.3,
        fov: (-30f64.to_radians(), 30f64.to_radians()),
        range: (0.2, 8.0),
        q: 2.0,
        obstacles: vec![vec![[1.0, 2.0], [2.0, 2.0], [2.0, 3.0], [1.0, 3.0]]],
        landmarks: vec![Seen {
            xy: [0.0, 0.0],
            facing: None,
            max_incidence: FRAC_PI_2,
            width: 0.0,
            faces: Vec::new(),
        }],
        camera_offset: 0.0,
        detection: None,
    }
}

fn line(start: Pose, direction: Direction, length: f64, q: f64) -> Segment {
    let d = direction.as_f64() * length;
    Segment {
        kind: Kind::Line,
        direction,
        length,
        cost: if d < 0.0 { q * length } else { length },
        start,
        end: Pose::new(
            start.x + d * start.theta.cos(),
            start.y + d * start.theta.sin(),
            start.theta,
        ),
    }
}

fn rotation(start: Pose, turn: f64) -> Segment {
    Segment {
        kind: Kind::Rotate,
        direction: Direction::InPlace,
        length: 0.0,
        cost: 0.0,
        start,
        end: Pose {
            theta: start.theta + turn,
            ..start
        },
    }
}

fn p3(p: Pose) -> Pose3 {
    [p.x, p.y, p.theta]
}

/// Checks `pieces` (all guided by landmark 0) from the first start to the last end.
fn run(world: &World, pieces: &[Segment]) -> Report {
    let cost = pieces.iter().map(|s| s.cost).sum();
    let plan: Vec<_> = pieces.iter().map(|s| (*s, 0)).collect();
    let (start, goal) = (pieces[0].start, pieces[pieces.len() - 1].end);
    check_plan(
        world,
        p3(start),
        p3(goal),
        &plan,
        cost,
        &Sampling::default(),
    )
}

fn breaches(report: &Report) -> Vec<Breach> {
    report
        .violations
        .iter()
        .filter_map(|v| match v {
            Violation::Sample { breach, .. } => Some(*breach),
            _ => None,
        })
        .collect()
}

#[test]
fn synthesised_free_space_paths_pass_and_their_cost_is_recounted() {
    let w = world();
    let fov = Fov::new(w.fov.0, w.fov.1).unwrap();
    let seeing = |x: f64, y: f64, phi: f64| Pose::new(x, y, (-y).atan2(-x) - phi);
    for (start, goal) in [
        (seeing(-3.0, -1.0, 0.1), seeing(-1.0, -3.0, -0.2)),
        (seeing(0.5, -2.0, 0.0), seeing(-2.5, 1.0, 0.3)),
        (seeing(-1.0, 0.5, 0.0), seeing(-3.5, 1.5, 0.0)),
    ] {
        let query = Query {
            r_min: Some(0.2),
            ..Query::new(start, goal, [0.0, 0.0], fov, w.q)
        };
        let path = shortest(&query).unwrap();
        let plan: Vec<_> = path.segments().iter().map(|s| (*s, 0)).collect();
        let report = check_plan(
            &w,
            p3(start),
            p3(goal),
            &plan,
            path.cost(),
            &Sampling::default(),
        );
        assert!(
            report.is_valid(),
            "{}: {:?}",
            path.word(),
            report.violations
        );
        assert!((report.cost - path.cost()).abs() < 1e-9 * path.cost());
        assert!(report.samples as f64 >= path.length() / 1e-3);
    }
}

#[test]
fn a_path_through_an_obstacle_collides() {
    let mut w = world();
    w.fov = (-1.5, 1.5);
    w.range = (0.0, 100.0);
    // along y = 2.5 through the box x ∈ [1, 2], y ∈ [2, 3]
    let seg = line(Pose::new(3.5, 2.5, PI), Direction::Forward, 3.0, w.q);
    let report = run(&w, &[seg]);
    assert!(
        breaches(&report)
            .iter()
            .any(|b| matches!(b, Breach::Collision { obstacle: 0, .. })),
        "{:?}",
        report.violations
    );
    // along y = 1.6, 0.4 m below it (the box does not hide the landmark from there): valid
    let seg = line(Pose::new(3.5, 1.6, PI), Direction::Forward, 3.0, w.q);
    let report = run(&w, &[seg]);
    assert!(report.is_valid(), "{:?}", report.violations);
}

#[test]
fn leaving_the_bounds_is_caught() {
    let seg = line(Pose::new(-4.0, 0.0, 0.0), Direction::Backward, 0.8, 2.0);
    let report = run(&world(), &[seg]);
    assert!(
        breaches(&report).contains(&Breach::OutOfBounds),
        "{:?}",
        report.violations
    );
}

#[test]
fn the_bearing_leaving_the_fov_is_caught() {
    // heading straight past the landmark: the bearing grows beyond 30°
    let seg = line(Pose::new(-3.0, -0.5, 0.0), Direction::Forward, 2.5, 2.0);
    let report = run(&world(), &[seg]);
    assert!(
        breaches(&report)
            .iter()
            .any(|b| matches!(b, Breach::OutsideFov { .. })),
        "{:?}",
        report.violations
    );
}

#[test]
fn leaving_the_range_is_caught() {
    let mut w = world();
    w.range = (0.2, 3.0);
    let seg = line(Pose::new(-2.5, 0.0, 0.0), Direction::Backward, 1.0, w.q);
    let report = run(&w, &[seg]);
    assert!(
        breaches(&report)
            .iter()
            .any(|b| matches!(b, Breach::OutOfRange { .. })),
        "{:?}",
        report.violations
    );
}

#[test]
fn an_obstacle_between_robot_and_landmark_occludes_it() {
    let mut w = world();
    w.obstacles
        .push(vec![[-2.0, -0.1], [-1.8, -0.1], [-1.8, 0.1], [-2.0, 0.1]]);
    // robot at x = −3 facing the landmark, disc 0.7 m clear of the occluder
    let seg = line(Pose::new(-3.2, 0.0, 0.0), Direction::Forward, 0.2, w.q);
    let report = run(&w, &[seg]);
    assert!(
        breaches(&report).contains(&Breach::Occluded { obstacle: 1 }),
        "{:?}",
        report.violations
    );
    // off to the side the sightline passes it
    let seg = line(Pose::new(-3.2, -1.5, 0.44), Direction::Forward, 0.2, w.q);
    let report = run(&w, &[seg]);
    assert!(report.is_valid(), "{:?}", report.violations);
}

#[test]
fn a_landmark_seen_beyond_its_incidence_limit_is_caught() {
    let mut w = world();
    // the landmark faces +x with a 60° limit; the robot at (−3, 0) is behind it
    w.landmarks[0].facing = Some(0.0);
    w.landmarks[0].max_incidence = 60f64.to_radians();
    let seg = line(Pose::new(-3.0, 0.0, 0.0), Direction::Forward, 0.5, w.q);
    let report = run(&w, &[seg]);
    assert!(
        breaches(&report)
            .iter()
            .any(|b| matches!(b, Breach::Incidence { .. })),
        "{:?}",
        report.violations
    );
    let seg = line(Pose::new(3.0, 0.0, PI), Direction::Forward, 0.5, w.q);
    assert!(run(&w, &[seg]).is_valid());
}

#[test]
fn a_rotation_sweeping_the_landmark_out_of_view_is_caught() {
    let start = Pose::new(-3.0, 0.0, 0.0);
    let report = run(&world(), &[rotation(start, 0.7)]);
    assert!(
        report
            .violations
            .iter()
            .any(|v| matches!(v, Violation::SweepLeavesFov { .. })),
        "{:?}",
        report.violations
    );
    assert!(
        breaches(&report)
            .iter()
            .any(|b| matches!(b, Breach::OutsideFov { .. }))
    );
    assert!(run(&world(), &[rotation(start, 0.5)]).is_valid());
}

#[test]
fn gaps_wrong_ends_and_malformed_pieces_are_caught() {
    let w = world();
    let a = line(Pose::new(-3.0, 0.0, 0.0), Direction::Forward, 1.0, w.q);
    // a gap of 1 cm
    let b = line(Pose::new(-1.99, 0.0, 0.0), Direction::Forward, 0.5, w.q);
    let report = run(&w, &[a, b]);
    assert!(
        report
            .violations
            .iter()
            .any(|v| matches!(v, Violation::Discontinuous { piece: 1, .. }))
    );
    // a declared end the line does not reach
    let mut c = a;
    c.end.x += 0.05;
    let report = run(&w, &[c]);
    assert!(
        report
            .violations
            .iter()
            .any(|v| matches!(v, Violation::EndMismatch { piece: 0, .. }))
    );
    // a line with a sideways declared end (not along the heading)
    let mut d = a;
    d.end.y += 0.05;
    assert!(
        run(&w, &[d])
            .violations
            .iter()
            .any(|v| matches!(v, Violation::EndMismatch { .. }))
    );
    // a line that does not move
    let e = Segment {
        direction: Direction::InPlace,
        ..a
    };
    assert!(
        run(&w, &[e])
            .violations
            .iter()
            .any(|v| matches!(v, Violation::Malformed { .. }))
    );
    // a landmark index out of range
    let report = check_plan(
        &w,
        p3(a.start),
        p3(a.end),
        &[(a, 3)],
        a.cost,
        &Sampling::default(),
    );
    assert!(report.violations.contains(&Violation::BadLandmark {
        piece: 0,
        landmark: 3
    }));
}

#[test]
fn a_spiral_must_hold_its_bound() {
    let w = world();
    let fov = Fov::new(w.fov.0, w.fov.1).unwrap();
    let start = Pose::new(-3.0, 0.0, 0.0);
    let goal = Pose::new(0.0, -1.5, PI / 2.0 - 0.2);
    let path = shortest(&Query::new(start, goal, [0.0, 0.0], fov, w.q)).unwrap();
    let spiral = path
        .segments()
        .iter()
        .find(|s| matches!(s.kind, Kind::Spiral(_)))
        .copied()
        .expect("the path has a spiral");
    assert!(
        run(&w, &[spiral]).is_valid(),
        "{:?}",
        run(&w, &[spiral]).violations
    );
    let flipped = Segment {
        kind: match spiral.kind {
            Kind::Spiral(Sign::Plus) => Kind::Spiral(Sign::Minus),
            _ => Kind::Spiral(Sign::Plus),
        },
        ..spiral
    };
    let report = run(&w, &[flipped]);
    assert!(
        report
            .violations
            .iter()
            .any(|v| matches!(v, Violation::SpiralOffBound { .. }))
    );
}

#[test]
fn costs_are_recounted() {
    let w = world();
    let back = line(Pose::new(-2.0, 0.0, 0.0), Direction::Backward, 1.0, w.q);
    assert!(run(&w, &[back]).is_valid());
    let cheap = Segment { cost: 1.0, ..back };
    let report = run(&w, &[cheap]);
    assert!(
        report
            .violations
            .iter()
            .any(|v| matches!(v, Violation::PieceCost { .. }))
    );
    let report = check_plan(
        &w,
        p3(back.start),
        p3(back.end),
        &[(back, 0)],
        1.5,
        &Sampling::default(),
    );
    assert!(
        report
            .violations
            .iter()
            .any(|v| matches!(v, Violation::PlanCost { .. }))
    );
    assert_eq!(report.cost, 2.0);
    let report = check_plan(
        &w,
        p3(back.start),
        [back.end.x + 0.1, back.end.y, back.end.theta],
        &[(back, 0)],
        2.0,
        &Sampling::default(),
    );
    assert!(
        report
            .violations
            .iter()
            .any(|v| matches!(v, Violation::GoalMissed { .. }))
    );
}

#[test]
fn a_landmark_on_an_obstacle_face_faces_outward_and_is_seen_from_the_front_only() {
    let scene = Scene::from_toml_str(
        r#"
        [bounds]
        min = [-5.0, -5.0]
        max = [5.0, 5.0]
        [robot]
        radius = 0.3
        fov_deg = 30.0
        step_length = 0.2
        step_width = 0.19
        [[landmark]]
        name = "wall"
        position = [1.0, 0.5, 1.2]
        kind = "apriltag"
        family = "tag36h11"
        id = 0
        size = 0.2
        [[obstacle]]
        polygon = [[1.0, 0.0], [1.0, 1.0], [2.0, 1.0], [2.0, 0.0]]
        "#,
        "face.toml",
    )
    .unwrap();
    let w = World::from_scene(&scene);
    let facing = w.landmarks[0].facing.expect("on the face x = 1");
    assert!(wrap(facing - PI).abs() < 1e-12, "facing {facing}");
    // from the front (x < 1) it is seen; its own obstacle does not occlude it
    let front = line(Pose::new(-1.0, 0.5, 0.0), Direction::Forward, 0.5, w.q);
    assert!(
        run(&w, &[front]).is_valid(),
        "{:?}",
        run(&w, &[front]).violations
    );
    // from beyond the face's plane (x > 1, here above the box) it is not
    let side = line(
        Pose::new(1.6, 2.5, -PI / 2.0 - 0.4),
        Direction::Forward,
        0.2,
        w.q,
    );
    let report = run(&w, &[side]);
    assert!(!report.is_valid());
}

/// The checker's sight rules at one pose (no path), for the camera and width tests.
fn sight(w: &World, pose: Pose3) -> Option<Breach> {
    w.sight_violation(0, pose, &Tolerance::default())
}

/// A tag 0.8 m wide at the origin facing −x, seen from (−3, 0) facing +x.
fn wide_tag() -> World {
    let mut w = world();
    w.obstacles.clear();
    w.landmarks[0].facing = Some(PI);
    w.landmarks[0].width = 0.8;
    w
}

#[test]
fn a_post_hiding_only_the_edge_of_a_wide_tag_occludes_it() {
    let mut w = wide_tag();
    // a thin post 1.5 m in front of the tag's upper edge: the sightline to the centre passes
    // 0.2 m beside it, the one to the edge (0, 0.4) crosses it
    w.obstacles.push(vec![
        [-1.55, 0.15],
        [-1.45, 0.15],
        [-1.45, 0.25],
        [-1.55, 0.25],
    ]);
    assert_eq!(
        sight(&w, [-3.0, 0.0, 0.0]),
        Some(Breach::Occluded { obstacle: 0 })
    );
    // as a point landmark the same post hides nothing
    w.landmarks[0].width = 0.0;
    assert_eq!(sight(&w, [-3.0, 0.0, 0.0]), None);
    // a post wholly inside the sight triangle (no edge crosses its long sides): caught by
    // its vertices
    let mut w = wide_tag();
    w.obstacles.push(vec![
        [-0.3, -0.02],
        [-0.26, -0.02],
        [-0.26, 0.02],
        [-0.3, 0.02],
    ]);
    assert_eq!(
        sight(&w, [-3.0, 0.0, 0.0]),
        Some(Breach::Occluded { obstacle: 0 })
    );
}

#[test]
fn the_camera_offset_makes_every_rule_hold_from_every_camera_position() {
    let mut w = wide_tag();
    // a post 0.05 m off the sight triangle's upper side: clear from the centre, not from a
    // camera 0.15 m to the side
    let (x, y) = (-1.5, 0.4 * 0.5 + 0.05 + 0.02);
    w.obstacles.push(vec![
        [x - 0.02, y],
        [x + 0.02, y],
        [x + 0.02, y + 0.04],
        [x - 0.02, y + 0.04],
    ]);
    assert_eq!(sight(&w, [-3.0, 0.0, 0.0]), None);
    w.camera_offset = 0.15;
    assert_eq!(
        sight(&w, [-3.0, 0.0, 0.0]),
        Some(Breach::Occluded { obstacle: 0 })
    );
    // range: 7.9 m is inside [0.2, 8] from the centre, not for a camera 0.15 m farther
    let mut w = wide_tag();
    assert_eq!(sight(&w, [-7.9, 0.0, 0.0]), None);
    w.camera_offset = 0.15;
    assert!(matches!(
        sight(&w, [-7.9, 0.0, 0.0]),
        Some(Breach::OutOfRange { .. })
    ));
    // incidence: 59° off the normal with a 60° limit, 3 m away, is 0.05 m inside the cone
    let mut w = wide_tag();
    w.landmarks[0].max_incidence = 60f64.to_radians();
    let a = PI - 59f64.to_radians();
    let p = [3.0 * a.cos(), 3.0 * a.sin()];
    let heading = (-p[1]).atan2(-p[0]);
    assert_eq!(sight(&w, [p[0], p[1], heading]), None);
    w.camera_offset = 0.15;
    assert!(matches!(
        sight(&w, [p[0], p[1], heading]),
        Some(Breach::Incidence { .. })
    ));
}

#[test]
fn a_landmark_too_small_for_the_detector_is_caught() {
    // 0.8 m at 200 px focal length and 25 px: 6.4 m face on, 3.2 m at 60° incidence
    let mut w = wide_tag();
    w.detection = Some((200.0, 25.0));
    assert_eq!(sight(&w, [-6.3, 0.0, 0.0]), None);
    assert!(matches!(
        sight(&w, [-6.5, 0.0, 0.0]),
        Some(Breach::TooSmall { .. })
    ));
    let a = PI - 60f64.to_radians();
    for (d, seen) in [(3.1, true), (3.3, false)] {
        let p = [d * a.cos(), d * a.sin()];
        let got = sight(&w, [p[0], p[1], (-p[1]).atan2(-p[0])]);
        assert_eq!(got.is_none(), seen, "{d} m: {got:?}");
        if !seen {
            assert!(matches!(got, Some(Breach::TooSmall { .. })), "{got:?}");
        }
    }
    // a camera 0.15 m off the centre may be 0.15 m farther: 6.3 m face on is too far then
    w.camera_offset = 0.15;
    assert!(matches!(
        sight(&w, [-6.3, 0.0, 0.0]),
        Some(Breach::TooSmall { .. })
    ));
    assert_eq!(sight(&w, [-6.2, 0.0, 0.0]), None);
}
