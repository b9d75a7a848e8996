//! Footprints on hand-made and synthesised paths: limits, alignment, alternation, stops,
//! backward steps, rotations, and soles clear of obstacles.

use std::f64::consts::PI;

use super::*;
use crate::synthesis::{Direction, Fov, Kind, Pose, Query, shortest};

fn stepping() -> Stepping {
    Stepping {
        step_length: 0.2,
        step_width: 0.19,
        max_turn: DEFAULT_MAX_TURN,
    }
}

fn line(start: Pose, direction: Direction, length: f64) -> Segment {
    let d = direction.as_f64() * length;
    Segment {
        kind: Kind::Line,
        direction,
        length,
        cost: length,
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
            theta: crate::synthesis::wrap(start.theta + turn),
            ..start
        },
    }
}

/// The path pose a footprint was set beside (its centre line point), by undoing the lateral
/// offset.
fn centre(f: &Footprint, width: f64) -> [f64; 2] {
    let off = 0.5 * width * f.foot.side();
    [f.x + off * f.theta.sin(), f.y - off * f.theta.cos()]
}

/// Dense path poses (every 0.5 mm and 0.05°) for distance tests.
fn dense(pieces: &[(Segment, [f64; 2])]) -> Vec<Pose> {
    let mut out = Vec::new();
    for (s, l) in pieces {
        let n = ((s.length / 5e-4).max(s.turn().abs() / 0.05f64.to_radians())).ceil() as usize + 1;
        out.extend((0..=n).map(|i| s.pose_at(i as f64 / n as f64, *l)));
    }
    out
}

/// Asserts the invariants every footprint list must satisfy.
fn assert_invariants(
    start: Pose,
    goal: Pose,
    pieces: &[(Segment, [f64; 2])],
    prints: &[Footprint],
) {
    let st = stepping();
    let is_pair = |a: &Footprint, b: &Footprint, pose: Pose| {
        let [dx, dy, dth] = b.relative_to(a);
        let mid = [(a.x + b.x) / 2.0, (a.y + b.y) / 2.0];
        dx.abs() < 1e-9
            && (dy.abs() - st.step_width).abs() < 1e-9
            && dth.abs() < 1e-9
            && (mid[0] - pose.x).hypot(mid[1] - pose.y) < 1e-6
            && crate::synthesis::wrap(a.theta - pose.theta).abs() < 1e-6
    };
    assert!(prints.len() >= 2);
    assert!(
        is_pair(&prints[0], &prints[1], start),
        "no double support at the start"
    );
    let n = prints.len();
    assert!(
        is_pair(&prints[n - 2], &prints[n - 1], goal),
        "no double support at the goal"
    );
    let samples = dense(pieces);
    for (i, w) in prints.windows(2).enumerate() {
        assert_ne!(w[0].foot, w[1].foot, "feet do not alternate at {}", i + 1);
        let [dx, dy, dth] = w[1].relative_to(&w[0]);
        assert!(
            dx.abs() <= st.step_length * (1.0 + 1e-9),
            "step {} is {dx} m long",
            i + 1
        );
        assert!(
            dth.abs() <= st.max_turn * (1.0 + 1e-9),
            "step {} turns {dth} rad",
            i + 1
        );
        // never crossing: the stepping foot stays on its own side of the stance foot
        assert!(w[1].foot.side() * dy > 0.0, "step {} crosses over", i + 1);
        assert!(
            !Sole::default().overlaps_sole(&w[0], &w[1]),
            "soles {i} and {} overlap",
            i + 1
        );
    }
    // Every footprint stands beside the path: its centre line point is on the path (within
    // the 0.5 mm of the dense sampling) and it faces the path's heading there.
    for (i, f) in prints.iter().enumerate() {
        let c = centre(f, st.step_width);
        let nearest = samples
            .iter()
            .filter(|p| crate::synthesis::wrap(p.theta - f.theta).abs() < 1e-3)
            .map(|p| (p.x - c[0]).hypot(p.y - c[1]))
            .fold(f64::INFINITY, f64::min);
        assert!(nearest < 5e-4, "footprint {i} is {nearest} m off the path");
    }
}

