//! The runs of a path: maximal stretches driven in one direction with a continuous heading,
//! and rotations in place (between which the robot stops in double support).

use super::FootprintError;
use crate::synthesis::{Direction, Kind, Pose, Segment, wrap};

/// Largest junction gap between consecutive segments, metres (and radians for headings).
const JOIN_TOLERANCE: f64 = 1e-6;
/// Segments shorter than this (metres, or radians for rotations) carry no step.
const NEGLIGIBLE: f64 = 1e-9;

/// One run of a path.
#[derive(Clone, Debug, PartialEq)]
pub enum Run {
    /// Lines and spirals driven in `direction` (forward or backward), each with its landmark.
    Moving {
        direction: Direction,
        pieces: Vec<(Segment, [f64; 2])>,
        /// Total distance travelled, metres.
        length: f64,
    },
    /// A rotation in place at `start` by the signed angle `turn` (radians, counter-clockwise
    /// positive, summed over consecutive rotation segments, not wrapped).
    Rotate { start: Pose, turn: f64 },
}

impl Run {
    /// Distance travelled, metres (0 for a rotation in place).
    pub fn length(&self) -> f64 {
        match self {
            Run::Moving { length, .. } => *length,
            Run::Rotate { .. } => 0.0,
        }
    }
}

/// Splits `pieces` into runs, checking that each segment starts where the previous one (or
/// `start`) ends.
pub fn split(start: Pose, pieces: &[(Segment, [f64; 2])]) -> Result<Vec<Run>, FootprintError> {
    let mut runs: Vec<Run> = Vec::new();
    let mut at = start;
    for (index, (segment, landmark)) in pieces.iter().enumerate() {
        let numbers = [
            segment.start.x,
            segment.start.y,
            segment.start.theta,
            segment.end.x,
            segment.end.y,
            segment.end.theta,
            segment.length,
        ];
        if numbers.iter().any(|v| !v.is_finite()) {
            return Err(FootprintError::NotFinite { index });
        }
        let gap = (segment.start.x - at.x).hypot(segment.start.y - at.y);
        let turn = wrap(segment.start.theta - at.theta).abs();
        if gap > JOIN_TOLERANCE || turn > JOIN_TOLERANCE {
            return Err(FootprintError::Discontinuous { index, gap, turn });
        }
        at = segment.end;
        match (segment.kind, segment.direction) {
            (Kind::Rotate, _) | (_, Direction::InPlace) => {
                let turn = segment.turn();
                if turn.abs() <= NEGLIGIBLE {
                    continue;
                }
                if let Some(Run::Rotate { turn: total, .. }) = runs.last_mut() {
                    *total += turn;
                } else {
                    runs.push(Run::Rotate {
                        start: segment.start,
                        turn,
                    });
                }
            }
            (_, direction) => {
                if segment.length <= NEGLIGIBLE {
                    continue;
                }
                match runs.last_mut() {
                    Some(Run::Moving {
                        direction: d,
                        pieces,
                        length,
                    }) if *d == direction => {
                        pieces.push((*segment, *landmark));
                        *length += segment.length;
                    }
                    _ => runs.push(Run::Moving {
                        direction,
                        pieces: vec![(*segment, *landmark)],
                        length: segment.length,
                    }),
                }
            }
        }
    }
    Ok(runs)
}
