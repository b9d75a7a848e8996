//! An exhaustive lattice planner over (x, y, θ) for small scenes, the baseline the obstacle
//! planner is compared with (existence of a path and its cost).
//!
//! Resolution ([`GridParams`], defaults): positions on a square grid of pitch h = 0.1 m
//! anchored at the bounds' min corner; headings the 32 directions of the primitive integer
//! vectors (a, b) with max(|a|, |b|) ≤ 3 (between 8.1° and 18.4° apart). Motions from a node
//! (i, j, k): a straight step forward to (i + a_k, j + b_k, k) (length h·|(a_k, b_k)|, cost
//! = length), the same step backward to (i − a_k, j − b_k, k) (cost Q × length), and
//! rotations in place to the neighbouring headings k ± 1 (cost 0). A motion exists when some
//! landmark stays seen throughout it under the plan checker's rules
//! ([`crate::plan_check::World::check_motion`], sampled every `max_ds` / `max_dtheta`, 1 cm and
//! 1° by default, plus the exact rotation-sweep test); the guiding landmark may change at any
//! node seen by both. Dijkstra over the nodes gives the cheapest lattice path, converted to
//! segments that the plan checker can verify at its full 1 mm resolution.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use vigil_planner::synthesis::{Direction, Kind, Pose, Segment};

use crate::plan_check::geometry::wrap;
use crate::plan_check::{Motion, Pose3, Sampling, Tolerance, World};

/// Lattice resolution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridParams {
    /// Grid pitch, metres.
    pub pitch: f64,
    /// Largest |a|, |b| of the heading vectors.
    pub max_offset: i32,
    /// Sampling of the motion tests.
    pub sampling: Sampling,
}

impl Default for GridParams {
    /// 0.1 m, headings from max(|a|, |b|) ≤ 3 (32 directions), tests every 1 cm and 1°.
    fn default() -> GridParams {
        GridParams {
            pitch: 0.1,
            max_offset: 3,
            sampling: Sampling {
                max_ds: 0.01,
                max_dtheta: 1f64.to_radians(),
                tolerance: Tolerance::default(),
            },
        }
    }
}

impl GridParams {
    /// The heading vectors (a, b), counter-clockwise from +x.
    pub fn directions(&self) -> Vec<(i32, i32)> {
        let m = self.max_offset;
        let mut out: Vec<(i32, i32)> = (-m..=m)
            .flat_map(|a| (-m..=m).map(move |b| (a, b)))
            .filter(|&(a, b)| (a, b) != (0, 0) && gcd(a.abs(), b.abs()) == 1)
            .collect();
        out.sort_by(|p, q| angle(*p).total_cmp(&angle(*q)));
        out
    }

    /// The heading (radians) of direction `v`.
    pub fn heading(v: (i32, i32)) -> f64 {
        angle(v)
    }
}

fn angle((a, b): (i32, i32)) -> f64 {
    f64::from(b).atan2(f64::from(a))
}

fn gcd(a: i32, b: i32) -> i32 {
    if b == 0 { a } else { gcd(b, a % b) }
}

/// A lattice node (i, j, k): grid column, grid row, heading index.
pub type Node = (i32, i32, usize);

/// How a node was reached: previous node, move (0 forward, 1 backward, 2 and 3 rotations),
/// guiding landmark.
type Parent = Option<(Node, u8, usize)>;

/// The cheapest lattice path.
#[derive(Clone, Debug, PartialEq)]
pub struct LatticePath {
    /// Forward length + Q × backward length, metres.
    pub cost: f64,
    /// The path as segments (lines and rotations), each with its guiding landmark.
    pub pieces: Vec<(Segment, usize)>,
    /// Nodes settled by the search.
    pub settled: usize,
}