#[test]
fn a_straight_walk_steps_at_most_step_length_and_ends_in_double_support() {
    let start = Pose::new(1.0, -2.0, 0.4);
    let seg = line(start, Direction::Forward, 1.05);
    let pieces = [(seg, [0.0, 0.0])];
    let prints = footprints(start, &pieces, &stepping()).unwrap();
    assert_invariants(start, seg.end, &pieces, &prints);
    // 1.05 m in steps of at most 0.2 m: 6 steps of 0.175 m, then the closing step.
    assert_eq!(prints.len(), 2 + 6 + 1);
    for w in prints[1..8].windows(2) {
        assert!((w[1].relative_to(&w[0])[0] - 0.175).abs() < 1e-12);
    }
    assert_eq!(prints[0].foot, Foot::Left);
    assert_eq!(prints[2].foot, Foot::Left);
}

#[test]
fn a_reversal_stops_in_double_support_and_steps_backward() {
    let start = Pose::new(0.0, 0.0, 0.0);
    let forward = line(start, Direction::Forward, 0.5);
    let backward = line(forward.end, Direction::Backward, 0.9);
    let pieces = [(forward, [0.0, 0.0]), (backward, [0.0, 0.0])];
    let prints = footprints(start, &pieces, &stepping()).unwrap();
    assert_invariants(start, backward.end, &pieces, &prints);
    // 2 + 3 + 1 forward (0.5 m in 3 steps), then 5 + 1 backward (0.9 m in 5 steps)
    assert_eq!(prints.len(), 2 + 4 + 6);
    let cusp = &prints[4..6];
    assert!((cusp[0].x - 0.5).abs() < 1e-12 && (cusp[1].x - 0.5).abs() < 1e-12);
    for w in prints[5..].windows(2) {
        let dx = w[1].relative_to(&w[0])[0];
        assert!(dx <= 1e-12, "a forward step ({dx}) on the backward run");
    }
    assert!(prints[6].relative_to(&prints[5])[0] < -0.17);
}

#[test]
fn a_rotation_in_place_turns_in_small_steps_about_the_centre() {
    let start = Pose::new(2.0, 1.0, 3.0);
    let rot = rotation(start, -2.9);
    let walk = line(rot.end, Direction::Forward, 0.3);
    let pieces = [(rot, [0.0, 0.0]), (walk, [0.0, 0.0])];
    let prints = footprints(start, &pieces, &stepping()).unwrap();
    assert_invariants(start, walk.end, &pieces, &prints);
    // 2.9 rad in ceil(2.9 / 0.3) = 10 turns of 0.29 rad, then the closing step
    let turning = &prints[2..13];
    for f in turning {
        assert!(((f.x - 2.0).hypot(f.y - 1.0) - 0.095).abs() < 1e-12);
    }
    assert!(
        (turning[0].relative_to(&prints[1])[2] + 0.29).abs() < 1e-12,
        "first turn {}",
        turning[0].relative_to(&prints[1])[2]
    );
}

#[test]
fn synthesised_paths_with_spirals_cusps_and_rotations_get_valid_footprints() {
    let fov = Fov::symmetric(30f64.to_radians());
    // headings with the landmark (at the origin) at bearing `phi` (radians)
    let seeing = |x: f64, y: f64, phi: f64| Pose::new(x, y, (-y).atan2(-x) - phi);
    let queries = [
        (seeing(4.0, 0.0, 0.0), seeing(-2.0, 3.0, 0.2), 1.0),
        (seeing(4.0, 0.0, 0.0), seeing(-2.0, 3.0, 0.2), 2.3),
        (seeing(3.0, 0.5, -0.3), seeing(0.4, -0.3, 0.4), 1.0),
        (seeing(1.0, 0.0, 0.0), seeing(2.5, 0.3, 0.0), 1.0),
        (seeing(1.0, 0.0, 0.1), seeing(0.2, 0.9, -0.5), 5.0),
    ];
    let mut saw_backward = false;
    for (start, goal, q) in queries {
        let path = shortest(&Query::new(start, goal, [0.0, 0.0], fov, q)).unwrap();
        let pieces: Vec<_> = path
            .segments()
            .iter()
            .map(|s| (*s, path.landmark()))
            .collect();
        let prints = footprints(start, &pieces, &stepping()).unwrap();
        assert_invariants(start, goal, &pieces, &prints);
        saw_backward |= pieces
            .iter()
            .any(|(s, _)| s.direction == Direction::Backward);
        // a double-support pair at every direction change or rotation between moving runs
        let runs = runs::split(start, &pieces).unwrap();
        let pairs = prints
            .windows(2)
            .filter(|w| {
                w[1].relative_to(&w[0])[0].abs() < 1e-9 && w[1].relative_to(&w[0])[2].abs() < 1e-9
            })
            .count();
        assert!(
            pairs > runs.len(),
            "{} runs but {pairs} double supports ({})",
            runs.len(),
            path.word()
        );
    }
    assert!(saw_backward, "no query drove backward");
}

