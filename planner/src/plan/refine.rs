//! From a holonomic chain to a path of the reduced model (paper Algorithm 1 steps 4–7).
//!
//! **Subdivision.** A run of the chain guided by landmark k is a polyline γ inside k's free
//! space with clearance δ > 0. Its end points are connected by the free-space synthesis; where
//! the result leaves the free space, the piece is split at the midpoint of its arc-length
//! interval along γ and both halves are connected again. A Q-weighted optimal word between two
//! points ε apart costs at most Q ε / sin Φ (Φ = the smaller FOV half-angle), so it stays within
//! that distance of its start: once ε ≤ δ sin Φ / Q every piece is valid. Halving the length each
//! level, depth D = ⌈log₂(Q len(γ) / (δ sin Φ))⌉ suffices; reaching it without success is
//! reported, not looped on.
//!
//! **Shortcuts.** Two random points of one landmark's stretch of the path are joined by the
//! synthesis; the splice is kept when it is valid in that landmark's free space and cheaper.
//! When the two points lie on either side of one gaze switch (landmark k, then l), the switch
//! itself may move: a random point of the chord between them that lies in both free spaces
//! with both landmarks fitting in the field of view becomes the new switch, joined to the
//! first point by k's synthesis and to the second by l's; the splice is kept when both pieces
//! are valid and it is cheaper.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

use super::convert;
use super::{PlanSegment, Planner};
use crate::freespace::{P, Validator, geometry::dist};
use crate::synthesis::{Kind, Pose, Segment};

/// Deepest subdivision allowed whatever the bound says (guards a clearance of a few ulps).
pub const DEPTH_CAP: u32 = 52;

/// A polyline with arc-length parametrisation.
pub struct Polyline {
    pub points: Vec<P>,
    cumulative: Vec<f64>,
}

impl Polyline {
    pub fn new(points: Vec<P>) -> Polyline {
        let mut cumulative = vec![0.0];
        for w in points.windows(2) {
            let last = *cumulative.last().unwrap();
            cumulative.push(last + dist(w[0], w[1]));
        }
        Polyline { points, cumulative }
    }

    pub fn length(&self) -> f64 {
        *self.cumulative.last().unwrap()
    }

