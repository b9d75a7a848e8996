//! The polygons free space is made of, each approximating a curved set on the safe side:
//! discs that are removed are circumscribed, discs that are kept are inscribed, so that the
//! polygonal free space lies inside the true one.

use std::f64::consts::{PI, TAU};

use geo::{BooleanOps, LineString, MultiPolygon, Polygon};

use super::geometry::{P, dist, sub};
use crate::scene::{Bounds, Obstacle};

/// Sides of the polygon that stands for the disc swept at an obstacle corner: the circumscribed
/// 24-gon exceeds the disc by at most r (1/cos(π/24) − 1) = 0.86 % of the radius.
pub const CORNER_SIDES: usize = 24;
/// Sides of the polygons of the sensor's range circles: the inscribed polygon of the maximum
/// range loses at most r (1 − cos(π/96)) = 0.054 % of it, the circumscribed polygon of the
/// minimum range removes at most r (1/cos(π/96) − 1) = 0.054 % more than the disc.
pub const RANGE_SIDES: usize = 96;

/// The simple polygon through `points`, made counter-clockwise (the boolean operations expect
/// one orientation).
pub(crate) fn polygon(points: &[P]) -> Polygon<f64> {
    let twice_area: f64 = (0..points.len())
        .map(|i| super::geometry::cross(points[i], points[(i + 1) % points.len()]))
        .sum();
    let mut pts: Vec<(f64, f64)> = points.iter().map(|p| (p[0], p[1])).collect();
    if twice_area < 0.0 {
        pts.reverse();
    }
    Polygon::new(LineString::from(pts), vec![])
}

/// Regular `n`-gon about `c` whose vertices lie at distance `radius` (inscribed in that circle).
pub(crate) fn regular(c: P, radius: f64, n: usize, phase: f64) -> Vec<P> {
    (0..n)
        .map(|i| {
            let a = phase + TAU * i as f64 / n as f64;
            [c[0] + radius * a.cos(), c[1] + radius * a.sin()]
        })
        .collect()
}

/// A polygon containing the disc of `radius` about `c`.
pub(crate) fn disc_outer(c: P, radius: f64, n: usize) -> Polygon<f64> {
    polygon(&regular(c, radius / (PI / n as f64).cos(), n, 0.0))
}

/// A polygon contained in the disc of `radius` about `c`.
pub(crate) fn disc_inner(c: P, radius: f64, n: usize) -> Polygon<f64> {
    polygon(&regular(c, radius, n, 0.0))
}

/// The walkable rectangle shrunk by `r` (None when nothing is left).
pub(crate) fn shrunk_bounds(b: &Bounds, r: f64) -> Option<Polygon<f64>> {
    let (x0, y0, x1, y1) = (b.min[0] + r, b.min[1] + r, b.max[0] - r, b.max[1] - r);
    (x0 < x1 && y0 < y1).then(|| polygon(&[[x0, y0], [x1, y0], [x1, y1], [x0, y1]]))
}

/// A polygon containing the obstacle dilated by the disc of radius `r` (the Minkowski sum):
/// the obstacle, a rectangle of half-width r along each edge and a circumscribed
/// [`CORNER_SIDES`]-gon at each vertex. A convex obstacle gets its offset polygon with
/// circumscribed corners instead ([`convex_dilated`]), built directly: no boolean operation,
/// the same margin, and no notches where the rectangles meet the corner polygons.
pub(crate) fn dilated(o: &Obstacle, r: f64) -> MultiPolygon<f64> {
    let v = &o.polygon;
    match convex_dilated(v, r) {
        Some(hull) => MultiPolygon(vec![hull]),
        None => union_dilated(v, r),
    }
}

/// [`dilated`] for a polygon without holes given as a `geo` polygon (a shadow, a cone).
pub(crate) fn dilated_polygon(p: &Polygon<f64>, r: f64) -> MultiPolygon<f64> {
    let mut v: Vec<P> = p.exterior().coords().map(|c| [c.x, c.y]).collect();
    v.pop();
    match convex_dilated(&v, r) {
        Some(hull) => MultiPolygon(vec![hull]),
        None => union_dilated(&v, r),
    }
}

/// The union of `v`, a rectangle of half-width `r` along each edge and a circumscribed
/// [`CORNER_SIDES`]-gon at each vertex.
fn union_dilated(v: &[P], r: f64) -> MultiPolygon<f64> {
    let mut parts: Vec<Polygon<f64>> = vec![polygon(v)];
    for i in 0..v.len() {
        let (a, b) = (v[i], v[(i + 1) % v.len()]);
        let d = sub(b, a);
        let len = dist(a, b);
        let n = [-d[1] / len * r, d[0] / len * r];
        parts.push(polygon(&[
            [a[0] + n[0], a[1] + n[1]],
            [a[0] - n[0], a[1] - n[1]],
            [b[0] - n[0], b[1] - n[1]],
            [b[0] + n[0], b[1] + n[1]],
        ]));
        parts.push(disc_outer(a, r, CORNER_SIDES));
    }
    geo::unary_union(parts.iter())
}

