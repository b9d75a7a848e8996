//! The motion primitives of the synthesis (`docs/synthesis.md` §2): logarithmic spirals S±, straight
//! lines L and rotations in place R, each driven forward or backward, with exact length,
//! cost and sampling.
//!
//! Continuity rules: consecutive segments share their junction position exactly and their
//! heading to within 1e-9 rad (rounding at tangent junctions, where lines meet spirals with
//! the same heading); any other heading change is an explicit [`Kind::Rotate`] segment,
//! and the bearing φ stays inside the field of view during it (the rotation sweeps the FOV
//! interval directly, never the long way round).

use super::{Pose, line, spiral};

/// Which FOV bound a spiral keeps the landmark on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Sign {
    /// φ ≡ φ+ (`Fov::max`): the landmark held at the left bound.
    Plus,
    /// φ ≡ φ− (`Fov::min`): the landmark held at the right bound.
    Minus,
}

impl Sign {
    /// The other sign (what a mirror image of the plane does to a spiral).
    pub fn flipped(self) -> Sign {
        match self {
            Sign::Plus => Sign::Minus,
            Sign::Minus => Sign::Plus,
        }
    }
}

/// What a segment is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Kind {
    /// A logarithmic spiral about the landmark keeping φ at one FOV bound.
    Spiral(Sign),
    /// A straight line (ω = 0).
    Line,
    /// A rotation in place (no translation).
    Rotate,
}

/// How a segment is driven.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Direction {
    /// v > 0: the distance to the landmark decreases.
    Forward,
    /// v < 0: the distance to the landmark increases; costs Q per metre.
    Backward,
    /// No translation (rotations).
    InPlace,
}

impl Direction {
    /// +1 forward, −1 backward, 0 in place.
    pub fn as_i8(self) -> i8 {
        match self {
            Direction::Forward => 1,
            Direction::Backward => -1,
            Direction::InPlace => 0,
        }
    }

    /// The travel direction as a signed speed factor (+1, −1, 0).
    pub fn as_f64(self) -> f64 {
        f64::from(self.as_i8())
    }
}

/// One primitive of a path, world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// Spiral (with its sign), line or rotation.
    pub kind: Kind,
    /// Forward, backward, or in place (rotations).
    pub direction: Direction,
    /// Distance travelled, metres (0 for rotations).
    pub length: f64,
    /// `length`, times Q when backward.
    pub cost: f64,
    /// Pose at the start of the segment.
    pub start: Pose,
    /// Pose at the end of the segment.
    pub end: Pose,
}

impl Segment {
    /// The word symbol: `S+`, `S-`, `L` or `R`.
    pub fn symbol(&self) -> &'static str {
        match self.kind {
            Kind::Spiral(Sign::Plus) => "S+",
            Kind::Spiral(Sign::Minus) => "S-",
            Kind::Line => "L",
            Kind::Rotate => "R",
        }
    }

    /// Signed heading change of a rotation (or of any segment, modulo 2π), radians,
    /// counter-clockwise positive, in (−π, π].
    pub fn turn(&self) -> f64 {
        wrap(self.end.theta - self.start.theta)
    }

    /// The exact pose at fraction `u` ∈ [0, 1] of the segment: of its arc length for lines
    /// and spirals, of its heading change for rotations. `landmark` is the world position
    /// of the landmark the spiral winds about. `u = 1` returns `end` exactly.
    pub fn pose_at(&self, u: f64, landmark: [f64; 2]) -> Pose {
        if u >= 1.0 {
            return self.end;
        }
        let s = u * self.length;
        match self.kind {
            Kind::Line => line::pose_at(self.start, self.direction.as_f64(), s),
            Kind::Spiral(_) => spiral::pose_at(self.start, landmark, self.direction.as_f64(), s),
            Kind::Rotate => Pose {
                theta: wrap(self.start.theta + u * self.turn()),
                ..self.start
            },
        }
    }
}

/// One sampled configuration of a path, world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// World x, metres.
    pub x: f64,
    /// World y, metres.
    pub y: f64,
    /// Heading, radians counter-clockwise from world x.
    pub theta: f64,
    /// Bearing of the landmark in the robot frame, radians (`docs/synthesis.md` §1).
    pub phi: f64,
    /// +1 moving forward, −1 backward, 0 rotating in place (the motion that reaches this
    /// sample; the first sample carries the first segment's).
    pub dir: i8,
}

/// Wraps an angle to (−π, π]: vigil-geom's [`vigil_geom::wrap_angle`].
pub use vigil_geom::wrap_angle as wrap;

/// Bearing φ = wrap(direction to the landmark − heading) of `pose`, radians.
pub fn bearing(pose: Pose, landmark: [f64; 2]) -> f64 {
    wrap((landmark[1] - pose.y).atan2(landmark[0] - pose.x) - pose.theta)
}
