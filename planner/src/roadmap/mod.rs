//! The roadmap of one landmark's free space (paper §4.3.1, Algorithm 1 step 2): its generalized
//! Voronoi graph (GVG), the set of points at equal distance from two or more pieces of the
//! free space's boundary, which keeps the largest clearance and captures the free space's
//! connectivity. Built from the segment Voronoi diagram of the boundary ([`voronoi`]) pruned to
//! the free space: an edge is kept when its chord lies strictly inside (exact clearance > 0).
//! Each edge carries its length, its clearance c (the chord's exact distance to the boundary)
//! and its weight ([`weight::weight`]).
//!
//! Units: metres, world frame.

pub mod voronoi;
pub mod weight;

use std::collections::HashMap;

use crate::freespace::{FreeSpace, P, geometry::dist};

/// A roadmap vertex.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Node {
    /// Position, metres.
    pub p: P,
    /// Distance to the free space's boundary, metres.
    pub clearance: f64,
}

/// A roadmap edge: a straight chord between two nodes inside the free space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Edge {
    pub a: usize,
    pub b: usize,
    /// Chord length l, metres.
    pub length: f64,
    /// Smallest distance from the chord to the boundary c, metres.
    pub clearance: f64,
    /// Fraction f of the free-space synthesis path between the end nodes driven backwards
    /// (the larger of the two directions' fractions).
    pub backward: f64,
    /// Graph weight w(E).
    pub weight: f64,
}

/// The roadmap of one landmark.
#[derive(Clone, Debug, Default)]
pub struct Roadmap {
    pub nodes: Vec<Node>,
    pub edges: Vec<Edge>,
}

/// Edge-weight inputs: μ, γ and the backward fraction of the synthesis path between two node
/// positions.
pub struct Weighting<'a> {
    pub mu: f64,
    pub gamma: f64,
    pub backward: &'a dyn Fn(P, P) -> f64,
}

impl Roadmap {
    /// The GVG of `space`, pruned to it and weighted.
    pub fn build(space: &FreeSpace, w: &Weighting<'_>) -> Result<Roadmap, String> {
        let vedges = voronoi::primary_edges(&voronoi::simplified_boundary(&space.region))?;
        let mut index: HashMap<usize, usize> = HashMap::new();
        let mut map = Roadmap::default();
        let mut inside: HashMap<usize, bool> = HashMap::new();
        let mut vertex_clearance: HashMap<usize, f64> = HashMap::new();
        for e in vedges {
            if dist(e.a.1, e.b.1) == 0.0 {
                continue;
            }
            let ok = [e.a, e.b]
                .iter()
                .all(|(i, p)| *inside.entry(*i).or_insert_with(|| space.contains(*p)));
            if !ok {
                continue;
            }
            // The chord's clearance is at most its end points'.
            let mut ends = [0.0; 2];
            for (c, (i, p)) in ends.iter_mut().zip([e.a, e.b]) {
                *c = *vertex_clearance
                    .entry(i)
                    .or_insert_with(|| space.clearance(p));
            }
            let clearance = space.segment_clearance_below(e.a.1, e.b.1, ends[0].min(ends[1]));
            if clearance <= 0.0 {
                continue;
            }
            let mut node = |(i, p): (usize, P), c: f64, map: &mut Roadmap| {
                *index.entry(i).or_insert_with(|| {
                    map.nodes.push(Node { p, clearance: c });
                    map.nodes.len() - 1
                })
            };
            let a = node(e.a, ends[0], &mut map);
            let b = node(e.b, ends[1], &mut map);
            map.push_edge(a, b, clearance, w);
        }
        Ok(map)
    }

    /// Adds the edge `a`–`b` with the given chord clearance and returns its index.
    pub fn push_edge(&mut self, a: usize, b: usize, clearance: f64, w: &Weighting<'_>) -> usize {
        let (pa, pb) = (self.nodes[a].p, self.nodes[b].p);
        let length = dist(pa, pb);
        let backward = (w.backward)(pa, pb).max((w.backward)(pb, pa));
        self.edges.push(Edge {
            a,
            b,
            length,
            clearance,
            backward,
            weight: weight::weight(w.mu, w.gamma, backward, length, clearance),
        });
        self.edges.len() - 1
    }

    /// Node indices sorted by distance to `p` (ties by index), sorted lazily: a caller that
    /// stops after a few nodes pays for a partial selection, not a full sort.
    pub fn nearest(&self, p: P) -> Nearest {
        Nearest {
            keyed: self
                .nodes
                .iter()
                .enumerate()
                .map(|(i, n)| (dist(n.p, p), i))
                .collect(),
            sorted: 0,
            next: 0,
        }
    }
}

/// The iterator of [`Roadmap::nearest`].
pub struct Nearest {
    keyed: Vec<(f64, usize)>,
    /// `keyed[..sorted]` holds the smallest keys in order.
    sorted: usize,
    next: usize,
}

/// Nodes sorted per step of [`Nearest`].
const NEAREST_CHUNK: usize = 16;

impl Iterator for Nearest {
    type Item = usize;

    fn next(&mut self) -> Option<usize> {
        if self.next >= self.keyed.len() {
            return None;
        }
        if self.next == self.sorted {
            let cmp = |x: &(f64, usize), y: &(f64, usize)| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1));
            let tail = &mut self.keyed[self.sorted..];
            let m = NEAREST_CHUNK.min(tail.len());
            if m < tail.len() {
                tail.select_nth_unstable_by(m - 1, cmp);
            }
            tail[..m].sort_unstable_by(cmp);
            self.sorted += m;
        }
        self.next += 1;
        Some(self.keyed[self.next - 1].1)
    }
}

#[cfg(test)]
mod tests;