/// For a convex `v` (its area is its hull's to 1e-12), its offset by `r` with circumscribed
/// corners: along each edge the edge moved out by r, and round each vertex, from one edge's
/// normal to the next's (the outer angle θ), the polygon whose k = ⌈θ / (2π / CORNER_SIDES)⌉
/// faces are tangent to the circle of radius r at equal steps of θ / k, both normals included.
/// It holds the disc-swept set and exceeds it by at most r (1 / cos(θ / 2k) − 1) ≤
/// r (1 / cos(π / CORNER_SIDES) − 1), the union construction's margin. `None` when `v` is not
/// convex.
pub(crate) fn convex_dilated(v: &[P], r: f64) -> Option<Polygon<f64>> {
    use geo::{Area, ConvexHull};
    let outline = polygon(v);
    let area = outline.unsigned_area();
    if area.is_nan() || area <= 0.0 || outline.convex_hull().unsigned_area() > area * (1.0 + 1e-12)
    {
        return None;
    }
    // Counter-clockwise vertices without the closing repeat or repeated points.
    let mut ring: Vec<P> = outline.exterior().coords().map(|c| [c.x, c.y]).collect();
    ring.pop();
    ring.dedup();
    let n = ring.len();
    // The outward normal direction (an angle) of the edge from vertex i to i + 1.
    let normal = |i: usize| {
        let d = sub(ring[(i + 1) % n], ring[i]);
        (-d[0]).atan2(d[1])
    };
    let step = TAU / CORNER_SIDES as f64;
    let mut out: Vec<P> = Vec::with_capacity(n * (CORNER_SIDES / 2 + 2));
    for (i, &c) in ring.iter().enumerate() {
        let from = normal((i + n - 1) % n);
        // The outer angle, signed in (−π, π]: a vertex that the convexity test let through
        // with a rounding-sized reflex turn (≤ 0) gets no corner, not a loop all around it.
        let turn = vigil_geom::wrap_angle(normal(i) - from);
        let at = |a: f64, radius: f64| [c[0] + radius * a.cos(), c[1] + radius * a.sin()];
        out.push(at(from, r));
        let k = (turn.max(0.0) / step).ceil() as usize;
        if k > 0 {
            let h = turn / k as f64;
            let reach = r / (h / 2.0).cos();
            for j in 0..k {
                out.push(at(from + h * (j as f64 + 0.5), reach));
            }
            out.push(at(from + turn, r));
        }
    }
    Some(polygon(&out))
}

/// The angular sector about `c` between headings `from` and `to` (counter-clockwise,
/// `to − from` in (0, 2π)), reaching beyond distance `far`.
pub(crate) fn sector(c: P, from: f64, to: f64, far: f64) -> Polygon<f64> {
    let span = to - from;
    let steps = (span / (PI / 6.0)).ceil().max(1.0) as usize;
    let h = span / steps as f64;
    let reach = far / (h / 2.0).cos();
    let mut pts = vec![c];
    for i in 0..=steps {
        let a = from + h * i as f64;
        pts.push([c[0] + reach * a.cos(), c[1] + reach * a.sin()]);
    }
    polygon(&pts)
}

/// The shadow that the segment `a`–`b` casts from a light at `l`: the region behind the
/// segment, between the rays from `l` through its end points, out beyond distance `far`.
/// `None` when the segment passes within `eps` of `l` (it casts no shadow of positive width
/// seen from the segment's own line).
pub(crate) fn shadow(l: P, a: P, b: P, far: f64, eps: f64) -> Option<Polygon<f64>> {
    if super::geometry::point_segment_distance(l, a, b) <= eps {
        return None;
    }
    let (da, db) = (sub(a, l), sub(b, l));
    let (aa, mut ab) = (da[1].atan2(da[0]), db[1].atan2(db[0]));
    // Sweep the short way round from a to b (the segment subtends less than π).
    let mut w = ab - aa;
    while w > PI {
        w -= TAU;
    }
    while w < -PI {
        w += TAU;
    }
    ab = aa + w;
    let (from, to, first, second) = if w >= 0.0 {
        (aa, ab, a, b)
    } else {
        (ab, aa, b, a)
    };
    let span = to - from;
    if span <= 0.0 {
        return None;
    }
    let steps = (span / (PI / 6.0)).ceil().max(1.0) as usize;
    let h = span / steps as f64;
    let reach = far / (h / 2.0).cos();
    let mut pts = vec![first, second];
    for i in (0..=steps).rev() {
        let ang = from + h * i as f64;
        pts.push([l[0] + reach * ang.cos(), l[1] + reach * ang.sin()]);
    }
    Some(polygon(&pts))
}

/// `a` minus `b`, or `a` itself when `b` is empty.
pub(crate) fn minus(a: &MultiPolygon<f64>, b: &MultiPolygon<f64>) -> MultiPolygon<f64> {
    if b.0.is_empty() {
        a.clone()
    } else {
        a.difference(b)
    }
}
