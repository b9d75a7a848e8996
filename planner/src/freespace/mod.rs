//! Free space per landmark (paper §4.3.1, Algorithm 1 step 1): where the robot centre may be
//! while landmark k guides it. It is the walkable rectangle shrunk by the robot radius, minus the
//! obstacles dilated by the radius, minus the shadows the **undilated** obstacles cast from the
//! landmark, inside the sensor's range annulus and, for a landmark with a facing, inside its
//! incidence cone. Curved pieces are polygons on the safe side ([`shapes`]), so the polygonal
//! free space lies inside the true one; everything downstream (roadmaps, primitive validity)
//! works on these polygons exactly.
//!
//! Units: world frame, metres, radians.

pub mod geometry;
pub(crate) mod shapes;
pub mod sight;
pub mod validity;

use geo::{BooleanOps, MultiPolygon};

pub use geometry::P;
pub use shapes::{CORNER_SIDES, RANGE_SIDES};
pub use validity::Validator;

use crate::scene::Scene;
use geometry::{Nearest, dist, inside, segments_meet};

/// Where the robot centre may be regardless of landmarks: the shrunk bounds minus the dilated
/// obstacles. Built once per scene.
#[derive(Clone, Debug)]
pub struct Collision {
    /// The collision-free set, a polygon with holes (possibly several pieces).
    pub region: MultiPolygon<f64>,
    edges: Vec<[P; 2]>,
}

impl Collision {
    /// Builds the collision-free set of `scene` (robot disc inside the bounds, outside every
    /// obstacle).
    pub fn new(scene: &Scene) -> Collision {
        let r = scene.robot.radius;
        let region = match shapes::shrunk_bounds(&scene.bounds, r) {
            None => MultiPolygon(vec![]),
            Some(b) => {
                let parts: Vec<MultiPolygon<f64>> = scene
                    .obstacles
                    .iter()
                    .map(|o| shapes::dilated(o, r))
                    .collect();
                let blocked = geo::unary_union(parts.iter().flat_map(|m| m.0.iter()));
                shapes::minus(&MultiPolygon(vec![b]), &blocked)
            }
        };
        let edges = boundary(&region);
        Collision { region, edges }
    }

    /// Whether `p` is collision-free (strictly inside the polygonal set).
    pub fn contains(&self, p: P) -> bool {
        inside(p, &self.edges)
    }
}

/// The free space of one landmark.
#[derive(Clone, Debug)]
pub struct FreeSpace {
    /// Index of the landmark in scene order.
    pub landmark: usize,
    /// Its planar position, metres.
    pub position: P,
    /// The free space, a polygon with holes (possibly several pieces: its components).
    pub region: MultiPolygon<f64>,
    edges: Vec<[P; 2]>,
    /// The boundary edges of each piece of `region`: a range of `edges` (stored piece by piece).
    piece_edges: Vec<std::ops::Range<usize>>,
}

impl FreeSpace {
    /// The free space of landmark `k` of `scene`, from the scene's collision-free set.
    pub fn new(scene: &Scene, k: usize, collision: &Collision) -> FreeSpace {
        let l = &scene.landmarks[k];
        let c = [l.position[0], l.position[1]];
        let b = &scene.bounds;
        let far = [b.min, b.max, [b.min[0], b.max[1]], [b.max[0], b.min[1]]]
            .iter()
            .map(|q| dist(*q, c))
            .fold(0.0, f64::max)
            * 2.0
            + 1.0;
        // a tag column is seen from where any of its faces is
        let mut region: Option<MultiPolygon<f64>> = None;
        for sight in sight::sights(l, &scene.robot) {
            let mut part = collision.region.clone();
            for keep in sight.kept(far) {
                part = part.intersection(&MultiPolygon(vec![keep]));
            }
            let removed = sight.removed_union(scene, far);
            let part = shapes::minus(&part, &removed);
            region = Some(match region {
                None => part,
                Some(r) => r.union(&part),
            });
        }
        let region = region.expect("a landmark has at least one sight rule");
        let mut edges = Vec::new();
        let mut piece_edges = Vec::with_capacity(region.0.len());
        for poly in &region.0 {
            let piece = boundary(&MultiPolygon(vec![poly.clone()]));
            let start = edges.len();
            edges.extend(piece);
            piece_edges.push(start..edges.len());
        }
        FreeSpace {
            landmark: k,
            position: c,
            region,
            edges,
            piece_edges,
        }
    }

    /// The boundary segments of the free space (outer rings and holes of every piece).
    pub fn edges(&self) -> &[[P; 2]] {
        &self.edges
    }

    /// Whether `p` lies strictly inside the free space (even-odd rule over its boundary).
    pub fn contains(&self, p: P) -> bool {
        inside(p, &self.edges)
    }

    /// The number of pieces (connected components) of the free space.
    pub fn pieces(&self) -> usize {
        self.piece_edges.len()
    }