#[test]
fn soles_stay_outside_obstacles_that_the_disc_clears() {
    let sole = Sole::default();
    let radius = 0.3;
    assert!(sole.reach(0.19) < radius, "reach {}", sole.reach(0.19));
    // A corridor between two boxes, the path along its middle with radius + 1 mm clearance,
    // then a turn in place next to a wall and a backward leg.
    let half_gap = radius + 1e-3;
    let obstacles = [
        vec![[0.0, half_gap], [3.0, half_gap], [3.0, 1.5], [0.0, 1.5]],
        vec![[0.0, -1.5], [3.0, -1.5], [3.0, -half_gap], [0.0, -half_gap]],
        // concave: a U beyond the end of the corridor, 0.4 m from where the path stops
        vec![
            [3.9, -1.0],
            [4.5, -1.0],
            [4.5, -0.6],
            [4.2, -0.6],
            [4.2, 0.6],
            [4.5, 0.6],
            [4.5, 1.0],
            [3.9, 1.0],
        ],
    ];
    let start = Pose::new(-0.5, 0.0, 0.0);
    let a = line(start, Direction::Forward, 4.0);
    let b = rotation(a.end, 1.4);
    let c = line(b.end, Direction::Backward, 0.2);
    let pieces = [(a, [0.0, 0.0]), (b, [0.0, 0.0]), (c, [0.0, 0.0])];
    let disc_clear = dense(&pieces).iter().all(|p| {
        obstacles
            .iter()
            .all(|poly| distance_to_polygon([p.x, p.y], poly) >= radius)
    });
    assert!(disc_clear, "the test path's disc touches an obstacle");
    let prints = footprints(start, &pieces, &stepping()).unwrap();
    for (i, f) in prints.iter().enumerate() {
        for (k, poly) in obstacles.iter().enumerate() {
            assert!(
                !sole.overlaps_polygon(f, poly),
                "footprint {i} overlaps obstacle {k}"
            );
        }
    }
    // The same path shifted 0.2 m towards the upper box does put soles in it: the test can fail.
    let shifted: Vec<_> = prints
        .iter()
        .map(|f| Footprint { y: f.y + 0.2, ..*f })
        .collect();
    assert!(
        shifted
            .iter()
            .any(|f| sole.overlaps_polygon(f, &obstacles[0]))
    );
}

