//! Where landmark k can be seen from, for a camera that rides up to `e` metres from the reduced
//! model's centre and needs the landmark's whole width unoccluded and large enough to detect
//! (`docs/planner.md`, "Where the camera is"). Every rule is a set of camera positions X; the
//! robot's centre p may be where the whole disc of radius e about it lies in X (the erosion
//! X ⊖ e), so the rules are built as shapes kept (eroded) and removed (dilated by e):
//!
//! - **range**: |c − L| ∈ [r_min, r_max] for every camera position c: |p − L| ∈ [r_min + e,
//!   r_max − e];
//! - **size**: a face w wide at distance d and incidence α projects w f cos α / d pixels
//!   across; at least m pixels means d ≤ D cos α with D = w f / m, which in polar coordinates
//!   about L is the disc of diameter D tangent to the face at L (centre L + n D/2). Eroded:
//!   the disc of radius D/2 − e about the same centre. A landmark without a facing gets the
//!   disc of radius D − e about L (seen face on);
//! - **incidence**: the cone of half-angle α about n, apex L. Eroded: for α < 90° the same
//!   cone with its apex moved e / sin α along n; for α ≥ 90° the cone minus its complement
//!   (a convex cone) dilated by e;
//! - **occlusion**: the face is the segment S = [S0, S1] across n, w wide. The camera at c
//!   sees all of it when the triangle conv(c, S) meets no obstacle's interior. For an obstacle
//!   polygon that happens exactly when (a) one of its edges crosses [c, S0] or [c, S1] — c is
//!   in the shadow the edge casts from S0 or S1 — or (b) one of its vertices v lies inside the
//!   triangle — c is in v's cone {v + λ (v − s) : s ∈ S, λ ≥ 0}. (An edge that crosses the
//!   triangle's third side S only, without (a) or (b), would cut the face itself.) A sight
//!   line entering a polygon crosses an edge facing the light, so only those cast shadows, and
//!   a convex polygon's casts one: behind the chord between its silhouette vertices (the rest
//!   of that shape lies inside the obstacle, which the disc avoids anyway, e ≤ radius). A
//!   polygon inside the triangle with no edge across (a) has all its vertices there, so one
//!   vertex's cone per obstacle covers (b). Those shadows and cones, each convex, dilated by
//!   e, are removed. S is shrunk by
//!   [`FACE_TOLERANCE`] at both ends and an edge within that distance of the light casts no
//!   shadow, so the face a landmark is mounted on and its corners hide nothing. A point
//!   landmark (w = 0) has S0 = S1 = L and no cones: the paper's rule.
//!
//! Curved pieces are polygons on the safe side, as in [`super::shapes`].

use std::f64::consts::{FRAC_PI_2, PI};

use geo::{Contains, MultiPolygon, Point, Polygon};

use super::geometry::{P, cross, dist, sub};
use super::shapes::{self, RANGE_SIDES};
use crate::scene::{FACE_TOLERANCE, Landmark, ReducedRobot, Scene};

/// The seen-rule of one landmark for the scene's camera.
#[derive(Clone, Debug)]
pub struct Sight {
    /// The landmark's planar position.
    pub l: P,
    /// Outward normal heading, if the landmark has a facing.
    pub facing: Option<f64>,
    /// Incidence limit, radians.
    pub max_incidence: f64,
    /// The face's end points, shrunk by [`FACE_TOLERANCE`] (both `l` for a point landmark).
    pub face: [P; 2],
    /// Camera offset e, metres.
    pub offset: f64,
    /// Range limits for the robot's centre, [r_min + e, r_max − e].
    pub range: (f64, f64),
    /// The detectability disc for the robot's centre (centre, radius), when the scene has a
    /// size rule and the landmark a width.
    pub detect: Option<(P, f64)>,
}

/// The seen-rules of landmark `l`: one, or one per face of a tag column (seen from where any
/// face is seen).
pub fn sights(l: &Landmark, robot: &ReducedRobot) -> Vec<Sight> {
    let faces = l.column_faces();
    if faces.is_empty() {
        vec![Sight::new(l, robot)]
    } else {
        faces.iter().map(|f| Sight::new(f, robot)).collect()
    }
}

/// Why the robot's centre at `p` does not see landmark `l` ([`Sight::problem`]); for a tag
/// column, None when some face is seen, else the problem of the face turned most towards `p`.
pub fn problem(l: &Landmark, p: P, scene: &Scene) -> Option<String> {
    let all = sights(l, &scene.robot);
    if all.len() == 1 {
        return all[0].problem(p, scene);
    }
    let mut best: Option<(f64, String)> = None;
    for (j, sight) in all.iter().enumerate() {
        let why = sight.problem(p, scene)?;
        let n = sight.facing.unwrap_or(0.0);
        let to_p = sub(p, [l.position[0], l.position[1]]);
        let off = vigil_geom::wrap_angle(to_p[1].atan2(to_p[0]) - n);
        if best.as_ref().is_none_or(|(b, _)| off.abs() < *b) {
            let side = ["east", "north", "west", "south"][j];
            best = Some((off.abs(), format!("(its {side} face) {why}")));
        }
    }
    best.map(|(_, why)| why)
}

