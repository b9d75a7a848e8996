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
    /// Tolerance within which the free space's boundary was simplified for the Voronoi
    /// diagram, metres ([`voronoi::INPUT_TOLERANCE`], or [`voronoi::FALLBACK_TOLERANCE`]).
    pub input_tolerance: f64,
}

/// Edge-weight inputs: μ, γ and the backward fraction of the synthesis path between two node
/// positions.
pub struct Weighting<'a> {
    pub mu: f64,
    pub gamma: f64,
    pub backward: &'a dyn Fn(P, P) -> f64,
}

/// The GVG of a free space pruned to it, before weighting: nodes and chords `(a, b, clearance)`.
struct Gvg {
    nodes: Vec<Node>,
    chords: Vec<(usize, usize, f64)>,
}

impl Gvg {
    /// The diagram of `space`'s boundary simplified within `tolerance`, pruned to `space`: a
    /// chord is kept when its end points are inside and its exact clearance is positive.
    fn of(space: &FreeSpace, tolerance: f64) -> Result<Gvg, String> {
        let vedges =
            voronoi::primary_edges(&voronoi::simplified_boundary(&space.region, tolerance))?;
        let mut index: HashMap<usize, usize> = HashMap::new();
        let mut gvg = Gvg {
            nodes: Vec::new(),
            chords: Vec::new(),
        };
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
            let mut node = |(i, p): (usize, P), c: f64, nodes: &mut Vec<Node>| {
                *index.entry(i).or_insert_with(|| {
                    nodes.push(Node { p, clearance: c });
                    nodes.len() - 1
                })
            };
            let a = node(e.a, ends[0], &mut gvg.nodes);
            let b = node(e.b, ends[1], &mut gvg.nodes);
            gvg.chords.push((a, b, clearance));
        }
        Ok(gvg)
    }

    /// Whether every piece of `space` holds roadmap nodes and they form one component, as the
    /// GVG of a connected region does.
    fn keeps_pieces_whole(&self, space: &FreeSpace) -> bool {
        let mut parent: Vec<usize> = (0..self.nodes.len()).collect();
        fn root(parent: &mut [usize], mut i: usize) -> usize {
            while parent[i] != i {
                parent[i] = parent[parent[i]];
                i = parent[i];
            }
            i
        }
        for &(a, b, _) in &self.chords {
            let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
            parent[ra] = rb;
        }
        // The root of the first node met in each piece; any other root there is a split.
        let mut first: Vec<Option<usize>> = vec![None; space.pieces()];
        for (i, n) in self.nodes.iter().enumerate() {
            let Some(piece) = space.component(n.p) else {
                return false;
            };
            let r = root(&mut parent, i);
            match first[piece] {
                None => first[piece] = Some(r),
                Some(q) if q != r => return false,
                Some(_) => {}
            }
        }
        first.iter().all(Option::is_some)
    }
}

impl Roadmap {
    /// The GVG of `space`, pruned to it and weighted. Built from the boundary simplified within
    /// [`voronoi::INPUT_TOLERANCE`]; when that roadmap errs or leaves a piece of `space`
    /// without nodes or in several components, from the boundary simplified within
    /// [`voronoi::FALLBACK_TOLERANCE`].
    pub fn build(space: &FreeSpace, w: &Weighting<'_>) -> Result<Roadmap, String> {
        let (gvg, input_tolerance) = match Gvg::of(space, voronoi::INPUT_TOLERANCE) {
            Ok(g) if g.keeps_pieces_whole(space) => (g, voronoi::INPUT_TOLERANCE),
            _ => (
                Gvg::of(space, voronoi::FALLBACK_TOLERANCE)?,
                voronoi::FALLBACK_TOLERANCE,
            ),
        };
        let mut map = Roadmap {
            nodes: gvg.nodes,
            edges: Vec::with_capacity(gvg.chords.len()),
            input_tolerance,
        };
        for (a, b, clearance) in gvg.chords {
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