    /// The piece (connected component) of the free space containing `p`, if any.
    pub fn component(&self, p: P) -> Option<usize> {
        if !self.contains(p) {
            return None;
        }
        self.piece_edges
            .iter()
            .position(|r| inside(p, &self.edges[r.clone()]))
    }

    /// [`FreeSpace::component`] of every point `(x, y)` for `x` in `xs`, all on one row `y`:
    /// each piece's boundary crossings of the row are found once and sorted, and a point's
    /// parity is the count of crossings to its right (the even-odd rule of
    /// [`FreeSpace::contains`], with the same crossing abscissae, so the answers are the same).
    pub fn components_on_row(&self, y: f64, xs: &[f64]) -> Vec<Option<usize>> {
        let rows: Vec<Vec<f64>> = self
            .piece_edges
            .iter()
            .map(|r| {
                let mut cross: Vec<f64> = self.edges[r.clone()]
                    .iter()
                    .filter(|[a, b]| (a[1] > y) != (b[1] > y))
                    .map(|[a, b]| a[0] + (y - a[1]) / (b[1] - a[1]) * (b[0] - a[0]))
                    .collect();
                cross.sort_unstable_by(f64::total_cmp);
                cross
            })
            .collect();
        xs.iter()
            .map(|&x| {
                // Crossings strictly right of x, per piece.
                let odd: Vec<bool> = rows
                    .iter()
                    .map(|c| (c.len() - c.partition_point(|&v| v <= x)) % 2 == 1)
                    .collect();
                let inside = odd.iter().fold(false, |acc, &o| acc ^ o);
                if inside {
                    odd.iter().position(|&o| o)
                } else {
                    None
                }
            })
            .collect()
    }

    /// Distance from `p` to the free space's boundary, metres.
    pub fn clearance(&self, p: P) -> f64 {
        let mut n = Nearest::new();
        for [a, b] in &self.edges {
            n.offer(p, *a, *b);
        }
        n.distance()
    }

    /// Distance from the segment `a`–`b` to the boundary, metres (0 when it touches it).
    /// Boundary edges whose bounding box lies farther from the segment's than the nearest
    /// edge so far are skipped.
    pub fn segment_clearance(&self, a: P, b: P) -> f64 {
        self.segment_clearance_below(a, b, f64::INFINITY)
    }

    /// [`FreeSpace::segment_clearance`] given an upper bound of it (such as an end point's
    /// clearance): edges whose bounding box lies farther than the bound are skipped from the
    /// start. The answer is the same, the bound only prunes.
    pub fn segment_clearance_below(&self, a: P, b: P, bound: f64) -> f64 {
        let (lo, hi) = bbox(a, b);
        let mut best = Nearest::new();
        let cut = bound * (1.0 + 1e-9);
        let cut2 = cut * cut;
        for [c, d] in &self.edges {
            let (clo, chi) = bbox(*c, *d);
            let gx = (clo[0] - hi[0]).max(lo[0] - chi[0]).max(0.0);
            let gy = (clo[1] - hi[1]).max(lo[1] - chi[1]).max(0.0);
            let g2 = gx * gx + gy * gy;
            if g2 > best.d2() || g2 > cut2 {
                continue;
            }
            if segments_meet(a, b, *c, *d) {
                return 0.0;
            }
            best.offer(a, *c, *d);
            best.offer(b, *c, *d);
            best.offer(*c, a, b);
            best.offer(*d, a, b);
        }
        best.distance()
    }

    /// Whether the segment `a`–`b` stays strictly inside the free space.
    pub fn segment_free(&self, a: P, b: P) -> bool {
        let (lo, hi) = bbox(a, b);
        self.contains(a) && !self.any_edge_in_box(lo, hi, |c, d| segments_meet(a, b, c, d))
    }

    /// Whether `meets` holds for a boundary edge whose bounding box overlaps the box
    /// `lo`–`hi` (the edges outside it are skipped untested).
    pub(crate) fn any_edge_in_box(&self, lo: P, hi: P, meets: impl Fn(P, P) -> bool) -> bool {
        self.edges.iter().any(|[c, d]| {
            let (clo, chi) = bbox(*c, *d);
            clo[0] <= hi[0]
                && clo[1] <= hi[1]
                && lo[0] <= chi[0]
                && lo[1] <= chi[1]
                && meets(*c, *d)
        })
    }
}

pub(crate) fn bbox(a: P, b: P) -> (P, P) {
    (
        [a[0].min(b[0]), a[1].min(b[1])],
        [a[0].max(b[0]), a[1].max(b[1])],
    )
}

/// Boundary segments of every ring of `m` (zero-length ones left out).
pub(crate) fn boundary(m: &MultiPolygon<f64>) -> Vec<[P; 2]> {
    let mut out = Vec::new();
    for poly in &m.0 {
        for ring in std::iter::once(poly.exterior()).chain(poly.interiors()) {
            for line in ring.lines() {
                let (a, b) = ([line.start.x, line.start.y], [line.end.x, line.end.y]);
                if a != b {
                    out.push([a, b]);
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests;
