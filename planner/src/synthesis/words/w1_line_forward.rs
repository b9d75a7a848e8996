//! W1, `L` forward: the goal lies in the lens reached by one forward line, ψ < a and
//! r ≤ sin(a − ψ)/sin a (the end bearing ψ + φ_P stays ≤ a). Euclidean shortest, hence
//! optimal whenever valid.

use super::{Constants, Polar, SLACK, Shape};

/// The W1 candidate, if the forward line is feasible.
pub(crate) fn candidate(c: &Constants, g: Polar) -> Option<Shape> {
    if g.psi >= c.a || g.r > (c.a - g.psi).sin() / c.sa * (1.0 + SLACK) {
        return None;
    }
    Some(Shape {
        cost: Polar::START.distance(g),
        t: g,
        x: g,
        tg: g,
    })
}
