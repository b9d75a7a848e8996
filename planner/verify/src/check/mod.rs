//! An independent path checker: verifies a sampled path of the reduced model against the
//! query it answers, sharing no code with the planner (`vigil_planner::synthesis`) that made it.
//!
//! A path is given as samples, rows `[x, y, θ, φ, dir]` in the world frame (metres,
//! radians; θ counter-clockwise from world x; φ the landmark's bearing in the robot frame,
//! counter-clockwise from the heading, `docs/synthesis.md` §1; dir = +1 forward, −1 backward,
//! 0 rotating in place), dense enough that successive samples are at most
//! [`Expectation::max_ds`] apart and turn by at most [`Expectation::max_dtheta`]. Each step
//! between successive samples is either a rotation in place (no displacement) or a motion
//! along the heading, forward or backward. The checker recomputes everything from x, y, θ:
//! - **nonholonomic constraint**: a moving step's chord lies between the two end headings (as
//!   every convex arc's chord does), i.e. its angle to their mean is at most half their
//!   difference — exactly parallel to the heading on a straight line; the lateral excess
//!   must stay below the position tolerance;
//! - **direction**: the motion (forward or backward along the heading) matches the dir of one
//!   end of the step, and a rotation in place has dir 0 at one end;
//! - **bearing**: φ recomputed from (x, y, θ) and the landmark equals the reported φ and lies
//!   in [φ−, φ+], both within the bearing tolerance;
//! - **range**: the distance to the landmark stays within [r_min, r_max] when given;
//! - **continuity**: no step longer than max_ds or turning more than max_dtheta;
//! - **ends**: the first sample is the start pose and the last one the goal pose;
//! - **cost**: the length of each moving step, from its chord c and turn Δθ as
//!   c·(Δθ/2)/sin(Δθ/2) (exact on lines and circles), times Q when backward.

use std::f64::consts::{PI, TAU};

/// What a sampled path must satisfy: the query and the sampling density (world frame,
/// metres, radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Expectation {
    /// Start pose (x, y, θ).
    pub start: [f64; 3],
    /// Goal pose (x, y, θ).
    pub goal: [f64; 3],
    /// Landmark position (x, y).
    pub landmark: [f64; 2],
    /// Lower bearing limit φ− (radians).
    pub fov_min: f64,
    /// Upper bearing limit φ+ (radians).
    pub fov_max: f64,
    /// Backward penalty Q ≥ 1.
    pub q: f64,
    /// Sensor's minimum distance to the landmark (metres), if any.
    pub r_min: Option<f64>,
    /// Sensor's maximum distance to the landmark (metres), if any.
    pub r_max: Option<f64>,
    /// Largest allowed distance between successive samples (metres).
    pub max_ds: f64,
    /// Largest allowed heading change between successive samples (radians).
    pub max_dtheta: f64,
    /// Tolerances of the tests.
    pub tolerance: Tolerance,
}

/// Tolerances of [`check`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    /// On positions: ends, lateral drift, range, sampling distance (metres).
    pub position: f64,
    /// On headings: ends and sampling turn (radians).
    pub heading: f64,
    /// On bearings: agreement with the recomputed value and the FOV limits (radians).
    pub bearing: f64,
}

impl Default for Tolerance {
    /// 1e-9 on everything.
    fn default() -> Tolerance {
        Tolerance {
            position: 1e-9,
            heading: 1e-9,
            bearing: 1e-9,
        }
    }
}

/// One failed test, with the index of the sample (or of the step from that sample to the
/// next) where it happens.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Violation {
    /// Fewer than one sample.
    Empty,
    /// A sample's dir is not −1, 0 or +1.
    BadDirection { index: usize, dir: f64 },
    /// A sample holds a non-finite number.
    NotFinite { index: usize },
    /// The reported bearing differs from the one recomputed from (x, y, θ).
    BearingMismatch {
        index: usize,
        reported: f64,
        recomputed: f64,
    },
    /// The (recomputed) bearing is outside [φ−, φ+].
    BearingOutsideFov { index: usize, phi: f64 },
    /// The distance to the landmark is outside [r_min, r_max].
    OutOfRange { index: usize, distance: f64 },
    /// The step moves sideways: its chord leaves the cone of the end headings by `lateral`
    /// metres.
    Sideways { index: usize, lateral: f64 },
    /// The step's motion (+1 forward, −1 backward, 0 rotation in place) matches neither
    /// end's dir.
    WrongDirection {
        index: usize,
        motion: i8,
        dirs: [f64; 2],
    },
    /// The step moves farther than max_ds.
    PositionJump { index: usize, distance: f64 },
    /// The step turns more than max_dtheta.
    HeadingJump { index: usize, turn: f64 },
    /// The first sample is not the start pose.
    StartMissed { distance: f64, heading_error: f64 },
    /// The last sample is not the goal pose.
    GoalMissed { distance: f64, heading_error: f64 },
}