fn distance_to_polygon(p: [f64; 2], poly: &[[f64; 2]]) -> f64 {
    (0..poly.len())
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            let (ux, uy) = (b[0] - a[0], b[1] - a[1]);
            let t =
                (((p[0] - a[0]) * ux + (p[1] - a[1]) * uy) / (ux * ux + uy * uy)).clamp(0.0, 1.0);
            (p[0] - a[0] - t * ux).hypot(p[1] - a[1] - t * uy)
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn sole_overlap_tests_tell_inside_crossing_touching_and_apart() {
    let sole = Sole {
        length: 0.2,
        width: 0.1,
    };
    let at = |x: f64, y: f64, theta: f64| Footprint {
        foot: Foot::Left,
        x,
        y,
        theta,
    };
    let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    assert!(sole.overlaps_polygon(&at(0.5, 0.5, 0.3), &square)); // inside
    assert!(sole.overlaps_polygon(&at(1.05, 0.5, 0.0), &square)); // crossing an edge
    assert!(!sole.overlaps_polygon(&at(1.1, 0.5, 0.0), &square)); // touching from outside
    assert!(!sole.overlaps_polygon(&at(1.3, 0.5, 0.7), &square)); // apart
    let tiny = [[0.49, 0.49], [0.51, 0.49], [0.51, 0.51]];
    assert!(sole.overlaps_polygon(&at(0.5, 0.5, 1.0), &tiny)); // polygon inside the sole
    // concave U whose notch holds the sole without touching
    let u = [
        [0.0, 0.0],
        [1.0, 0.0],
        [1.0, 1.0],
        [0.7, 1.0],
        [0.7, 0.3],
        [0.3, 0.3],
        [0.3, 1.0],
        [0.0, 1.0],
    ];
    assert!(!sole.overlaps_polygon(&at(0.5, 0.65, PI / 2.0), &u));
    assert!(sole.overlaps_polygon(&at(0.5, 0.35, PI / 2.0), &u));
    // clockwise polygons work the same
    let cw: Vec<_> = square.iter().rev().copied().collect();
    assert!(sole.overlaps_polygon(&at(1.05, 0.5, 0.0), &cw));
    assert!(sole.overlaps_sole(&at(0.0, 0.0, 0.0), &at(0.0, 0.09, 0.0)));
    assert!(!sole.overlaps_sole(&at(0.0, 0.0, 0.0), &at(0.0, 0.11, 0.0)));
}

#[test]
fn bad_input_is_named() {
    let start = Pose::new(0.0, 0.0, 0.0);
    let a = line(start, Direction::Forward, 1.0);
    let b = line(Pose::new(1.0, 0.01, 0.0), Direction::Forward, 1.0);
    let err = footprints(start, &[(a, [0.0; 2]), (b, [0.0; 2])], &stepping()).unwrap_err();
    assert!(
        matches!(err, FootprintError::Discontinuous { index: 1, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("segment 1"), "{err}");
    let bad = Stepping {
        step_length: 0.0,
        ..stepping()
    };
    let err = footprints(start, &[(a, [0.0; 2])], &bad).unwrap_err();
    assert!(err.to_string().contains("step_length"), "{err}");
    let nan = Segment {
        length: f64::NAN,
        ..a
    };
    assert!(matches!(
        footprints(start, &[(nan, [0.0; 2])], &stepping()),
        Err(FootprintError::NotFinite { index: 0 })
    ));
}

#[test]
fn a_path_needing_more_than_the_most_footprints_is_refused_before_they_are_made() {
    let start = Pose::new(0.0, 0.0, 0.0);
    let fine = Stepping {
        step_length: 0.05,
        ..stepping()
    };
    // 4999 m at 5 cm: 99 980 steps, their closing footprint and the first pair fit.
    let fits = line(start, Direction::Forward, 4999.0);
    let prints = footprints(start, &[(fits, [0.0; 2])], &fine).unwrap();
    assert!(prints.len() <= MAX_FOOTPRINTS && prints.len() > 99_000);
    // Two runs of 2600 m: the second one no longer fits.
    let there = line(start, Direction::Forward, 2600.0);
    let back = line(there.end, Direction::Backward, 2600.0);
    let err = footprints(start, &[(there, [0.0; 2]), (back, [0.0; 2])], &fine).unwrap_err();
    assert_eq!(
        err,
        FootprintError::TooMany {
            length: 5200.0,
            step_length: 0.05
        }
    );
    assert_eq!(
        err.to_string(),
        "the path needs more than 100000 footprints (5200.0 m at a step length of 0.05 m)"
    );
}

#[test]
fn an_empty_path_is_one_double_support_pair_and_footprints_serialise_with_foot_names() {
    let start = Pose::new(1.0, 2.0, PI / 2.0);
    let prints = footprints(start, &[], &stepping()).unwrap();
    assert_eq!(prints.len(), 2);
    assert!((prints[0].x - (1.0 - 0.095)).abs() < 1e-12 && (prints[1].x - 1.095).abs() < 1e-12);
    let json = serde_json::to_string(&prints[0]).unwrap();
    assert!(json.contains(r#""foot":"left""#), "{json}");
    let back: Footprint = serde_json::from_str(&json).unwrap();
    assert_eq!(back, prints[0]);
}
