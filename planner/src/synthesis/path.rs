//! The result of a synthesis query: a world-frame path made of primitives.

use super::{Direction, Kind, Sample, Segment, primitive::bearing};

/// How good a returned path is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Optimality {
    /// The path is the exact optimum of the query (within floating-point rounding).
    Optimal,
    /// No optimal path exists within the sensor range (the wedge behind the landmark, W9 of
    /// `docs/synthesis.md` §3, or an optimum that would pass closer than `r_min`): the path
    /// keeps r ≥ `r_min` and costs at most `excess_bound` more than any feasible path.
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

    /// The query's start pose (where the path begins, also when it has no segment).
    pub fn start(&self) -> super::Pose {
        self.start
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
    /// spirals too, whose heading turns at sin|φ| / r per metre: their steps shrink towards the
    /// landmark, so the count grows only with the logarithm of the radius ratio); junction
    /// poses appear once. Each sample's φ is computed from its pose.
    ///
    /// # Panics
    /// If `max_ds` or `max_dtheta` is not positive and finite.
    pub fn sample(&self, max_ds: f64, max_dtheta: f64) -> Vec<Sample> {
        assert!(
            max_ds > 0.0 && max_ds.is_finite() && max_dtheta > 0.0 && max_dtheta.is_finite(),
            "Path::sample: max_ds and max_dtheta must be positive and finite, got {max_ds} and {max_dtheta}"
        );
        let mut out = Vec::new();
        let landmark = self.landmark;
        let mut push = |pose: super::Pose, dir: i8| {
            out.push(Sample {
                x: pose.x,
                y: pose.y,
                theta: pose.theta,
                phi: bearing(pose, landmark),
                dir,
            });
        };
        match self.segments.first() {
            Some(first) => push(first.start, first.direction.as_i8()),
            None => push(self.start, 0),
        }
        for segment in &self.segments {
            let dir = match segment.kind {
                Kind::Rotate => Direction::InPlace.as_i8(),
                _ => segment.direction.as_i8(),
            };
            let fractions = match segment.kind {
                Kind::Rotate => uniform(segment.turn().abs() / max_dtheta),
                Kind::Line => uniform(segment.length / max_ds),
                Kind::Spiral(_) => spiral_fractions(segment, landmark, max_ds, max_dtheta),
            };
            for u in fractions {
                push(segment.pose_at(u, landmark), dir);
            }
        }
        out
    }
}

/// Fractions 1/n, 2/n, …, 1 with n = ⌈steps⌉ ≥ 1.
fn uniform(steps: f64) -> Vec<f64> {
    let n = steps.ceil().max(1.0) as usize;
    (1..=n).map(|i| i as f64 / n as f64).collect()
}

/// Fractions of a spiral's length at which successive samples are at most `max_ds` apart
/// and turn by at most `max_dtheta`: with r(s) = r₀ − d s cos φ, a step h from radius r turns
/// by tan φ · |ln(r_end / r)| ≤ sin|φ| h / min(r, r_end), so forward steps (r shrinking) use
/// h ≤ Δθ r / (sin|φ| + Δθ cos φ) and backward steps h ≤ Δθ r / sin|φ|. The last one is 1.
fn spiral_fractions(
    segment: &Segment,
    landmark: [f64; 2],
    max_ds: f64,
    max_dtheta: f64,
) -> Vec<f64> {
    let phi = bearing(segment.start, landmark);
    let (sin, cos) = (phi.sin().abs().max(f64::MIN_POSITIVE), phi.cos());
    let r0 = (segment.start.x - landmark[0]).hypot(segment.start.y - landmark[1]);
    let d = segment.direction.as_f64();
    let mut fractions = Vec::new();
    let mut s = 0.0;
    loop {
        let r = r0 - d * s * cos;
        let by_turn = if d > 0.0 {
            max_dtheta * r / (sin + max_dtheta * cos)
        } else {
            max_dtheta * r / sin
        };
        s += max_ds.min(by_turn);
        if s >= segment.length * (1.0 - 1e-12) {
            fractions.push(1.0);
            return fractions;
        }
        fractions.push(s / segment.length);
    }
}