/// The checker's verdict: violations (empty when the path is valid) and the cost and length
/// recomputed from the samples (metres).
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    /// Every failed test, in sample order (the end tests last).
    pub violations: Vec<Violation>,
    /// Forward length + Q × backward length.
    pub cost: f64,
    /// Total length travelled.
    pub length: f64,
}

impl Report {
    /// Whether no test failed.
    pub fn is_valid(&self) -> bool {
        self.violations.is_empty()
    }
}

/// Checks the sampled path `samples` (rows x, y, θ, φ, dir; see the module docs) against
/// `expected`.
pub fn check(samples: &[[f64; 5]], expected: &Expectation) -> Report {
    let tol = expected.tolerance;
    let mut violations = Vec::new();
    let (Some(first), Some(last)) = (samples.first(), samples.last()) else {
        return Report {
            violations: vec![Violation::Empty],
            cost: 0.0,
            length: 0.0,
        };
    };
    for (index, sample) in samples.iter().enumerate() {
        check_sample(index, sample, expected, &mut violations);
    }
    let (mut cost, mut length) = (0.0, 0.0);
    for (index, pair) in samples.windows(2).enumerate() {
        let (a, b) = (&pair[0], &pair[1]);
        let delta = [b[0] - a[0], b[1] - a[1]];
        let distance = delta[0].hypot(delta[1]);
        let turn = wrap(b[2] - a[2]);
        if distance > expected.max_ds + tol.position {
            violations.push(Violation::PositionJump { index, distance });
        }
        if turn.abs() > expected.max_dtheta + tol.heading {
            violations.push(Violation::HeadingJump { index, turn });
        }
        let dirs = [a[4], b[4]];
        if distance <= tol.position {
            if turn.abs() > tol.heading && dirs[0] != 0.0 && dirs[1] != 0.0 {
                violations.push(Violation::WrongDirection {
                    index,
                    motion: 0,
                    dirs,
                });
            }
            continue;
        }
        let mean_heading = a[2] + 0.5 * turn;
        let chord_angle = delta[1].atan2(delta[0]);
        let forward_error = wrap(chord_angle - mean_heading).abs();
        let backward_error = wrap(chord_angle - mean_heading - PI).abs();
        let (motion, error) = if forward_error <= backward_error {
            (1_i8, forward_error)
        } else {
            (-1_i8, backward_error)
        };
        let lateral = distance * (error - 0.5 * turn.abs()).max(0.0).sin();
        if lateral > tol.position {
            violations.push(Violation::Sideways { index, lateral });
        }
        if !dirs.contains(&f64::from(motion)) {
            violations.push(Violation::WrongDirection {
                index,
                motion,
                dirs,
            });
        }
        let half = 0.5 * turn.abs();
        let arc = if half > 1e-8 {
            distance * half / half.sin()
        } else {
            distance
        };
        length += arc;
        cost += if motion < 0 { expected.q * arc } else { arc };
    }
    for (sample, pose, start) in [
        (first, &expected.start, true),
        (last, &expected.goal, false),
    ] {
        let distance = (sample[0] - pose[0]).hypot(sample[1] - pose[1]);
        let heading_error = wrap(sample[2] - pose[2]).abs();
        if distance > tol.position || heading_error > tol.heading {
            violations.push(if start {
                Violation::StartMissed {
                    distance,
                    heading_error,
                }
            } else {
                Violation::GoalMissed {
                    distance,
                    heading_error,
                }
            });
        }
    }
    Report {
        violations,
        cost,
        length,
    }
}

/// The per-sample tests: finiteness, dir, bearing, range.
fn check_sample(index: usize, sample: &[f64; 5], expected: &Expectation, out: &mut Vec<Violation>) {
    let tol = expected.tolerance;
    if sample.iter().any(|v| !v.is_finite()) {
        out.push(Violation::NotFinite { index });
        return;
    }
    let dir = sample[4];
    if dir != -1.0 && dir != 0.0 && dir != 1.0 {
        out.push(Violation::BadDirection { index, dir });
    }
    let to_landmark = [
        expected.landmark[0] - sample[0],
        expected.landmark[1] - sample[1],
    ];
    let distance = to_landmark[0].hypot(to_landmark[1]);
    let recomputed = wrap(to_landmark[1].atan2(to_landmark[0]) - sample[2]);
    if wrap(sample[3] - recomputed).abs() > tol.bearing {
        out.push(Violation::BearingMismatch {
            index,
            reported: sample[3],
            recomputed,
        });
    }
    if recomputed < expected.fov_min - tol.bearing || recomputed > expected.fov_max + tol.bearing {
        out.push(Violation::BearingOutsideFov {
            index,
            phi: recomputed,
        });
    }
    let too_close = expected.r_min.is_some_and(|r| distance < r - tol.position);
    let too_far = expected.r_max.is_some_and(|r| distance > r + tol.position);
    if too_close || too_far {
        out.push(Violation::OutOfRange { index, distance });
    }
}

/// `angle` wrapped to (−π, π].
fn wrap(angle: f64) -> f64 {
    let wrapped = angle.rem_euclid(TAU);
    if wrapped > PI { wrapped - TAU } else { wrapped }
}

#[cfg(test)]
mod tests;