/// Why the lattice cannot answer a query.
#[derive(Clone, Debug, PartialEq)]
pub enum LatticeError {
    /// The start or goal pose is not a lattice node.
    OffLattice { which: &'static str },
}

/// The lattice of one scene.
pub struct Lattice<'a> {
    world: &'a World,
    params: GridParams,
    dirs: Vec<(i32, i32)>,
    size: (i32, i32),
}

impl<'a> Lattice<'a> {
    /// The lattice over `world`'s bounds.
    pub fn new(world: &'a World, params: GridParams) -> Lattice<'a> {
        let [lo, hi] = world.bounds;
        let size = (
            ((hi[0] - lo[0]) / params.pitch + 1e-9).floor() as i32 + 1,
            ((hi[1] - lo[1]) / params.pitch + 1e-9).floor() as i32 + 1,
        );
        Lattice {
            world,
            params,
            dirs: params.directions(),
            size,
        }
    }

    /// The pose of node (i, j, k).
    pub fn pose(&self, (i, j, k): (i32, i32, usize)) -> Pose3 {
        let lo = self.world.bounds[0];
        [
            lo[0] + f64::from(i) * self.params.pitch,
            lo[1] + f64::from(j) * self.params.pitch,
            angle(self.dirs[k]),
        ]
    }

    /// The node at `pose`, if it is one (to 1e-6 m and 1e-6 rad).
    pub fn node(&self, pose: Pose3) -> Option<(i32, i32, usize)> {
        let lo = self.world.bounds[0];
        let fi = (pose[0] - lo[0]) / self.params.pitch;
        let fj = (pose[1] - lo[1]) / self.params.pitch;
        let (i, j) = (fi.round() as i32, fj.round() as i32);
        let on_grid = (fi - f64::from(i)).abs() * self.params.pitch < 1e-6
            && (fj - f64::from(j)).abs() * self.params.pitch < 1e-6;
        let k = (0..self.dirs.len()).find(|&k| wrap(angle(self.dirs[k]) - pose[2]).abs() < 1e-6)?;
        (on_grid && (0..self.size.0).contains(&i) && (0..self.size.1).contains(&j))
            .then_some((i, j, k))
    }

    /// Every node (i, j, k) of the lattice.
    pub fn nodes(&self) -> impl Iterator<Item = (i32, i32, usize)> + '_ {
        (0..self.size.0).flat_map(move |i| {
            (0..self.size.1).flat_map(move |j| (0..self.dirs.len()).map(move |k| (i, j, k)))
        })
    }

    fn index(&self, (i, j, k): (i32, i32, usize)) -> usize {
        ((i * self.size.1 + j) as usize) * self.dirs.len() + k
    }

    /// The landmark that stays seen through the motion from `from` (lowest index), if any.
    fn guide(&self, from: Pose3, motion: &Motion, extent: f64, turn: f64) -> Option<usize> {
        let tol = &self.params.sampling.tolerance;
        (0..self.world.landmarks.len()).find(|&l| {
            if let Motion::Rotate { .. } = motion {
                let xy = self.world.landmarks[l].xy;
                let phi = wrap((xy[1] - from[1]).atan2(xy[0] - from[0]) - from[2]);
                let (lo, hi) = (self.world.fov.0 - tol.angle, self.world.fov.1 + tol.angle);
                if phi < lo || phi > hi || phi - turn < lo || phi - turn > hi {
                    return false;
                }
            }
            let mut out = Vec::new();
            self.world
                .check_motion(0, motion, extent, turn, l, &self.params.sampling, &mut out);
            out.is_empty()
        })
    }

