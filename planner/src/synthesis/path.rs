//! The result of a synthesis query: a world-frame path made of primitives.

use super::{Direction, Kind, Sample, Segment, primitive::bearing};

/// How good a returned path is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Optimality {
    /// The path is the exact optimum of the query (within floating-point rounding).
    Optimal,
    /// No optimal path exists within the sensor range (the wedge behind the landmark,
    /// PLANNER.md §3 W9, or an optimum that would pass closer than `r_min`): the path keeps
    /// r ≥ `r_min` and costs at most `excess_bound` more than any feasible path.
    EpsilonOptimal {
        /// The minimum range used, metres.
        r_min: f64,
        /// Cost of this path minus a lower bound of every feasible path's cost (the
        /// infimum without range limits), metres.
        excess_bound: f64,
    },
}

/// A world-frame path: consecutive segments sharing their junction poses, from the query's
/// start pose to its goal pose.
#[derive(Clone, Debug)]
pub struct Path {
    pub(crate) segments: Vec<Segment>,
    pub(crate) landmark: [f64; 2],
    pub(crate) start: super::Pose,
    pub(crate) optimality: Optimality,
}

impl Path {
    /// Σ length × (Q if backward else 1), metres.
    pub fn cost(&self) -> f64 {
        self.segments.iter().map(|s| s.cost).sum()
    }

    /// Total distance travelled, metres.
    pub fn length(&self) -> f64 {
        self.segments.iter().map(|s| s.length).sum()
    }

    /// The word, symbols separated by spaces, e.g. `"L S+ R S- L"`; rotations appear only
    /// where the heading changes. Empty when start and goal poses coincide.
    pub fn word(&self) -> String {
        let symbols: Vec<&str> = self.segments.iter().map(Segment::symbol).collect();
        symbols.join(" ")
    }

    /// The segments, in travel order.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// The landmark the path keeps in view, world (x, y), metres.
    pub fn landmark(&self) -> [f64; 2] {
        self.landmark
    }

    /// Whether the path is optimal or ε-optimal.
    pub fn optimality(&self) -> Optimality {
        self.optimality
    }

    /// Exact samples along the path: both end points included, consecutive samples at most
    /// `max_ds` metres of travel and `max_dtheta` radians of heading change apart (along
    /// spirals too, whose heading turns with the polar angle); junction poses appear once.
    /// Each sample's φ is computed from its pose.
    pub fn sample(&self, max_ds: f64, max_dtheta: f64) -> Vec<Sample> {
        let mut out = Vec::new();
        let push = |out: &mut Vec<Sample>, pose: super::Pose, dir: i8| {
            out.push(Sample {
                x: pose.x,
                y: pose.y,
                theta: pose.theta,
                phi: bearing(pose, self.landmark),
                dir,
            });
        };
        match self.segments.first() {
            Some(first) => push(&mut out, first.start, first.direction.as_i8()),
            None => push(&mut out, self.start, 0),
        }
        for segment in &self.segments {
            let by_length = segment.length / max_ds;
            let by_turn = match segment.kind {
                Kind::Rotate => segment.turn().abs() / max_dtheta,
                _ => segment.length * segment.max_curvature(self.landmark) / max_dtheta,
            };
            let n = by_length.max(by_turn).ceil().max(1.0) as usize;
            let dir = match segment.kind {
                Kind::Rotate => Direction::InPlace.as_i8(),
                _ => segment.direction.as_i8(),
            };
            for i in 1..=n {
                push(
                    &mut out,
                    segment.pose_at(i as f64 / n as f64, self.landmark),
                    dir,
                );
            }
        }
        out
    }
}