    pub fn at(&self, s: f64) -> P {
        let i = self
            .cumulative
            .partition_point(|&c| c <= s)
            .clamp(1, self.points.len() - 1);
        let (c0, c1) = (self.cumulative[i - 1], self.cumulative[i]);
        let t = if c1 > c0 {
            ((s - c0) / (c1 - c0)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (a, b) = (self.points[i - 1], self.points[i]);
        [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
    }
}

/// The depth bound of the subdivision for a run of length `len` and clearance `clearance`.
pub fn depth_bound(q: f64, len: f64, clearance: f64, half_angle: f64) -> u32 {
    if len <= 0.0 {
        return 0;
    }
    let ratio = q * len / (clearance * half_angle.sin());
    if !ratio.is_finite() {
        return DEPTH_CAP;
    }
    (ratio.log2().ceil().max(0.0) as u32).min(DEPTH_CAP)
}

/// Counters of one query's refinement.
#[derive(Clone, Copy, Debug, Default)]
pub struct Counters {
    pub subdivisions: usize,
    pub deepest: u32,
    pub bound: u32,
    pub synthesis_calls: usize,
    pub shortcuts_tried: usize,
    pub shortcuts_accepted: usize,
}

/// Why a run could not be turned into a valid path.
pub enum Failure {
    Depth { at: P },
    Time,
}

impl Planner {
    /// Connects `a` → `b` (poses at arc lengths `sa`, `sb` of `line`) guided by landmark `k`,
    /// appending the valid segments to `out`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn subdivide(
        &self,
        k: usize,
        line: &Polyline,
        (sa, a): (f64, Pose),
        (sb, b): (f64, Pose),
        depth: u32,
        counters: &mut Counters,
        deadline: &dyn Fn() -> bool,
        out: &mut Vec<PlanSegment>,
    ) -> Result<(), Failure> {
        if deadline() {
            return Err(Failure::Time);
        }
        counters.deepest = counters.deepest.max(depth);
        counters.synthesis_calls += 1;
        let v = Validator {
            space: &self.spaces[k],
            fov: self.fov,
        };
        if let Some(path) = convert::shortest(&self.scene, k, a, b)
            && v.path(path.segments())
        {
            out.extend(path.segments().iter().map(|s| PlanSegment {
                segment: *s,
                landmark: k,
            }));
            return Ok(());
        }
        if depth >= counters.bound {
            return Err(Failure::Depth { at: [a.x, a.y] });
        }
        counters.subdivisions += 1;
        let sm = 0.5 * (sa + sb);
        let m = convert::centred_pose(&self.scene, k, line.at(sm));
        self.subdivide(
            k,
            line,
            (sa, a),
            (sm, m),
            depth + 1,
            counters,
            deadline,
            out,
        )?;
        self.subdivide(
            k,
            line,
            (sm, m),
            (sb, b),
            depth + 1,
            counters,
            deadline,
            out,
        )
    }

    /// Random shortcuts: `tries` attempts drawn from `rng`; returns the number accepted.
    pub(super) fn shortcut(
        &self,
        path: &mut Vec<PlanSegment>,
        tries: usize,
        rng: &mut ChaCha8Rng,
        counters: &mut Counters,
        deadline: &dyn Fn() -> bool,
    ) -> bool {
        for _ in 0..tries {
            if deadline() {
                return true;
            }
            let n = path.len();
            if n == 0 {
                return false;
            }
            let (mut i, mut j) = (rng.random_range(0..n), rng.random_range(0..n));
            if i > j {
                std::mem::swap(&mut i, &mut j);
            }
            let (mut u1, mut u2): (f64, f64) = (rng.random(), rng.random());
            if i == j && u1 > u2 {
                std::mem::swap(&mut u1, &mut u2);
            }
            counters.shortcuts_tried += 1;
            let k = path[i].landmark;
            if path[i..=j].iter().any(|s| s.landmark != k) {
                let changes = (i..j)
                    .filter(|&m| path[m].landmark != path[m + 1].landmark)
                    .count();
                // A uniform fraction from the two already drawn, so that the other
                // shortcuts' draws stay as they were.
                let t = (u1 + u2).fract();
                if changes == 1 && self.move_switch(path, (i, u1), (j, u2), t, counters) {
                    counters.shortcuts_accepted += 1;
                }
                continue;
            }
            let l = convert::landmark_xy(&self.scene, k);
            let (si, sj) = (path[i].segment, path[j].segment);
            let (a, b) = (si.pose_at(u1, l), sj.pose_at(u2, l));
            let old = if i == j {
                (u2 - u1) * si.cost
            } else {
                (1.0 - u1) * si.cost
                    + path[i + 1..j].iter().map(|s| s.segment.cost).sum::<f64>()
                    + u2 * sj.cost
            };
            counters.synthesis_calls += 1;
            let Some(new) = convert::shortest(&self.scene, k, a, b) else {
                continue;
            };
            if new.cost() >= old - 1e-9 {
                continue;
            }
            let v = Validator {
                space: &self.spaces[k],
                fov: self.fov,
            };
            if !v.path(new.segments()) {
                continue;
            }
            let mut splice: Vec<PlanSegment> = Vec::new();
            if let Some(head) = part(&si, 0.0, u1, l) {
                splice.push(PlanSegment {
                    segment: head,
                    landmark: k,
                });
            }
            splice.extend(new.segments().iter().map(|s| PlanSegment {
                segment: *s,
                landmark: k,
            }));
            if let Some(tail) = part(&sj, u2, 1.0, l) {
                splice.push(PlanSegment {
                    segment: tail,
                    landmark: k,
                });
            }
            path.splice(i..=j, splice);
            counters.shortcuts_accepted += 1;
        }
        false
    }
}

impl Planner {
    /// The switch-moving shortcut: `path[i]` at fraction `u1` is guided by k, `path[j]` at `u2`
    /// by l, with one switch between them. The point at fraction `t` of the chord between the
    /// two becomes the switch when it is in both free spaces and switchable; the splice replaces
    /// `path[i..=j]` when both syntheses are valid and the whole is cheaper.
    fn move_switch(
        &self,
        path: &mut Vec<PlanSegment>,
        (i, u1): (usize, f64),
        (j, u2): (usize, f64),
        t: f64,
        counters: &mut Counters,
    ) -> bool {
        let (k, l) = (path[i].landmark, path[j].landmark);
        let (xk, xl) = (
            convert::landmark_xy(&self.scene, k),
            convert::landmark_xy(&self.scene, l),
        );
        let (si, sj) = (path[i].segment, path[j].segment);
        let (a, b) = (si.pose_at(u1, xk), sj.pose_at(u2, xl));
        let p = [a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)];
        if !self.spaces[k].contains(p) || !self.spaces[l].contains(p) || !self.switchable(p, k, l) {
            return false;
        }
        let old = (1.0 - u1) * si.cost
            + path[i + 1..j].iter().map(|s| s.segment.cost).sum::<f64>()
            + u2 * sj.cost;
        let (ck, cl) = (
            convert::centred_pose(&self.scene, k, p),
            convert::centred_pose(&self.scene, l, p),
        );
        counters.synthesis_calls += 2;
        let (Some(into), Some(out_of)) = (
            convert::shortest(&self.scene, k, a, ck),
            convert::shortest(&self.scene, l, cl, b),
        ) else {
            return false;
        };
        if into.cost() + out_of.cost() >= old - 1e-9 {
            return false;
        }
        let valid = |m: usize, segs: &[Segment]| {
            Validator {
                space: &self.spaces[m],
                fov: self.fov,
            }
            .path(segs)
        };
        if !valid(k, into.segments()) || !valid(l, out_of.segments()) {
            return false;
        }
        let tag = |m: usize| {
            move |s: &Segment| PlanSegment {
                segment: *s,
                landmark: m,
            }
        };
        let mut splice: Vec<PlanSegment> = Vec::new();
        splice.extend(part(&si, 0.0, u1, xk).iter().map(tag(k)));
        splice.extend(into.segments().iter().map(tag(k)));
        splice.extend(super::switch_rotation(k, ck, l, cl));
        splice.extend(out_of.segments().iter().map(tag(l)));
        splice.extend(part(&sj, u2, 1.0, xl).iter().map(tag(l)));
        path.splice(i..=j, splice);
        true
    }
}

/// The part of `seg` between fractions `u0` < `u1` (None when empty).
fn part(seg: &Segment, u0: f64, u1: f64, landmark: P) -> Option<Segment> {
    if u1 <= u0 {
        return None;
    }
    let start = if u0 <= 0.0 {
        seg.start
    } else {
        seg.pose_at(u0, landmark)
    };
    let end = seg.pose_at(u1, landmark);
    let f = u1 - u0;
    let s = Segment {
        length: seg.length * f,
        cost: seg.cost * f,
        start,
        end,
        ..*seg
    };
    let empty = match s.kind {
        Kind::Rotate => s.turn() == 0.0,
        _ => s.length == 0.0,
    };
    (!empty).then_some(s)
}
