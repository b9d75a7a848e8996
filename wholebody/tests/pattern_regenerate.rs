//! `PatternGenerator::regenerate`: a walk continued mid-way onto moved footprints (the plan
//! re-anchored on where the robot really is). Checked against the generator itself: the same
//! footprints give the same walk; moved ones keep the past, keep the CoM continuous, keep the ZMP
//! in the support polygon (independent hull oracle) and converge to the walk generated from
//! scratch on the moved footprints.

mod pattern_common;

use pattern_common::{generator, named_walks, oracle_margin, straight_walk};
use vigil_wholebody::pattern::{Footstep, Pattern, PatternError, PhaseKind};

/// The first sample of the double-support phase after footprint `step` is reached.
fn double_after(pattern: &Pattern, step: usize) -> usize {
    pattern
        .phases
        .iter()
        .find(|p| matches!(p.kind, PhaseKind::Double { step: s } if s == step))
        .map(|p| p.start)
        .expect("the walk has that step")
}

/// The footprints after `from_step` moved by a planar drift correction (x, y, turn about the
/// origin).
fn moved(steps: &[Footstep], from_step: usize, d: (f64, f64, f64)) -> Vec<Footstep> {
    let (s, c) = d.2.sin_cos();
    steps
        .iter()
        .enumerate()
        .map(|(i, f)| {
            if i <= from_step {
                *f
            } else {
                Footstep::new(
                    f.foot,
                    d.0 + c * f.x - s * f.y,
                    d.1 + s * f.x + c * f.y,
                    f.theta + d.2,
                )
            }
        })
        .collect()
}

fn max_diff(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    a.iter()
        .zip(b)
        .flat_map(|(p, q)| (0..3).map(move |i| (p[i] - q[i]).abs()))
        .fold(0.0, f64::max)
}

#[test]
fn the_same_footprints_continue_the_same_walk() {
    let g = generator();
    for (name, steps) in named_walks() {
        let old = g.generate(&steps).unwrap();
        for from in [0, 1, old.len() / 3, old.len() / 2, old.len() - 1] {
            let again = g.regenerate(&old, from, &steps).unwrap();
            let d = max_diff(&again.com, &old.com)
                .max(max_diff(&again.com_velocity, &old.com_velocity))
                .max(max_diff(&again.com_acceleration, &old.com_acceleration));
            assert!(d < 1e-12, "{name} from {from}: CoM differs by {d:e}");
            assert_eq!(again.left_foot, old.left_foot, "{name} from {from}");
            assert_eq!(again.support, old.support, "{name} from {from}");
        }
    }
}

#[test]
fn moved_footprints_keep_the_past_and_a_continuous_com() {
    let g = generator();
    let steps = straight_walk();
    let old = g.generate(&steps).unwrap();
    let from = double_after(&old, 6);
    let new_steps = moved(&steps, 7, (-0.04, 0.03, 0.02));
    let new = g.regenerate(&old, from, &new_steps).unwrap();
    assert_eq!(new.footsteps, new_steps);
    assert!(max_diff(&new.com[..=from], &old.com[..=from]) < 1e-15);
    // and the future moved: the last footprints by about 0.1 m (the 0.02 rad turn is about
    // the origin, 3.8 m behind them)
    let moved_by = max_diff(&new.com[from..], &old.com[from..]);
    assert!((0.05..0.15).contains(&moved_by), "{moved_by}");
    // the CoM's acceleration is continuous across `from` (one sample's jerk apart)
    let period = old.sample_period;
    for k in from..from + 3 {
        for axis in 0..2 {
            let step = new.com_acceleration[k + 1][axis] - new.com_acceleration[k][axis];
            assert!((step - new.com_jerk[k][axis] * period).abs() < 1e-12);
        }
    }
    let jump = (new.com_jerk[from][0] - old.com_jerk[from][0])
        .hypot(new.com_jerk[from][1] - old.com_jerk[from][1]);
    let largest = old
        .com_jerk
        .iter()
        .map(|j| j[0].hypot(j[1]))
        .fold(0.0, f64::max);
    assert!(
        jump < 0.5 * largest,
        "jerk jump {jump} vs largest {largest}"
    );
    // the swing feet go to the moved footprints
    let last = new.len() - 1;
    let end = &new_steps[new_steps.len() - 1];
    let foot = if end.foot == vigil_wholebody::pattern::Foot::Left {
        new.left_foot[last]
    } else {
        new.right_foot[last]
    };
    assert!((foot.position[0] - end.x).abs() < 1e-12 && (foot.position[1] - end.y).abs() < 1e-12);
}

#[test]
fn a_continued_walk_stays_balanced_and_joins_the_walk_generated_from_scratch() {
    let g = generator();
    for (name, steps) in named_walks() {
        let old = g.generate(&steps).unwrap();
        let step = steps.len() / 2;
        let from = double_after(&old, step);
        let new_steps = moved(&steps, step + 1, (0.03, -0.03, -0.03));
        let new = match g.regenerate(&old, from, &new_steps) {
            Ok(p) => p,
            Err(e) => panic!("{name}: {e}"),
        };
        let fresh = g.generate(&new_steps).unwrap();
        let sole = g.params().sole;
        let worst = (0..new.len())
            .map(|k| oracle_margin(&new, k, &sole))
            .fold(f64::INFINITY, f64::min);
        assert!(
            worst > 0.0,
            "{name}: ZMP {worst} m outside the support polygon"
        );
        // the history's effect decays: 2 s after `from` the two walks agree to 1 mm
        let later = from + (2.0 / old.sample_period) as usize;
        let d = max_diff(&new.com[later..], &fresh.com[later..]);
        assert!(
            d < 1e-3,
            "{name}: {d} m from the walk generated from scratch"
        );
        // and the tracking is as good as a walk generated from scratch
        assert!(
            new.max_tracking_error() < 1.5 * fresh.max_tracking_error() + 1e-3,
            "{name}"
        );
    }
}

#[test]
fn footprints_in_use_and_other_walks_are_refused() {
    let g = generator();
    let steps = straight_walk();
    let old = g.generate(&steps).unwrap();
    let from = double_after(&old, 6);
    let err = g
        .regenerate(&old, from, &moved(&steps, 5, (0.01, 0.0, 0.0)))
        .unwrap_err();
    assert!(matches!(err, PatternError::Regenerate { .. }));
    assert!(
        err.to_string().contains("footprint 6 is already in use"),
        "{err}"
    );
    let err = g
        .regenerate(&old, from, &steps[..steps.len() - 1])
        .unwrap_err();
    assert!(
        err.to_string().contains("footprints for a walk of"),
        "{err}"
    );
    let err = g.regenerate(&old, old.len(), &steps).unwrap_err();
    assert!(matches!(err, PatternError::Regenerate { .. }));
    // a moved footprint out of reach is refused as generate refuses it
    let far = moved(&steps, 7, (0.5, 0.0, 0.0));
    assert!(g.regenerate(&old, from, &far).is_err());
}