impl Sight {
    /// The rule of landmark `l` for the scene's `robot` (a tag column's faces: [`sights`]).
    pub fn new(l: &Landmark, robot: &ReducedRobot) -> Sight {
        let c = [l.position[0], l.position[1]];
        let e = robot.camera.offset;
        let half = (0.5 * l.width - FACE_TOLERANCE).max(0.0);
        let face = match l.facing {
            Some(n) if half > 0.0 => {
                let t = [-n.sin(), n.cos()];
                [
                    [c[0] - half * t[0], c[1] - half * t[1]],
                    [c[0] + half * t[0], c[1] + half * t[1]],
                ]
            }
            _ => [c, c],
        };
        let detect = robot.camera.detection.filter(|_| l.width > 0.0).map(|d| {
            let diameter = d.diameter(l.width);
            match l.facing {
                Some(n) => (
                    [
                        c[0] + 0.5 * diameter * n.cos(),
                        c[1] + 0.5 * diameter * n.sin(),
                    ],
                    0.5 * diameter - e,
                ),
                None => (c, diameter - e),
            }
        });
        Sight {
            l: c,
            facing: l.facing,
            max_incidence: l.max_incidence,
            face,
            offset: e,
            range: (robot.range.0 + e, robot.range.1 - e),
            detect,
        }
    }

    /// The shapes the robot's centre must lie in (range, size, incidence), clipped to beyond
    /// distance `far` of the landmark.
    pub(crate) fn kept(&self, far: f64) -> Vec<Polygon<f64>> {
        let c = self.l;
        let e = self.offset;
        let mut keep = Vec::new();
        let (_, r_max) = self.range;
        if r_max.is_finite() && r_max < far {
            keep.push(shapes::disc_inner(c, r_max.max(0.0), RANGE_SIDES));
        }
        if let Some((centre, radius)) = self.detect {
            keep.push(shapes::disc_inner(centre, radius.max(0.0), RANGE_SIDES));
        }
        if let Some(n) = self.facing
            && self.max_incidence < PI
        {
            let a = self.max_incidence;
            if e > 0.0 && a < FRAC_PI_2 {
                // A cone narrower than e / far radians keeps nothing within `far` of L; its
                // apex is kept at `far` (the sector then lies wholly beyond `far`, as the true
                // one does), not at a distance the polygon clipper cannot represent.
                let s = (e / a.sin()).min(far);
                let apex = [c[0] + s * n.cos(), c[1] + s * n.sin()];
                keep.push(shapes::sector(apex, n - a, n + a, far));
            } else {
                keep.push(shapes::sector(c, n - a, n + a, far));
            }
        }
        keep
    }

    /// The shapes the robot's centre must stay out of: the minimum range, the incidence cone's
    /// complement (dilated, for a limit of 90° or more) and, per obstacle, its shadows and
    /// vertex cones dilated by the camera offset; each with the index of the obstacle it comes
    /// from (None for the others).
    pub(crate) fn removed(&self, scene: &Scene, far: f64) -> Vec<(Option<usize>, Polygon<f64>)> {
        let c = self.l;
        let e = self.offset;
        let mut out = Vec::new();
        let grow = |p: Polygon<f64>| -> Vec<Polygon<f64>> {
            if e > 0.0 {
                shapes::dilated_polygon(&p, e).0
            } else {
                vec![p]
            }
        };
        let (r_min, _) = self.range;
        if r_min > 0.0 {
            out.push((None, shapes::disc_outer(c, r_min, RANGE_SIDES)));
        }
        if let Some(n) = self.facing
            && e > 0.0
            && self.max_incidence >= FRAC_PI_2
            && self.max_incidence < PI
        {
            let a = self.max_incidence;
            let back = shapes::sector(c, n + a, n - a + 2.0 * PI, far);
            out.extend(grow(back).into_iter().map(|p| (None, p)));
        }
        let lights: &[P] = if self.face[0] == self.face[1] {
            &self.face[..1]
        } else {
            &self.face[..]
        };
        for (k, o) in scene.obstacles.iter().enumerate() {
            let v = &o.polygon;
            let convex = shapes::convex_dilated(v, 0.0).is_some();
            for &s in lights {
                if convex {
                    // the shadow of a convex polygon: behind the chord between the vertices
                    // it is seen between (the rest of that shape is inside the obstacle)
                    if let Some((a, b)) = silhouette(s, v)
                        && let Some(sh) = shapes::shadow(s, a, b, far, FACE_TOLERANCE)
                    {
                        out.extend(grow(sh).into_iter().map(|p| (Some(k), p)));
                    }
                    continue;
                }
                // a sightline that enters the polygon crosses an edge facing the light
                for i in 0..v.len() {
                    let (a, b) = (v[i], v[(i + 1) % v.len()]);
                    if cross(sub(b, a), sub(s, a)) < 0.0
                        && let Some(sh) = shapes::shadow(s, a, b, far, FACE_TOLERANCE)
                    {
                        out.extend(grow(sh).into_iter().map(|p| (Some(k), p)));
                    }
                }
            }
            // a polygon inside the sight triangle with no edge across its long sides lies
            // there whole: the cone of one vertex (the farthest from the face's line) covers it
            if lights.len() == 2
                && let Some(&far_vertex) = v.iter().max_by(|p, q| {
                    line_distance(**p, self.face).total_cmp(&line_distance(**q, self.face))
                })
                && let Some(cone) = vertex_cone(far_vertex, self.face, far)
            {
                out.extend(grow(cone).into_iter().map(|p| (Some(k), p)));
            }
        }
        out
    }

