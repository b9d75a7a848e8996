//! Exact validity of synthesis primitives in a landmark's free space: a primitive is valid when
//! it never touches the free space's boundary (its start lying inside). Lines are tested by
//! exact segment intersection; spirals by the exact spiral-vs-segment test below, never by
//! sampling; rotations by the heading arc (the bearing sweep stays inside the field of view).
//!
//! **Spiral against a segment.** About the landmark L, a spiral keeping the bearing at φ has
//! ρ = ln r linear in the unwrapped polar angle ψ: ρ(ψ) = ρ₀ + κ (ψ − ψ₀) with κ = −cot φ. A
//! segment not through L lies on the line at distance p from L with normal direction ψₙ, whose
//! points satisfy R(ψ) = p / cos(ψ − ψₙ) over the segment's angular window (width < π), repeated
//! every 2π because the spiral may wind. On each overlap I of the spiral's ψ span with a window
//! copy, h(ψ) = ln R(ψ) − ρ(ψ) is convex (ln sec is convex, ρ linear), with its only stationary
//! point at ψ* = ψₙ + atan κ. So the spiral meets the segment on I iff min_I h ≤ 0 ≤ max of h at
//! the ends of I; min_I h is h at ψ* clamped into I. A segment on a line through L is a pair of
//! radial rays, met where the spiral crosses their polar angle within their radial interval.

use std::f64::consts::TAU;

use super::geometry::{P, cross, dist, dot, point_segment_distance, segments_meet, sub};
use super::{FreeSpace, bbox};
use crate::synthesis::{Fov, Kind, Segment, bearing};

/// Tolerance of the spiral test (in ln r): touching within it counts as a hit.
const SPIRAL_TOLERANCE: f64 = 1e-12;

/// A logarithmic spiral arc about `centre`: ρ(ψ) = `rho0` + `kappa` (ψ − `psi0`) for ψ in
/// [`psi_lo`, `psi_hi`] (unwrapped, radians).
#[derive(Clone, Copy, Debug)]
pub struct SpiralArc {
    pub centre: P,
    pub rho0: f64,
    pub psi0: f64,
    pub kappa: f64,
    pub psi_lo: f64,
    pub psi_hi: f64,
}

impl SpiralArc {
    /// The arc a spiral segment traces about `centre`, with `phi` its constant bearing.
    pub fn of_segment(seg: &Segment, centre: P, phi: f64) -> SpiralArc {
        let s = [seg.start.x, seg.start.y];
        let e = [seg.end.x, seg.end.y];
        let (rs, re) = (dist(s, centre), dist(e, centre));
        let d = sub(s, centre);
        let psi0 = d[1].atan2(d[0]);
        let dpsi = -phi.tan() * (re / rs).ln();
        SpiralArc {
            centre,
            rho0: rs.ln(),
            psi0,
            kappa: -1.0 / phi.tan(),
            psi_lo: psi0.min(psi0 + dpsi),
            psi_hi: psi0.max(psi0 + dpsi),
        }
    }

    fn rho(&self, psi: f64) -> f64 {
        self.rho0 + self.kappa * (psi - self.psi0)
    }

    /// Smallest and largest distance to the centre along the arc.
    pub(crate) fn radii(&self) -> (f64, f64) {
        let (a, b) = (self.rho(self.psi_lo).exp(), self.rho(self.psi_hi).exp());
        (a.min(b), a.max(b))
    }

    /// The arc's radii and, for an angular span below π, the unit directions of its two
    /// bounding rays: the quantities [`SpiralArc::meets_segment`] needs per arc, computed once
    /// for all the edges an arc is tested against.
    pub(crate) fn reach(&self) -> Reach {
        let wedge = (self.psi_hi - self.psi_lo < 0.5 * TAU).then(|| {
            let (s_lo, c_lo) = self.psi_lo.sin_cos();
            let (s_hi, c_hi) = self.psi_hi.sin_cos();
            ([c_lo, s_lo], [c_hi, s_hi])
        });
        Reach {
            radii: self.radii(),
            wedge,
        }
    }

    /// Whether the arc meets the closed segment `a`–`b` (exact, touching counts).
    pub fn meets_segment(&self, a: P, b: P) -> bool {
        self.meets_segment_in(a, b, &self.reach())
    }

