//! The candidate word families (`docs/synthesis.md` §3–4, generalised to an asymmetric FOV and
//! Q ≥ 1), one file each. Every family works in the normalised frame of one orientation:
//! start P = (1, 0), goal G = (r, ψ) with ψ ≥ 0 unwrapped, S+ (bound a) leaving P forward,
//! S− (bound b) reaching G backward. A family returns its [`Shape`] when its construction
//! is geometrically valid (a real feasible path), so the minimum over all families is safe
//! even where a family is not the optimum.
//!
//! Every non-degenerate optimal path has the same skeleton: P –L→ T –S+→ X (forward),
//! then X –S−→ T_G –L→ G (backward), with the apex X the deepest point; families differ in
//! which pieces have zero length. The ε-optimal path of the wedge behind the landmark
//! (W9) is [`w9_via_landmark::Chatter`].

pub(crate) mod w10_spiral_line_large_q;
pub(crate) mod w11_line_spiral_line_large_q;
pub(crate) mod w1_line_forward;
pub(crate) mod w2_line_backward;
pub(crate) mod w3_line_spiral;
pub(crate) mod w4_spiral_line_backward;
pub(crate) mod w5_spiral_spiral;
pub(crate) mod w6_line_spiral_spiral;
pub(crate) mod w7_spiral_spiral_line;
pub(crate) mod w8_line_spiral_spiral_line;
pub(crate) mod w9_via_landmark;

use super::constants::Constants;
use super::normalise::Polar;

/// A candidate path of the common skeleton P → T → X → T_G → G (normalised frame, one
/// orientation); coinciding nodes mean missing pieces.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Shape {
    /// Cost, in units of the start distance.
    pub cost: f64,
    /// End of the forward lead-in line (tangent point on the S+ spiral).
    pub t: Polar,
    /// Apex: end of the forward part, start of the backward part (the deepest point).
    pub x: Polar,
    /// Start of the backward final line (end of the backward S− spiral).
    pub tg: Polar,
}

/// Numerical slack of the validity tests (relative).
pub(crate) const SLACK: f64 = 1e-12;

/// Calls `visit` with every valid candidate of every family for goal `g` (ψ ≥ 0).
pub(crate) fn for_each(c: &Constants, g: Polar, mut visit: impl FnMut(Shape)) {
    let mut offer = |s: Option<Shape>| {
        if let Some(s) = s {
            visit(s);
        }
    };
    offer(w1_line_forward::candidate(c, g));
    offer(w2_line_backward::candidate(c, g));
    offer(w3_line_spiral::candidate(c, g));
    offer(w4_spiral_line_backward::candidate(c, g));
    if g.psi > c.sweep_max * (1.0 + SLACK) {
        return;
    }
    offer(w5_spiral_spiral::candidate(c, g));
    offer(w6_line_spiral_spiral::candidate(c, g));
    if c.refraction.is_none() {
        offer(w7_spiral_spiral_line::candidate(c, g));
        offer(w8_line_spiral_spiral_line::candidate(c, g));
    } else {
        offer(w10_spiral_line_large_q::candidate(c, g));
        offer(w11_line_spiral_line_large_q::candidate(c, g));
    }
}
