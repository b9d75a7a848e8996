//! W2, `L` backward: the start lies in the goal's lens (the line driven from G forward to P
//! is feasible), ψ < b and 1 ≤ r sin(b − ψ)/sin b. Costs Q·|PG|.

use super::{Constants, Polar, SLACK, Shape};

/// The W2 candidate, if the backward line is feasible.
pub(crate) fn candidate(c: &Constants, g: Polar) -> Option<Shape> {
    if g.psi >= c.b || 1.0 > g.r * (c.b - g.psi).sin() / c.sb * (1.0 + SLACK) {
        return None;
    }
    Some(Shape {
        cost: c.q * Polar::START.distance(g),
        t: Polar::START,
        x: Polar::START,
        tg: Polar::START,
    })
}