    /// An axis-aligned box that holds the arc, padded by a relative 1e-9 of its outer radius
    /// (far above the exact test's tolerances): the box of the annular sector between the
    /// arc's radii over its angular range, from the sector's corners and the axis directions
    /// the range sweeps.
    pub(crate) fn bounding_box(&self, (r_lo, r_hi): (f64, f64)) -> (P, P) {
        let l = self.centre;
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        let mut take = |r: f64, a: f64| {
            let q = [l[0] + r * a.cos(), l[1] + r * a.sin()];
            for k in 0..2 {
                lo[k] = lo[k].min(q[k]);
                hi[k] = hi[k].max(q[k]);
            }
        };
        for a in [self.psi_lo, self.psi_hi] {
            take(r_lo, a);
            take(r_hi, a);
        }
        if self.psi_hi - self.psi_lo >= TAU {
            return ([l[0] - r_hi, l[1] - r_hi], [l[0] + r_hi, l[1] + r_hi]);
        }
        let quarter = TAU / 4.0;
        let first = (self.psi_lo / quarter).ceil() as i64;
        let last = (self.psi_hi / quarter).floor() as i64;
        for m in first..=last {
            take(r_hi, quarter * m as f64);
        }
        let pad = 1e-9 * r_hi;
        ([lo[0] - pad, lo[1] - pad], [hi[0] + pad, hi[1] + pad])
    }

    /// [`SpiralArc::meets_segment`] with the arc's [`Reach`] computed once by the caller.
    pub(crate) fn meets_segment_in(&self, a: P, b: P, reach: &Reach) -> bool {
        let l = self.centre;
        let (r_lo, r_hi) = reach.radii;
        // The annulus test first, on squared distances (its 1e-12 slack covers their rounding).
        let (da2, db2) = (dot(sub(a, l), sub(a, l)), dot(sub(b, l), sub(b, l)));
        let r_in = r_lo * (1.0 - 1e-12);
        if da2.max(db2) < r_in * r_in || point_segment_distance(l, a, b) > r_hi * (1.0 + 1e-12) {
            return false;
        }
        // Then the wedge: an arc spanning less than π lies in the intersection of the
        // half-planes left of its first ray and right of its last; a segment with both ends
        // strictly beyond one of the two lines misses it. The slack, 1e-9 of the farther end's
        // distance, is far above the rounding of the cross products.
        if let Some((d_lo, d_hi)) = reach.wedge {
            let (ua, ub) = (sub(a, l), sub(b, l));
            let slack = 1e-9 * da2.max(db2).sqrt();
            if (cross(d_lo, ua) < -slack && cross(d_lo, ub) < -slack)
                || (cross(d_hi, ua) > slack && cross(d_hi, ub) > slack)
            {
                return false;
            }
        }
        let u = sub(b, a);
        let len = u[0].hypot(u[1]);
        if len == 0.0 {
            return false;
        }
        let da = sub(a, l);
        let p = cross(da, u) / len; // signed distance of the supporting line
        let scale = dist(a, l).max(dist(b, l));
        if p.abs() <= 1e-12 * scale {
            return self.meets_radial(a, b);
        }
        // Polar angle of the foot of the perpendicular from L: the foot is −p n̂ with n̂ the
        // unit normal (−u_y, u_x) / |u|. Taken from the normal, not from da − (da·û) û, whose
        // cancellation leaves the direction meaningless for a segment nearly through L (an
        // edge of a shadow ray, radial up to rounding).
        let foot_dir = [p.signum() * u[1], -p.signum() * u[0]];
        let alpha_a = da[1].atan2(da[0]);
        let db = sub(b, l);
        let alpha_b = alpha_a + crate::synthesis::wrap(db[1].atan2(db[0]) - alpha_a);
        let psi_n = alpha_a + crate::synthesis::wrap(foot_dir[1].atan2(foot_dir[0]) - alpha_a);
        let (w_lo, w_hi) = (alpha_a.min(alpha_b), alpha_a.max(alpha_b));
        let ln_p = p.abs().ln();
        let m_lo = ((self.psi_lo - w_hi) / TAU).ceil() as i64;
        let m_hi = ((self.psi_hi - w_lo) / TAU).floor() as i64;
        let star = self.kappa.atan();
        for m in m_lo..=m_hi {
            let shift = TAU * m as f64;
            let lo = self.psi_lo.max(w_lo + shift);
            let hi = self.psi_hi.min(w_hi + shift);
            if lo > hi {
                continue;
            }
            let n = psi_n + shift;
            let h = |psi: f64| ln_p - (psi - n).cos().max(f64::MIN_POSITIVE).ln() - self.rho(psi);
            let h_min = h((n + star).clamp(lo, hi));
            let h_max = h(lo).max(h(hi));
            if h_min <= SPIRAL_TOLERANCE && h_max >= -SPIRAL_TOLERANCE {
                return true;
            }
        }
        false
    }

