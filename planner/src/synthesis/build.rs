//! Turns a normalised candidate into the world-frame [`Path`]: maps each node back to the
//! world, derives each piece's heading (lines from their chord, spirals from
//! θ = ψ + π − φ), and inserts a rotation in place wherever the heading must change.

use super::normalise::{Frame, Polar};
use super::primitive::wrap;
use super::words::{Shape, w9_via_landmark::Chatter};
use super::{Direction, Fov, Kind, Pose, Segment, Sign};
use std::f64::consts::PI;

/// Heading mismatches below this (radians) are rounding at tangent junctions, not turns.
const TURN_EPS: f64 = 1e-9;
/// Pieces shorter than this, relative to their radius, are dropped.
const LENGTH_EPS: f64 = 1e-11;

/// A normalised piece: what it is, how it is driven, where it ends.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Piece {
    /// `Kind::Line` or `Kind::Spiral(sign)` with the normalised sign.
    pub kind: Kind,
    pub direction: Direction,
    pub to: Polar,
}

/// Emits the pieces of a [`Shape`]: P –L→ T –S+→ X forward, X –S−→ T_G –L→ G backward.
pub(crate) fn shape_pieces(shape: &Shape, g: Polar, mut emit: impl FnMut(Piece)) {
    use Direction::{Backward, Forward};
    emit(piece(Kind::Line, Forward, shape.t));
    emit(piece(Kind::Spiral(Sign::Plus), Forward, shape.x));
    emit(piece(Kind::Spiral(Sign::Minus), Backward, shape.tg));
    emit(piece(Kind::Line, Backward, g));
}

/// Emits the pieces of a [`Chatter`]: P's lead-in, S+ down to r_min, the cores, G's S− and
/// lead-in.
pub(crate) fn chatter_pieces(
    chatter: &Chatter,
    c: &super::constants::Constants,
    g: Polar,
    mut emit: impl FnMut(Piece),
) {
    use Direction::{Backward, Forward};
    emit(piece(Kind::Line, Forward, chatter.t));
    let mut psi = chatter.psi_first;
    emit(piece(
        Kind::Spiral(Sign::Plus),
        Forward,
        Polar {
            r: chatter.r_min,
            psi,
        },
    ));
    let top = chatter.r_min * chatter.depth.exp();
    for _ in 0..chatter.cores {
        psi += c.kb * chatter.depth;
        emit(piece(
            Kind::Spiral(Sign::Minus),
            Backward,
            Polar { r: top, psi },
        ));
        psi += c.ka * chatter.depth;
        emit(piece(
            Kind::Spiral(Sign::Plus),
            Forward,
            Polar {
                r: chatter.r_min,
                psi,
            },
        ));
    }
    emit(piece(Kind::Spiral(Sign::Minus), Backward, chatter.tg));
    emit(piece(Kind::Line, Backward, g));
}

fn piece(kind: Kind, direction: Direction, to: Polar) -> Piece {
    Piece {
        kind,
        direction,
        to,
    }
}

/// Accumulates world-frame segments from normalised pieces.
pub(crate) struct Builder {
    frame: Frame,
    fov: Fov,
    q: f64,
    goal: Pose,
    g: Polar,
    at: Polar,
    pose: Pose,
    pub segments: Vec<Segment>,
}

impl Builder {
    /// A builder at the start pose; `g` is the normalised goal whose world position is
    /// `goal`'s exactly.
    pub fn new(frame: Frame, fov: Fov, q: f64, start: Pose, goal: Pose, g: Polar) -> Builder {
        Builder {
            frame,
            fov,
            q,
            goal,
            g,
            at: Polar::START,
            pose: start,
            segments: Vec::with_capacity(8),
        }
    }

    fn world(&self, p: Polar) -> [f64; 2] {
        if p == self.g {
            [self.goal.x, self.goal.y]
        } else {
            self.frame.world_of(p)
        }
    }

    fn turn_to(&mut self, theta: f64) {
        let turn = wrap(theta - self.pose.theta);
        if turn.abs() <= TURN_EPS {
            self.pose.theta = theta;
            return;
        }
        let end = Pose { theta, ..self.pose };
        self.segments.push(Segment {
            kind: Kind::Rotate,
            direction: Direction::InPlace,
            length: 0.0,
            cost: 0.0,
            start: self.pose,
            end,
        });
        self.pose = end;
    }

    /// Appends one piece (dropped when its length is negligible).
    pub fn push(&mut self, piece: Piece) {
        let scale_r = self.at.r.max(piece.to.r);
        let (length, end_heading, heading) = match piece.kind {
            Kind::Spiral(sign) => {
                if (piece.to.r - self.at.r).abs() <= LENGTH_EPS * scale_r {
                    return;
                }
                let phi = self.fov.bound(self.frame.world_sign(sign));
                let to = self.world(piece.to);
                let psi = |p: [f64; 2]| {
                    (p[1] - self.frame.landmark[1]).atan2(p[0] - self.frame.landmark[0])
                };
                let start_heading = wrap(psi([self.pose.x, self.pose.y]) + PI - phi);
                let end_heading = wrap(psi(to) + PI - phi);
                (
                    super::spiral::length(
                        phi,
                        self.frame.scale * self.at.r,
                        self.frame.scale * piece.to.r,
                    ),
                    end_heading,
                    start_heading,
                )
            }
            _ => {
                if self.at.distance(piece.to) <= LENGTH_EPS * scale_r {
                    return;
                }
                // The chord's direction from the normalised coordinates (of order 1), not
                // from world coordinates that may be far from the origin.
                let (a, b) = (self.at, piece.to);
                let dx = b.r * b.psi.cos() - a.r * a.psi.cos();
                let dy = b.r * b.psi.sin() - a.r * a.psi.sin();
                let along = if self.frame.mirror {
                    -dy.atan2(dx)
                } else {
                    dy.atan2(dx)
                };
                let h = match piece.direction {
                    Direction::Backward => wrap(self.frame.psi0 + along + PI),
                    _ => wrap(self.frame.psi0 + along),
                };
                (self.frame.scale * self.at.distance(piece.to), h, h)
            }
        };
        self.turn_to(heading);
        let to = self.world(piece.to);
        let end = Pose {
            x: to[0],
            y: to[1],
            theta: end_heading,
        };
        let factor = if piece.direction == Direction::Backward {
            self.q
        } else {
            1.0
        };
        self.segments.push(Segment {
            kind: match piece.kind {
                Kind::Spiral(sign) => Kind::Spiral(self.frame.world_sign(sign)),
                other => other,
            },
            direction: piece.direction,
            length,
            cost: length * factor,
            start: self.pose,
            end,
        });
        self.pose = end;
        self.at = piece.to;
    }

    /// Rotates to the goal heading and returns the segments.
    pub fn finish(mut self) -> Vec<Segment> {
        self.turn_to(wrap(self.goal.theta));
        self.segments
    }
}
