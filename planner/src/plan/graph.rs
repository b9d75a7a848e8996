//! The search graph over (roadmap node, guiding landmark): every landmark's roadmap, connector
//! nodes in the switching regions, zero-cost switch edges between the two copies of a connector,
//! and the query's start and goal attached per landmark. Dijkstra finds the cheapest chain.

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

use crate::freespace::P;

/// A state of the search: a point guided by one landmark.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    pub landmark: usize,
    pub p: P,
}

/// An arc of the search graph.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arc {
    pub to: usize,
    pub weight: f64,
    /// Smallest distance to the guiding landmark's free-space boundary along the arc, metres
    /// (infinite for a switch, which does not move).
    pub clearance: f64,
}

/// The prebuilt part of the graph.
#[derive(Clone, Debug, Default)]
pub struct Graph {
    pub states: Vec<State>,
    pub arcs: Vec<Vec<Arc>>,
}

impl Graph {
    pub fn add_state(&mut self, s: State) -> usize {
        self.states.push(s);
        self.arcs.push(Vec::new());
        self.states.len() - 1
    }

    /// Adds the arc both ways.
    pub fn link(&mut self, a: usize, b: usize, weight: f64, clearance: f64) {
        self.arcs[a].push(Arc {
            to: b,
            weight,
            clearance,
        });
        self.arcs[b].push(Arc {
            to: a,
            weight,
            clearance,
        });
    }
}

/// The query's attachments: arcs from the start (index `n`) and into the goal (index `n + 1`),
/// where n is the number of prebuilt states.
#[derive(Clone, Debug, Default)]
pub struct Attach {
    /// (state, weight, clearance) of start → state arcs.
    pub from_start: Vec<(usize, f64, f64)>,
    /// state → goal arcs.
    pub to_goal: HashMap<usize, Vec<(f64, f64)>>,
    /// Direct start → goal arcs: (landmark, weight, clearance).
    pub direct: Vec<(usize, f64, f64)>,
}

#[derive(PartialEq)]
struct Item(f64, usize);
impl Eq for Item {}
impl Ord for Item {
    fn cmp(&self, o: &Self) -> Ordering {
        o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
    }
}
impl PartialOrd for Item {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// One hop of the cheapest chain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Hop {
    /// A prebuilt state, reached through an arc of the given clearance.
    State(usize, f64),
    /// The goal, reached from the previous hop (or directly from the start, guided by the
    /// landmark given) through an arc of the given clearance.
    Goal(Option<usize>, f64),
}

/// The cheapest chain start → goal (total weight, hops after the start), if any.
pub fn cheapest(g: &Graph, at: &Attach) -> Option<(f64, Vec<Hop>)> {
    let n = g.states.len();
    let (start, goal) = (n, n + 1);
    let mut dist = vec![f64::INFINITY; n + 2];
    // prev[v] = (u, clearance of u→v, direct landmark when u = start and v = goal)
    let mut prev: Vec<Option<(usize, f64, Option<usize>)>> = vec![None; n + 2];
    let mut heap = BinaryHeap::new();
    dist[start] = 0.0;
    heap.push(Item(0.0, start));
    while let Some(Item(d, u)) = heap.pop() {
        if d > dist[u] {
            continue;
        }
        if u == goal {
            break;
        }
        let mut relax =
            |v: usize, w: f64, c: f64, direct: Option<usize>, heap: &mut BinaryHeap<Item>| {
                let nd = d + w;
                if nd < dist[v] {
                    dist[v] = nd;
                    prev[v] = Some((u, c, direct));
                    heap.push(Item(nd, v));
                }
            };
        if u == start {
            for &(v, w, c) in &at.from_start {
                relax(v, w, c, None, &mut heap);
            }
            for &(k, w, c) in &at.direct {
                relax(goal, w, c, Some(k), &mut heap);
            }
        } else {
            for a in &g.arcs[u] {
                relax(a.to, a.weight, a.clearance, None, &mut heap);
            }
            if let Some(list) = at.to_goal.get(&u) {
                for &(w, c) in list {
                    relax(goal, w, c, None, &mut heap);
                }
            }
        }
    }
    if !dist[goal].is_finite() {
        return None;
    }
    let mut hops = Vec::new();
    let mut v = goal;
    while v != start {
        let (u, c, direct) = prev[v].expect("a reached state has a predecessor");
        hops.push(if v == goal {
            Hop::Goal(direct, c)
        } else {
            Hop::State(v, c)
        });
        v = u;
    }
    hops.reverse();
    Some((dist[goal], hops))
}
