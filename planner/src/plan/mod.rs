//! The planner among obstacles with one or several landmarks (paper §4.3, Algorithms 1 and 2;
//! `docs/planner.md` explains it with the equations).
//!
//! [`Planner::new`] does the heavy work once per scene: the collision-free set, every landmark's
//! free space ([`crate::freespace`]), its GVG roadmap ([`crate::roadmap`]) and the connector
//! nodes of the switching regions S_kl. [`Planner::plan`] answers a query: it retracts the start
//! and the goal onto the roadmaps, searches the cheapest chain over (node, guiding landmark),
//! turns each landmark's stretch into primitives by recursive subdivision, shortens the result
//! with random shortcuts and reports the path, its gaze schedule and statistics.
//!
//! Frames and units: world frame, metres, radians; time in milliseconds in [`PlanStats`].

mod convert;
mod graph;
mod json;
mod refine;

use std::time::{Duration, Instant};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::freespace::{Collision, FreeSpace, P, geometry::dist};
use crate::roadmap::{Roadmap, Weighting, weight::weight};
use crate::scene::Scene;
use crate::synthesis::{Direction, Fov, Kind, Pose, Segment, bearing, wrap};
use graph::{Attach, Graph, Hop, State};
use refine::{Counters, Failure, Polyline};

/// Roadmap nodes a start, goal or connector is tied to (the nearest ones reachable in a
/// straight line inside the free space).
pub const ATTACH_NODES: usize = 3;
/// Default time limit of one query.
pub const DEFAULT_TIME_LIMIT: Duration = Duration::from_secs(5);

/// Why the planner refused its input.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// The start or goal breaks the scene's rules (the same rules `[query]` is checked with).
    #[error("{field}: {reasons}")]
    BadPose {
        /// `start` or `goal`.
        field: &'static str,
        /// Every problem, separated by "; ".
        reasons: String,
    },
    /// A landmark's roadmap could not be built.
    #[error("landmark {landmark}: {reason}")]
    Roadmap { landmark: String, reason: String },
}

/// Options of one query.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanOptions {
    /// Seed of the shortcut generator (ChaCha8): the same seed gives the same plan.
    pub seed: u64,
    /// Random shortcut attempts.
    pub shortcut_iterations: usize,
    /// Time limit of the query; reaching it is reported in [`PlanStats::time_limit_hit`].
    pub time_limit: Duration,
}

impl PlanOptions {
    /// The scene's `[planner]` seed and shortcut count, with [`DEFAULT_TIME_LIMIT`].
    pub fn from_scene(scene: &Scene) -> PlanOptions {
        PlanOptions {
            seed: scene.planner.seed,
            shortcut_iterations: scene.planner.shortcut_iterations as usize,
            time_limit: DEFAULT_TIME_LIMIT,
        }
    }
}

/// Whether the query was served.
#[derive(Clone, Debug, PartialEq)]
pub enum Status {
    Ok,
    /// No path: `reason` names the point or the components at fault.
    NoPath {
        reason: String,
    },
}

/// One primitive of a plan and the landmark (scene order) that guides it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanSegment {
    pub segment: Segment,
    pub landmark: usize,
}

/// A stretch of travelled length `s_from`..`s_to` (metres) during which `landmark` is looked at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GazeInterval {
    pub s_from: f64,
    pub s_to: f64,
    pub landmark: usize,
}

pub use crate::footprints::{Foot, Footprint};

/// Size of one landmark's roadmap.
#[derive(Clone, Debug, PartialEq)]
pub struct RoadmapStats {
    pub landmark: String,
    pub nodes: usize,
    pub edges: usize,
    /// Connector nodes added to this roadmap from the switching regions.
    pub connectors: usize,
}