    /// The cheapest lattice path from `start` to `goal` (both lattice nodes), `Ok(None)` when
    /// the lattice has none.
    pub fn solve(&self, start: Pose3, goal: Pose3) -> Result<Option<LatticePath>, LatticeError> {
        let s = self
            .node(start)
            .ok_or(LatticeError::OffLattice { which: "start" })?;
        let g = self
            .node(goal)
            .ok_or(LatticeError::OffLattice { which: "goal" })?;
        let n = (self.size.0 * self.size.1) as usize * self.dirs.len();
        let mut dist = vec![f64::INFINITY; n];
        let mut parent: Vec<Parent> = vec![None; n];
        let mut done = vec![false; n];
        let mut heap = BinaryHeap::new();
        let tol = &self.params.sampling.tolerance;
        let start_ok = self
            .world
            .disc_violation([start[0], start[1]], tol)
            .is_none()
            && (0..self.world.landmarks.len())
                .any(|l| self.world.sight_violation(l, start, tol).is_none());
        if !start_ok {
            return Ok(None);
        }
        dist[self.index(s)] = 0.0;
        heap.push(Reverse((0u64, s)));
        let mut settled = 0;
        let d = self.dirs.len();
        while let Some(Reverse((bits, u))) = heap.pop() {
            let iu = self.index(u);
            if done[iu] {
                continue;
            }
            done[iu] = true;
            settled += 1;
            let du = f64::from_bits(bits);
            if u == g {
                break;
            }
            let from = self.pose(u);
            let (a, b) = self.dirs[u.2];
            let step = self.params.pitch * f64::from(a).hypot(f64::from(b));
            let moves = [
                ((u.0 + a, u.1 + b, u.2), 0u8),
                ((u.0 - a, u.1 - b, u.2), 1u8),
                ((u.0, u.1, (u.2 + 1) % d), 2u8),
                ((u.0, u.1, (u.2 + d - 1) % d), 3u8),
            ];
            for (v, kind) in moves {
                if !(0..self.size.0).contains(&v.0) || !(0..self.size.1).contains(&v.1) {
                    continue;
                }
                let iv = self.index(v);
                if done[iv] {
                    continue;
                }
                let (motion, extent, turn, cost) = match kind {
                    0 => (
                        Motion::Line {
                            start: from,
                            d: 1.0,
                        },
                        step,
                        0.0,
                        step,
                    ),
                    1 => (
                        Motion::Line {
                            start: from,
                            d: -1.0,
                        },
                        step,
                        0.0,
                        self.world.q * step,
                    ),
                    _ => {
                        let turn = wrap(angle(self.dirs[v.2]) - from[2]);
                        (Motion::Rotate { start: from, turn }, 1.0, turn, 0.0)
                    }
                };
                let dv = du + cost;
                if dv >= dist[iv] {
                    continue;
                }
                if let Some(l) = self.guide(from, &motion, extent, turn) {
                    dist[iv] = dv;
                    parent[iv] = Some((u, kind, l));
                    heap.push(Reverse((dv.to_bits(), v)));
                }
            }
        }
        let ig = self.index(g);
        if !dist[ig].is_finite() {
            return Ok(None);
        }
        let mut chain = Vec::new();
        let mut at = g;
        while let Some((p, kind, l)) = parent[self.index(at)] {
            chain.push((p, at, kind, l));
            at = p;
        }
        chain.reverse();
        let q = self.world.q;
        let pieces = chain
            .into_iter()
            .map(|(p, v, kind, l)| {
                let (a, b) = (self.pose(p), self.pose(v));
                let pose = |x: Pose3| Pose::new(x[0], x[1], x[2]);
                let length = (b[0] - a[0]).hypot(b[1] - a[1]);
                let (kind_, direction, length, cost) = match kind {
                    0 => (Kind::Line, Direction::Forward, length, length),
                    1 => (Kind::Line, Direction::Backward, length, q * length),
                    _ => (Kind::Rotate, Direction::InPlace, 0.0, 0.0),
                };
                let segment = Segment {
                    kind: kind_,
                    direction,
                    length,
                    cost,
                    start: pose(a),
                    end: pose(b),
                };
                (segment, l)
            })
            .collect();
        Ok(Some(LatticePath {
            cost: dist[ig],
            pieces,
            settled,
        }))
    }
}