    /// Why the robot's centre at `p` does not see the landmark by these rules (range, size,
    /// incidence, occlusion; the field of view and collisions are the caller's), or None.
    pub fn problem(&self, p: P, scene: &Scene) -> Option<String> {
        let d = dist(p, self.l);
        let e = self.offset;
        let (r0, r1) = self.range;
        if d < r0 || d > r1 {
            return Some(format!(
                "out of range ({d:.2} m; the camera rides up to {e} m from the centre, so the centre must be within [{:.2}, {:.2}] m)",
                r0, r1
            ));
        }
        if let Some((centre, radius)) = self.detect
            && dist(p, centre) > radius
        {
            let what = match scene.robot.camera.detection {
                Some(det) => format!("{} px", det.min_px),
                None => "the detector's size".into(),
            };
            return Some(format!(
                "too small for the detector: under {what} across from some camera position {d:.2} m away"
            ));
        }
        let pt = Point::new(p[0], p[1]);
        let far = 2.0 * d + 1.0 + e;
        if self.facing.is_some() && self.max_incidence < PI {
            let kept = self.kept(far);
            let cone = kept.last().expect("a faced landmark keeps its cone");
            if !cone.contains(&pt) {
                return Some(format!(
                    "seen beyond its {:.0}° incidence limit from some camera position",
                    self.max_incidence.to_degrees()
                ));
            }
        }
        for (k, shape) in self.removed(scene, far) {
            if shape.contains(&pt) {
                return Some(match k {
                    Some(k) => format!(
                        "occluded by obstacle[{k}] for some camera position within {e} m (the whole face must be in sight)"
                    ),
                    None => "seen beyond its incidence limit from some camera position".into(),
                });
            }
        }
        None
    }

    /// The shapes of [`Sight::removed`] as one multipolygon.
    pub(crate) fn removed_union(&self, scene: &Scene, far: f64) -> MultiPolygon<f64> {
        let shapes: Vec<Polygon<f64>> = self
            .removed(scene, far)
            .into_iter()
            .map(|(_, p)| p)
            .collect();
        geo::unary_union(shapes.iter())
    }
}

/// Distance of `p` from the line through the face.
fn line_distance(p: P, face: [P; 2]) -> f64 {
    let w = sub(face[1], face[0]);
    (cross(w, sub(p, face[0])) / dist(face[0], face[1])).abs()
}

/// The two vertices of the convex polygon `v` (counter-clockwise) that bound it as seen from
/// `s` outside it: the extreme directions from `s`. None when `s` is not outside.
fn silhouette(s: P, v: &[P]) -> Option<(P, P)> {
    let n = v.len();
    // an edge faces s when s lies on its outer (right) side
    let faces = |i: usize| cross(sub(v[(i + 1) % n], v[i]), sub(s, v[i])) < 0.0;
    let front: Vec<bool> = (0..n).map(faces).collect();
    if !front.iter().any(|&f| f) {
        return None;
    }
    // the chain of front edges starts after a back edge and ends before one
    let first = (0..n).find(|&i| front[i] && !front[(i + n - 1) % n])?;
    let last = (0..n).find(|&i| front[i] && !front[(i + 1) % n])?;
    Some((v[first], v[(last + 1) % n]))
}

/// The cone of the points x from which `v` lies inside the triangle (x, S0, S1): apex v,
/// between the directions v − S0 and v − S1, out beyond `far`. None when v lies within
/// [`FACE_TOLERANCE`] of the face's line or the cone has no width.
fn vertex_cone(v: P, face: [P; 2], far: f64) -> Option<Polygon<f64>> {
    let (a, b) = (sub(v, face[0]), sub(v, face[1]));
    let width = sub(face[1], face[0]);
    let len = dist(face[0], face[1]);
    // distance of v from the face's line
    if len == 0.0 || (cross(width, a) / len).abs() <= FACE_TOLERANCE {
        return None;
    }
    let (fa, fb) = (a[1].atan2(a[0]), b[1].atan2(b[0]));
    let mut span = fb - fa;
    while span > PI {
        span -= 2.0 * PI;
    }
    while span < -PI {
        span += 2.0 * PI;
    }
    let (from, to) = if span >= 0.0 {
        (fa, fa + span)
    } else {
        (fa + span, fa)
    };
    (to - from > 1e-12).then(|| shapes::sector(v, from, to, far))
}