    /// The segment lies on a line through the centre: one or two radial rays.
    fn meets_radial(&self, a: P, b: P) -> bool {
        let l = self.centre;
        let (da, db) = (sub(a, l), sub(b, l));
        let (ra, rb) = (dist(a, l), dist(b, l));
        let mut rays: Vec<(f64, f64, f64)> = Vec::new(); // (angle, r from, r to)
        if dot(da, db) < 0.0 {
            rays.push((da[1].atan2(da[0]), 0.0, ra));
            rays.push((db[1].atan2(db[0]), 0.0, rb));
        } else {
            let far = if ra >= rb { da } else { db };
            rays.push((far[1].atan2(far[0]), ra.min(rb), ra.max(rb)));
        }
        rays.iter().any(|&(ang, r0, r1)| {
            let m_lo = ((self.psi_lo - ang) / TAU).ceil() as i64;
            let m_hi = ((self.psi_hi - ang) / TAU).floor() as i64;
            (m_lo..=m_hi).any(|m| {
                let r = self.rho(ang + TAU * m as f64).exp();
                r >= r0 * (1.0 - 1e-12) && r <= r1 * (1.0 + 1e-12)
            })
        })
    }
}

/// What the spiral test needs of an arc before looking at edges: its smallest and largest
/// distance to the centre and, when its angular span is below π, the unit directions of the
/// rays at `psi_lo` and `psi_hi`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Reach {
    pub radii: (f64, f64),
    pub wedge: Option<(P, P)>,
}

/// Checks primitives guided by one landmark against its free space.
#[derive(Clone, Copy, Debug)]
pub struct Validator<'a> {
    pub space: &'a FreeSpace,
    pub fov: Fov,
}

impl Validator<'_> {
    fn in_fov(&self, phi: f64) -> bool {
        let slack = 1e-9;
        phi >= self.fov.min - slack && phi <= self.fov.max + slack
    }

    /// Whether one segment, starting inside the free space, stays strictly inside it with the
    /// landmark in the field of view throughout.
    pub fn segment(&self, seg: &Segment) -> bool {
        let l = self.space.position;
        let (s, e) = ([seg.start.x, seg.start.y], [seg.end.x, seg.end.y]);
        if !self.in_fov(bearing(seg.start, l)) || !self.in_fov(bearing(seg.end, l)) {
            return false;
        }
        match seg.kind {
            // The bearing moves linearly with the heading, so the end points bound the sweep.
            Kind::Rotate => true,
            // |φ| is monotone along a line (dφ/ds = sin φ / r · direction), so the end tests
            // bound it; the position must not touch the boundary.
            Kind::Line => {
                seg.length == 0.0 || {
                    let (lo, hi) = bbox(s, e);
                    !self
                        .space
                        .any_edge_in_box(lo, hi, |c, d| segments_meet(s, e, c, d))
                }
            }
            Kind::Spiral(sign) => {
                if seg.length == 0.0 {
                    return true;
                }
                let arc = SpiralArc::of_segment(seg, l, self.fov.bound(sign));
                let reach = arc.reach();
                let (lo, hi) = arc.bounding_box(reach.radii);
                !self
                    .space
                    .any_edge_in_box(lo, hi, |c, d| arc.meets_segment_in(c, d, &reach))
            }
        }
    }

    /// Whether a chain of segments is valid: its first pose inside the free space and every
    /// segment valid.
    pub fn path(&self, segments: &[Segment]) -> bool {
        match segments.first() {
            None => true,
            Some(first) => {
                self.space.contains([first.start.x, first.start.y])
                    && segments.iter().all(|s| self.segment(s))
            }
        }
    }
}