/// What the planner did and how long it took (milliseconds).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlanStats {
    pub free_space_ms: f64,
    pub roadmap_ms: f64,
    pub connector_ms: f64,
    pub attach_ms: f64,
    pub search_ms: f64,
    pub subdivide_ms: f64,
    pub shortcut_ms: f64,
    pub query_ms: f64,
    pub roadmaps: Vec<RoadmapStats>,
    /// Pieces split at their midpoint during subdivision.
    pub subdivisions: usize,
    /// The largest proven depth bound of the runs and the deepest level reached.
    pub depth_bound: u32,
    pub depth_reached: u32,
    pub synthesis_calls: usize,
    pub shortcuts_tried: usize,
    pub shortcuts_accepted: usize,
    /// Changes of guiding landmark along the path.
    pub switches: usize,
    pub time_limit_hit: bool,
}

/// A plan: the path (consecutive, continuous primitives), its cost, the gaze schedule, the
/// footprints and the statistics.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    pub status: Status,
    pub pieces: Vec<PlanSegment>,
    /// Σ length × (Q when backward), metres.
    pub cost: f64,
    /// Distance travelled, metres.
    pub length: f64,
    /// Backward length / length.
    pub backward_fraction: f64,
    pub gaze: Vec<GazeInterval>,
    /// The footprints along the path (`planner::footprints`, the one generator), empty when
    /// there is no path.
    pub footprints: Vec<Footprint>,
    pub stats: PlanStats,
    /// Landmark names in scene order (for the JSON form).
    pub landmark_names: Vec<String>,
    /// Landmark planar positions in scene order, metres (for sampling).
    pub landmark_xy: Vec<[f64; 2]>,
}

/// The planner of one scene: free spaces, roadmaps and the search graph, built once.
#[derive(Clone, Debug)]
pub struct Planner {
    scene: Scene,
    fov: Fov,
    collision: Collision,
    spaces: Vec<FreeSpace>,
    roadmaps: Vec<Roadmap>,
    graph: Graph,
    /// First search state of each landmark's roadmap nodes.
    offsets: Vec<usize>,
    build: PlanStats,
}

/// Search weight of a gaze switch. A switch costs no length, but a zero weight lets the search
/// alternate between landmarks whose roadmap weights differ by rounding (six switches where two
/// suffice on the three-landmark scene); this weight, that of 0.5 m of free roadmap, prefers
/// the route with fewer switches among near-equal ones.
const SWITCH_WEIGHT: f64 = 0.5;

/// Spacing of the grid of off-roadmap connector candidates (metres).
const GRID_STEP: f64 = 0.1;
/// Most cells of that grid for one pair of landmarks: over a box wider than 100 m × 100 m the
/// spacing grows past [`GRID_STEP`], so that the grid's memory and time stay bounded on scenes
/// as wide as the coordinate range allows (`scene::ranges`).
const GRID_CELLS: f64 = 1e6;
/// Off-roadmap connectors per ordered pair of landmarks, about (each cluster of the grid gets at
/// least one).
const GRID_CONNECTORS: usize = 24;

