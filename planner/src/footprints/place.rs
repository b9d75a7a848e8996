//! Placing the feet along one run.

use super::runs::Run;
use super::{Foot, Footprint, Stepping};
use crate::synthesis::{Pose, wrap};

/// Relative slack on the step limits (rounding of the arc positions).
const SLACK: f64 = 1e-9;
/// Most refinements of a run's step count before its last candidate is kept.
const MAX_REFINEMENTS: usize = 64;

/// The footprint of `foot` beside `pose`, `width`/2 across its heading, aligned with it.
pub fn beside(pose: Pose, foot: Foot, width: f64) -> Footprint {
    let offset = 0.5 * width * foot.side();
    let (s, c) = pose.theta.sin_cos();
    Footprint {
        foot,
        x: pose.x - offset * s,
        y: pose.y + offset * c,
        theta: pose.theta,
    }
}

/// Both feet side by side at `pose`, left first: a double-support pair.
pub fn pair(pose: Pose, width: f64) -> [Footprint; 2] {
    [
        beside(pose, Foot::Left, width),
        beside(pose, Foot::Right, width),
    ]
}

/// Appends the steps of `run` to `out` (which ends with a double-support pair), ending with
/// a double-support pair at the run's end. Appends nothing and returns false when `out` would
/// hold more than `limit` footprints.
pub fn run(run: &Run, stepping: &Stepping, limit: usize, out: &mut Vec<Footprint>) -> bool {
    // The steps of a run and its closing footprint, checked before they are made.
    let fits = |n: usize, out: &Vec<Footprint>| n < limit.saturating_sub(out.len());
    let first = out.last().map_or(Foot::Left, |f| f.foot.other());
    let stance = *out.last().expect("footprints start with a pair");
    match run {
        Run::Rotate { start, turn } => {
            let n = steps_for(turn.abs(), stepping.max_turn);
            if !fits(n, out) {
                return false;
            }
            let poses = (1..=n).map(|i| Pose {
                theta: wrap(start.theta + turn * i as f64 / n as f64),
                ..*start
            });
            out.extend(walk(poses, first, stepping.step_width));
        }
        Run::Moving { pieces, length, .. } => {
            let turn: f64 = pieces.iter().map(|(s, _)| s.turn().abs()).sum();
            let mut n =
                steps_for(*length, stepping.step_length).max(steps_for(turn, stepping.max_turn));
            let mut candidate = Vec::new();
            for _ in 0..MAX_REFINEMENTS {
                if !fits(n, out) {
                    return false;
                }
                let poses = (1..=n).map(|i| pose_along(pieces, *length * i as f64 / n as f64));
                candidate = walk(poses, first, stepping.step_width);
                if within_limits(&stance, &candidate, stepping) {
                    break;
                }
                n += n.div_ceil(4);
            }
            out.extend(candidate);
        }
    }
    true
}

/// Steps of at most `limit` over `amount` (at least one).
fn steps_for(amount: f64, limit: f64) -> usize {
    ((amount / limit) * (1.0 - SLACK)).ceil().max(1.0) as usize
}

/// Alternate feet beside `poses`, starting with `first`, then the other foot beside the last
/// pose (the closing double support).
fn walk(poses: impl Iterator<Item = Pose>, first: Foot, width: f64) -> Vec<Footprint> {
    let mut foot = first;
    let mut steps = Vec::new();
    let mut last = None;
    for pose in poses {
        steps.push(beside(pose, foot, width));
        foot = foot.other();
        last = Some(pose);
    }
    if let Some(pose) = last {
        steps.push(beside(pose, foot, width));
    }
    steps
}

/// Whether every step of `steps` (after `stance`) is within the forward and turn limits.
fn within_limits(stance: &Footprint, steps: &[Footprint], stepping: &Stepping) -> bool {
    let mut previous = stance;
    for step in steps {
        let [dx, _, dtheta] = step.relative_to(previous);
        if dx.abs() > stepping.step_length * (1.0 + SLACK)
            || dtheta.abs() > stepping.max_turn * (1.0 + SLACK)
        {
            return false;
        }
        previous = step;
    }
    true
}

/// The pose at arc length `s` (metres) along the run's `pieces`.
fn pose_along(pieces: &[(crate::synthesis::Segment, [f64; 2])], s: f64) -> Pose {
    let mut left = s;
    for (segment, landmark) in pieces {
        if left <= segment.length {
            return segment.pose_at(left / segment.length, *landmark);
        }
        left -= segment.length;
    }
    pieces
        .last()
        .map(|(segment, _)| segment.end)
        .expect("a moving run has pieces")
}