/// The bounding box of the overlap of two free spaces' bounding boxes, if any.
fn bounding_box_of_intersection(a: &FreeSpace, b: &FreeSpace) -> Option<(P, P)> {
    use geo::BoundingRect;
    let (ra, rb) = (a.region.bounding_rect()?, b.region.bounding_rect()?);
    let lo = [ra.min().x.max(rb.min().x), ra.min().y.max(rb.min().y)];
    let hi = [ra.max().x.min(rb.max().x), ra.max().y.min(rb.max().y)];
    (lo[0] < hi[0] && lo[1] < hi[1]).then_some((lo, hi))
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

fn backward_fraction(path: &crate::synthesis::Path) -> f64 {
    let len = path.length();
    if len <= 0.0 {
        return 0.0;
    }
    let back: f64 = path
        .segments()
        .iter()
        .filter(|s| s.direction == Direction::Backward)
        .map(|s| s.length)
        .sum();
    back / len
}

impl Planner {
    /// Builds every landmark's free space and roadmap and the connectors between them.
    pub fn new(scene: &Scene) -> Result<Planner, PlanError> {
        let fov = convert::fov(scene);
        let t = Instant::now();
        let collision = Collision::new(scene);
        let spaces: Vec<FreeSpace> = (0..scene.landmarks.len())
            .map(|k| FreeSpace::new(scene, k, &collision))
            .collect();
        let mut build = PlanStats {
            free_space_ms: ms(t),
            ..Default::default()
        };
        let t = Instant::now();
        let (mu, gamma) = (scene.planner.mu, scene.planner.gamma);
        let mut roadmaps = Vec::with_capacity(spaces.len());
        for (k, space) in spaces.iter().enumerate() {
            let f = |a: P, b: P| {
                convert::shortest(
                    scene,
                    k,
                    convert::centred_pose(scene, k, a),
                    convert::centred_pose(scene, k, b),
                )
                .map_or(1.0, |p| backward_fraction(&p))
            };
            let w = Weighting {
                mu,
                gamma,
                backward: &f,
            };
            let map = Roadmap::build(space, &w).map_err(|reason| PlanError::Roadmap {
                landmark: scene.landmarks[k].name.clone(),
                reason,
            })?;
            roadmaps.push(map);
        }
        build.roadmap_ms = ms(t);
        let mut graph = Graph::default();
        let mut offsets = Vec::new();
        for (k, map) in roadmaps.iter().enumerate() {
            offsets.push(graph.states.len());
            for n in &map.nodes {
                graph.add_state(State {
                    landmark: k,
                    p: n.p,
                });
            }
            for e in &map.edges {
                let o = offsets[k];
                graph.link(o + e.a, o + e.b, e.weight, e.clearance);
            }
        }
        let mut planner = Planner {
            scene: scene.clone(),
            fov,
            collision,
            spaces,
            roadmaps,
            graph,
            offsets,
            build,
        };
        let t = Instant::now();
        let connectors = planner.connect_landmarks();
        planner.build.connector_ms = ms(t);
        planner.build.roadmaps = (0..planner.roadmaps.len())
            .map(|k| RoadmapStats {
                landmark: scene.landmarks[k].name.clone(),
                nodes: planner.roadmaps[k].nodes.len(),
                edges: planner.roadmaps[k].edges.len(),
                connectors: connectors[k],
            })
            .collect();
        Ok(planner)
    }

    /// The scene the planner was built for.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The scene's `[query]` start and goal as poses, if it has one.
    pub fn scene_query(&self) -> Option<(Pose, Pose)> {
        self.scene
            .query
            .map(|q| (convert::pose(q.start), convert::pose(q.goal)))
    }

    /// The free space of each landmark, scene order.
    pub fn free_spaces(&self) -> &[FreeSpace] {
        &self.spaces
    }

    /// The roadmap of each landmark, scene order.
    pub fn roadmaps(&self) -> &[Roadmap] {
        &self.roadmaps
    }

    /// The collision-free set of robot centres (bounds shrunk and obstacles dilated by the
    /// radius).
    pub fn collision_region(&self) -> &geo::MultiPolygon<f64> {
        &self.collision.region
    }

    /// Whether at `p` a rotation in place can hand the gaze from landmark `k` to `l` keeping one
    /// in view: the directions to both differ by at most the field of view's aperture.
    pub(super) fn switchable(&self, p: P, k: usize, l: usize) -> bool {
        let (a, b) = (
            convert::landmark_xy(&self.scene, k),
            convert::landmark_xy(&self.scene, l),
        );
        let d = wrap((b[1] - p[1]).atan2(b[0] - p[0]) - (a[1] - p[1]).atan2(a[0] - p[0]));
        d.abs() <= (self.fov.max - self.fov.min) * (1.0 - 1e-9)
    }

    /// Connector nodes: each roadmap-k node inside S_kl becomes a state guided by l, tied to l's
    /// roadmap, with a zero-cost switch to its k twin. Returns connectors per landmark.
    #[allow(clippy::needless_range_loop)]
    fn connect_landmarks(&mut self) -> Vec<usize> {
        let n = self.spaces.len();
        let mut count = vec![0; n];
        for k in 0..n {
            for l in 0..n {
                if k == l {
                    continue;
                }
                for i in 0..self.roadmaps[k].nodes.len() {
                    let p = self.roadmaps[k].nodes[i].p;
                    if !self.spaces[l].contains(p) || !self.switchable(p, k, l) {
                        continue;
                    }
                    let pose = convert::centred_pose(&self.scene, l, p);
                    let ties = self.attach(l, pose, true);
                    if ties.is_empty() {
                        continue;
                    }
                    let s = self.graph.add_state(State { landmark: l, p });
                    for (t, w, c) in ties {
                        self.graph.link(s, t, w, c);
                    }
                    self.graph
                        .link(self.offsets[k] + i, s, SWITCH_WEIGHT, f64::INFINITY);
                    count[l] += 1;
                }
                count[l] += self.connect_off_roadmap(k, l);
            }
        }
        count
    }

    /// Connectors off the roadmap: a switching region S_kl may hold no node of roadmap k (it
    /// can be a thin sliver beside the GVG). Points of a grid over F_k ∩ F_l inside S_kl are
    /// tied to both roadmaps like a goal of k and a start of l, with a zero-cost switch between
    /// the two. The grid's points fall into clusters (4-connected on the grid, in the same
    /// pieces of F_k and F_l); every cluster gets connectors, in proportion to its size and at
    /// least one, about [`GRID_CONNECTORS`] per ordered pair in all. A cluster's candidates are
    /// tried in a spread order until its share is tied to both roadmaps.
    fn connect_off_roadmap(&mut self, k: usize, l: usize) -> usize {
        let Some((lo, hi)) = bounding_box_of_intersection(&self.spaces[k], &self.spaces[l]) else {
            return 0;
        };
        let step = GRID_STEP.max(((hi[0] - lo[0]) * (hi[1] - lo[1]) / GRID_CELLS).sqrt());
        let (nx, ny) = (
            ((hi[0] - lo[0]) / step).floor() as usize + 1,
            ((hi[1] - lo[1]) / step).floor() as usize + 1,
        );
        let at = |ix: usize, iy: usize| {
            [
                lo[0] + step * (ix as f64 + 0.5),
                lo[1] + step * (iy as f64 + 0.5),
            ]
        };
        // Per grid cell: the pieces of F_k and F_l holding it, when it is a candidate.
        let mut cell: Vec<Option<(usize, usize)>> = vec![None; nx * ny];
        let mut total = 0;
        let xs: Vec<f64> = (0..nx).map(|ix| at(ix, 0)[0]).collect();
        for iy in 0..ny {
            let y = at(0, iy)[1];
            let in_k = self.spaces[k].components_on_row(y, &xs);
            let in_l = self.spaces[l].components_on_row(y, &xs);
            for ix in 0..nx {
                if let (Some(a), Some(b)) = (in_k[ix], in_l[ix])
                    && self.switchable(at(ix, iy), k, l)
                {
                    cell[ix * ny + iy] = Some((a, b));
                    total += 1;
                }
            }
        }
        if total == 0 {
            return 0;
        }
        let mut cluster = vec![usize::MAX; nx * ny];
        let mut clusters: Vec<Vec<P>> = Vec::new();
        for start in 0..nx * ny {
            if cell[start].is_none() || cluster[start] != usize::MAX {
                continue;
            }
            let id = clusters.len();
            let mut members = Vec::new();
            let mut stack = vec![start];
            cluster[start] = id;
            while let Some(c) = stack.pop() {
                let (ix, iy) = (c / ny, c % ny);
                members.push(at(ix, iy));
                let neighbours = [
                    (ix.wrapping_sub(1), iy),
                    (ix + 1, iy),
                    (ix, iy.wrapping_sub(1)),
                    (ix, iy + 1),
                ];
                for (jx, jy) in neighbours {
                    if jx >= nx || jy >= ny {
                        continue;
                    }
                    let d = jx * ny + jy;
                    if cluster[d] == usize::MAX && cell[d] == cell[c] {
                        cluster[d] = id;
                        stack.push(d);
                    }
                }
            }
            clusters.push(members);
        }
        let mut added = 0;
        for members in clusters {
            let share = (GRID_CONNECTORS * members.len()).div_ceil(total).max(1);
            let stride = members.len().div_ceil(share).max(1);
            // Spread order: every stride-th point first, then the ones in between.
            let order = (0..stride).flat_map(|r| members.iter().skip(r).step_by(stride));
            let mut placed = 0;
            for (tried, &p) in order.enumerate() {
                if placed >= share || tried >= 4 * share {
                    break;
                }
                let into_k = self.attach(k, convert::centred_pose(&self.scene, k, p), false);
                let out_of_l = self.attach(l, convert::centred_pose(&self.scene, l, p), true);
                if into_k.is_empty() || out_of_l.is_empty() {
                    continue;
                }
                let sk = self.graph.add_state(State { landmark: k, p });
                for (t, w, c) in into_k {
                    self.graph.link(sk, t, w, c);
                }
                let sl = self.graph.add_state(State { landmark: l, p });
                for (t, w, c) in out_of_l {
                    self.graph.link(sl, t, w, c);
                }
                self.graph.link(sk, sl, SWITCH_WEIGHT, f64::INFINITY);
                placed += 1;
            }
            added += placed;
        }
        added
    }

    /// Ties `pose` to up to [`ATTACH_NODES`] nodes of landmark k's roadmap reachable in a
    /// straight line; those whose synthesis path is valid are preferred. Returns
    /// (state, weight, clearance); `outward` is the direction pose → node.
    fn attach(&self, k: usize, pose: Pose, outward: bool) -> Vec<(usize, f64, f64)> {
        let p = [pose.x, pose.y];
        let space = &self.spaces[k];
        let map = &self.roadmaps[k];
        let v = crate::freespace::Validator {
            space,
            fov: self.fov,
        };
        let mut valid = Vec::new();
        let mut visible = Vec::new();
        for i in map.nearest(p) {
            if visible.len() >= ATTACH_NODES {
                break;
            }
            let q = map.nodes[i].p;
            if !space.segment_free(p, q) {
                continue;
            }
            let c = space.segment_clearance_below(p, q, map.nodes[i].clearance);
            let node = convert::centred_pose(&self.scene, k, q);
            let (a, b) = if outward { (pose, node) } else { (node, pose) };
            let path = convert::shortest(&self.scene, k, a, b);
            let f = path.as_ref().map_or(1.0, backward_fraction);
            let w = weight(
                self.scene.planner.mu,
                self.scene.planner.gamma,
                f,
                dist(p, q),
                c,
            );
            let entry = (self.offsets[k] + i, w, c);
            if path.is_some_and(|path| v.path(path.segments())) {
                valid.push(entry);
            }
            visible.push(entry);
        }
        if valid.is_empty() { visible } else { valid }
    }

    /// Landmarks that can guide the robot at `pose`: inside their free space and in the field of
    /// view at its heading.
    fn guides(&self, pose: Pose) -> Vec<usize> {
        (0..self.spaces.len())
            .filter(|&k| {
                let phi = bearing(pose, convert::landmark_xy(&self.scene, k));
                self.spaces[k].contains([pose.x, pose.y])
                    && phi >= self.fov.min
                    && phi <= self.fov.max
            })
            .collect()
    }

    /// Why no landmark can guide the robot at `pose` (named `what`).
    fn unseen(&self, what: &str, pose: Pose) -> String {
        let p = [pose.x, pose.y];
        let parts: Vec<String> = self
            .scene
            .landmarks
            .iter()
            .enumerate()
            .map(|(k, l)| {
                let lp = convert::landmark_xy(&self.scene, k);
                let phi = bearing(pose, lp);
                let why = if !self.collision.contains(p) {
                    "too close to an obstacle or the bounds".to_string()
                } else if let Some(why) = crate::freespace::sight::problem(l, p, &self.scene) {
                    why
                } else if phi < self.fov.min || phi > self.fov.max {
                    format!("bearing {:.1}° outside the field of view", phi.to_degrees())
                } else {
                    "outside its free space".to_string()
                };
                format!("{} {why}", l.name)
            })
            .collect();
        format!(
            "no landmark can guide the {what} ({:.3}, {:.3}, {:.1}°): {}",
            pose.x,
            pose.y,
            pose.theta.to_degrees(),
            parts.join("; ")
        )
    }

    /// Why the search found no chain from the start (guided by `gs`) to the goal (`gg`).
    fn unconnected(&self, ps: P, gs: &[usize], pg: P, gg: &[usize]) -> String {
        let pieces = |p: P, guides: &[usize]| -> Vec<(usize, Option<usize>)> {
            guides
                .iter()
                .map(|&k| (k, self.spaces[k].component(p)))
                .collect()
        };
        let (start, goal) = (pieces(ps, gs), pieces(pg, gg));
        no_path_reason(
            &start,
            &goal,
            |k| self.scene.landmarks[k].name.as_str(),
            |k| self.roadmaps[k].input_tolerance,
        )
    }

    fn no_path(&self, reason: String, stats: PlanStats) -> Plan {
        Plan {
            status: Status::NoPath { reason },
            pieces: Vec::new(),
            cost: 0.0,
            length: 0.0,
            backward_fraction: 0.0,
            gaze: Vec::new(),
            footprints: Vec::new(),
            stats,
            landmark_names: self.names(),
            landmark_xy: self.xy(),
        }
    }

    fn xy(&self) -> Vec<[f64; 2]> {
        (0..self.scene.landmarks.len())
            .map(|k| convert::landmark_xy(&self.scene, k))
            .collect()
    }

    fn names(&self) -> Vec<String> {
        self.scene
            .landmarks
            .iter()
            .map(|l| l.name.clone())
            .collect()
    }

    /// Plans from `start` to `goal` (world poses). A start or goal breaking the scene's rules is
    /// an error; a well-formed query that cannot be served gives a plan with
    /// [`Status::NoPath`].
    pub fn plan(&self, start: Pose, goal: Pose, options: &PlanOptions) -> Result<Plan, PlanError> {
        let t0 = Instant::now();
        let deadline = || t0.elapsed() > options.time_limit;
        for (field, p) in [("start", start), ("goal", goal)] {
            let problems = self.scene.pose_problems(convert::config(p));
            if !problems.is_empty() {
                return Err(PlanError::BadPose {
                    field,
                    reasons: problems.join("; "),
                });
            }
        }
        let mut stats = self.build.clone();
        let t = Instant::now();
        let (gs, gg) = (self.guides(start), self.guides(goal));
        if gs.is_empty() {
            return Ok(self.no_path(self.unseen("start", start), stats));
        }
        if gg.is_empty() {
            return Ok(self.no_path(self.unseen("goal", goal), stats));
        }
        let mut at = Attach::default();
        for &k in &gs {
            at.from_start.extend(self.attach(k, start, true));
        }
        for &k in &gg {
            for (s, w, c) in self.attach(k, goal, false) {
                at.to_goal.entry(s).or_default().push((w, c));
            }
        }
        let (ps, pg) = ([start.x, start.y], [goal.x, goal.y]);
        for &k in gs.iter().filter(|k| gg.contains(k)) {
            if self.spaces[k].segment_free(ps, pg) {
                let path = convert::shortest(&self.scene, k, start, goal);
                let f = path.as_ref().map_or(1.0, backward_fraction);
                let c = self.spaces[k].segment_clearance(ps, pg);
                let w = weight(
                    self.scene.planner.mu,
                    self.scene.planner.gamma,
                    f,
                    dist(ps, pg),
                    c,
                );
                at.direct.push((k, w, c));
            }
        }
        stats.attach_ms = ms(t);
        let t = Instant::now();
        let found = graph::cheapest(&self.graph, &at);
        stats.search_ms = ms(t);
        let Some((_, hops)) = found else {
            let reason = self.unconnected(ps, &gs, pg, &gg);
            stats.query_ms = ms(t0);
            return Ok(self.no_path(reason, stats));
        };
        // Runs of one guiding landmark: (landmark, points, clearance, start pose, end pose).
        let first = match hops[0] {
            Hop::State(s, _) => self.graph.states[s].landmark,
            Hop::Goal(k, _) => k.expect("a direct arc names its landmark"),
        };
        let mut runs: Vec<(usize, Vec<P>, f64, Pose, Pose)> = Vec::new();
        let mut cur = (first, vec![ps], f64::INFINITY, start);
        for hop in &hops {
            match *hop {
                Hop::State(s, c) => {
                    let st = self.graph.states[s];
                    if st.landmark == cur.0 {
                        cur.1.push(st.p);
                        cur.2 = cur.2.min(c);
                    } else {
                        let end = convert::centred_pose(&self.scene, cur.0, st.p);
                        runs.push((cur.0, cur.1, cur.2, cur.3, end));
                        let begin = convert::centred_pose(&self.scene, st.landmark, st.p);
                        cur = (st.landmark, vec![st.p], f64::INFINITY, begin);
                    }
                }
                Hop::Goal(_, c) => {
                    cur.1.push(pg);
                    cur.2 = cur.2.min(c);
                }
            }
        }
        runs.push((cur.0, cur.1, cur.2, cur.3, goal));
        stats.switches = runs.len() - 1;
        let t = Instant::now();
        let mut counters = Counters::default();
        let mut pieces: Vec<PlanSegment> = Vec::new();
        let half = self.fov.max.min(-self.fov.min);
        for (i, (k, points, clearance, a, b)) in runs.iter().enumerate() {
            if i > 0 {
                let prev = &runs[i - 1];
                pieces.extend(switch_rotation(prev.0, prev.4, *k, *a));
            }
            let line = Polyline::new(points.clone());
            let len = line.length();
            counters.bound =
                refine::depth_bound(self.scene.planner.q_backward, len, *clearance, half);
            stats.depth_bound = stats.depth_bound.max(counters.bound);
            let done = self.subdivide(
                *k,
                &line,
                (0.0, *a),
                (len, *b),
                0,
                &mut counters,
                &deadline,
                &mut pieces,
            );
            if let Err(fail) = done {
                stats.subdivide_ms = ms(t);
                stats.subdivisions = counters.subdivisions;
                stats.depth_reached = counters.deepest;
                stats.synthesis_calls = counters.synthesis_calls;
                let reason = match fail {
                    Failure::Time => {
                        stats.time_limit_hit = true;
                        format!(
                            "time limit of {:.3} s reached while subdividing the path",
                            options.time_limit.as_secs_f64()
                        )
                    }
                    Failure::Depth { at } => format!(
                        "subdivision reached its depth bound {} near ({:.3}, {:.3}) guided by {}",
                        counters.bound, at[0], at[1], self.scene.landmarks[*k].name
                    ),
                };
                stats.query_ms = ms(t0);
                return Ok(self.no_path(reason, stats));
            }
        }
        stats.subdivide_ms = ms(t);
        let t = Instant::now();
        let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
        stats.time_limit_hit = self.shortcut(
            &mut pieces,
            options.shortcut_iterations,
            &mut rng,
            &mut counters,
            &deadline,
        );
        stats.shortcut_ms = ms(t);
        pieces.retain(|p| match p.segment.kind {
            Kind::Rotate => p.segment.turn() != 0.0,
            _ => p.segment.length > 0.0,
        });
        stats.subdivisions = counters.subdivisions;
        stats.depth_reached = counters.deepest;
        stats.synthesis_calls = counters.synthesis_calls;
        stats.shortcuts_tried = counters.shortcuts_tried;
        stats.shortcuts_accepted = counters.shortcuts_accepted;
        stats.query_ms = ms(t0);
        Ok(self.assemble(start, pieces, stats))
    }

    fn assemble(&self, start: Pose, pieces: Vec<PlanSegment>, stats: PlanStats) -> Plan {
        let cost = pieces.iter().map(|p| p.segment.cost).sum();
        let length: f64 = pieces.iter().map(|p| p.segment.length).sum();
        let back: f64 = pieces
            .iter()
            .filter(|p| p.segment.direction == Direction::Backward)
            .map(|p| p.segment.length)
            .sum();
        let mut gaze: Vec<GazeInterval> = Vec::new();
        let mut s = 0.0;
        for p in &pieces {
            let s_to = s + p.segment.length;
            match gaze.last_mut() {
                Some(g) if g.landmark == p.landmark => g.s_to = s_to,
                _ => gaze.push(GazeInterval {
                    s_from: s,
                    s_to,
                    landmark: p.landmark,
                }),
            }
            s = s_to;
        }
        let along: Vec<_> = pieces
            .iter()
            .map(|p| (p.segment, convert::landmark_xy(&self.scene, p.landmark)))
            .collect();
        // A plan's segments are continuous and finite by construction, so placing can only
        // fail on a broken invariant: say so in the plan rather than panic.
        let (footprints, status) = match crate::footprints::footprints(
            start,
            &along,
            &crate::footprints::Stepping::from_robot(&self.scene.robot),
        ) {
            Ok(f) => (f, Status::Ok),
            Err(e) => (
                Vec::new(),
                Status::NoPath {
                    reason: format!("footprints: {e}"),
                },
            ),
        };
        Plan {
            status,
            pieces,
            cost,
            length,
            backward_fraction: if length > 0.0 { back / length } else { 0.0 },
            gaze,
            footprints,
            stats,
            landmark_names: self.names(),
            landmark_xy: self.xy(),
        }
    }
}

/// The rotation in place that hands the gaze from landmark `k` (heading of `from`) to `l`
/// (heading of `to`, same position): it turns through the heading halfway between, where both
/// bearings are in the field of view, guided by k before it and by l after.
pub(super) fn switch_rotation(k: usize, from: Pose, l: usize, to: Pose) -> Vec<PlanSegment> {
    let d = wrap(to.theta - from.theta);
    let mid = Pose {
        theta: wrap(from.theta + 0.5 * d),
        ..from
    };
    let rot = |a: Pose, b: Pose, landmark: usize| PlanSegment {
        segment: Segment {
            kind: Kind::Rotate,
            direction: Direction::InPlace,
            length: 0.0,
            cost: 0.0,
            start: a,
            end: b,
        },
        landmark,
    };
    vec![rot(from, mid, k), rot(mid, to, l)]
}

/// The no-path reason for start and goal seen in the (landmark, piece of its free space) pairs
/// `start` and `goal` (`None`: the point lies on no piece). When they share a piece, the free
/// spaces do connect them and the roadmap of that piece is what is split (its Voronoi input
/// was simplified within `tolerance(k)` metres); otherwise they lie in different components.
fn no_path_reason<'a>(
    start: &[(usize, Option<usize>)],
    goal: &[(usize, Option<usize>)],
    name: impl Fn(usize) -> &'a str,
    tolerance: impl Fn(usize) -> f64,
) -> String {
    let shared = start
        .iter()
        .find(|&&(k, c)| c.is_some() && goal.contains(&(k, c)));
    if let Some(&(k, Some(c))) = shared {
        return format!(
            "start and goal lie in the same piece of {}'s free space (piece {c}), but its roadmap does not connect them there: the Voronoi graph of that piece is split (input simplified within {} m)",
            name(k),
            tolerance(k)
        );
    }
    let list = |pairs: &[(usize, Option<usize>)]| -> String {
        pairs
            .iter()
            .map(|&(k, c)| {
                let c = c.map_or("?".into(), |c| c.to_string());
                format!("{} piece {c}", name(k))
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    format!(
        "start and goal lie in different components of the landmarks' free spaces, joined through the switching regions: start in {}; goal in {}",
        list(start),
        list(goal)
    )
}

#[cfg(test)]
mod tests;
