//! Free space against the scene's rules evaluated directly, and the exact spiral test against
//! dense sampling.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::geometry::{P, point_segment_distance, segments_meet};
use super::validity::{Reach, SpiralArc};
use super::{Collision, FreeSpace};
use crate::scene::Scene;

fn scene(name: &str) -> Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../datasets/scenes")
        .join(name);
    Scene::from_file(path).unwrap()
}

/// The seen-and-free rule of the scene format, evaluated without any polygon algebra: the
/// disc inside the bounds and clear of every obstacle, and the landmark seen from the centre
/// and from 32 camera positions on the circle of the camera offset about it.
fn truly_free(s: &Scene, k: usize, p: P) -> bool {
    let r = s.robot.radius;
    let b = &s.bounds;
    if p[0] < b.min[0] + r || p[0] > b.max[0] - r || p[1] < b.min[1] + r || p[1] > b.max[1] - r {
        return false;
    }
    for o in &s.obstacles {
        let v = &o.polygon;
        let poly = super::shapes::polygon(v);
        if geo::Contains::contains(&poly, &geo::Point::new(p[0], p[1])) {
            return false;
        }
        if (0..v.len()).any(|i| point_segment_distance(p, v[i], v[(i + 1) % v.len()]) < r) {
            return false;
        }
    }
    let e = s.robot.camera.offset;
    let cameras: Vec<P> = std::iter::once(p)
        .chain((0..32).map(|i| {
            let a = std::f64::consts::TAU * f64::from(i) / 32.0;
            [p[0] + e * a.cos(), p[1] + e * a.sin()]
        }))
        .collect();
    let l = &s.landmarks[k];
    match l.column {
        None => cameras.iter().all(|&c| sees(s, l, c)),
        // a tag column: one of its four faces (on the square's sides, normals along the axes,
        // the column's incidence limit) seen from every camera position
        Some(half) => (0..4).any(|j| {
            let n = f64::from(j) * std::f64::consts::FRAC_PI_2;
            let mut face = l.clone();
            face.position[0] += half * n.cos();
            face.position[1] += half * n.sin();
            face.facing = Some(n);
            face.column = None;
            cameras.iter().all(|&c| sees(s, &face, c))
        }),
    }
}

/// Whether landmark `k` is seen from the camera at `c`: in range, within its incidence limit,
/// at least the detector's pixels across, and its whole face (shrunk by 1 mm at both ends) in
/// sight — no obstacle edge crosses the triangle's sides from `c` and no vertex lies inside.
fn sees(s: &Scene, l: &crate::scene::Landmark, c: P) -> bool {
    let lp = [l.position[0], l.position[1]];
    let d = (c[0] - lp[0]).hypot(c[1] - lp[1]);
    if d < s.robot.range.0 || d > s.robot.range.1 || !l.faces(c) {
        return false;
    }
    if let Some(det) = s.robot.camera.detection
        && l.width > 0.0
    {
        let cos = l.facing.map_or(1.0, |n| {
            ((c[0] - lp[0]) * n.cos() + (c[1] - lp[1]) * n.sin()) / d
        });
        if l.width * det.focal_px * cos / d < det.min_px {
            return false;
        }
    }
    let half = (0.5 * l.width - 1e-3).max(0.0);
    let face = match l.facing {
        Some(n) if half > 0.0 => [
            [lp[0] + half * n.sin(), lp[1] - half * n.cos()],
            [lp[0] - half * n.sin(), lp[1] + half * n.cos()],
        ],
        _ => [lp, lp],
    };
    let orient = |a: P, b: P, q: P| (b[0] - a[0]) * (q[1] - a[1]) - (b[1] - a[1]) * (q[0] - a[0]);
    let area = orient(c, face[0], face[1]);
    for o in &s.obstacles {
        let v = &o.polygon;
        for i in 0..v.len() {
            let (a, b) = (v[i], v[(i + 1) % v.len()]);
            for end in face {
                if point_segment_distance(end, a, b) > 1e-3 && segments_meet(c, end, a, b) {
                    return false;
                }
            }
            let q = v[i];
            if area.abs() > 1e-12
                && orient(c, face[0], q) * area > 0.0
                && orient(face[0], face[1], q) * area > 0.0
                && orient(face[1], c, q) * area > 0.0
            {
                return false;
            }
        }
    }
    true
}

#[test]
fn free_space_lies_inside_the_true_free_set_and_covers_most_of_it() {
    for name in [
        "obstacles.toml",
        "two_landmarks.toml",
        "four_landmarks.toml",
        "fig9_columns.toml",
        "paper_fig11_closet_wall.toml",
        "paper_fig12_closet_screen.toml",
    ] {
        // as shipped, and with a camera riding 0.15 m from the centre and a 20 px size rule
        for camera in [None, Some(0.15)] {
            let mut s = scene(name);
            if let Some(offset) = camera {
                s.robot.camera = crate::scene::Camera {
                    offset,
                    detection: Some(crate::scene::Detection {
                        focal_px: 207.8,
                        min_px: 20.0,
                    }),
                };
            }
            let col = Collision::new(&s);
            let mut rng = ChaCha8Rng::seed_from_u64(1);
            for k in 0..s.landmarks.len() {
                let fs = FreeSpace::new(&s, k, &col);
                let (mut inside, mut truly, mut missed) = (0, 0, 0);
                for _ in 0..4000 {
                    let p = [
                        rng.random_range(s.bounds.min[0]..s.bounds.max[0]),
                        rng.random_range(s.bounds.min[1]..s.bounds.max[1]),
                    ];
                    let t = truly_free(&s, k, p);
                    if fs.contains(p) {
                        inside += 1;
                        assert!(
                            t,
                            "{name} landmark {k} (camera {camera:?}): {p:?} is in the free space but not free"
                        );
                    }
                    if t {
                        truly += 1;
                        if !fs.contains(p) && fs.clearance(p) > 0.02 {
                            missed += 1;
                        }
                    }
                }
                assert!(inside > 200, "{name} landmark {k}: free space nearly empty");
                assert_eq!(
                    missed, 0,
                    "{name} landmark {k} (camera {camera:?}): {missed}/{truly} free points left out"
                );
            }
        }
    }
}

#[test]
fn the_wall_of_the_obstacle_scene_hides_the_closet() {
    let s = scene("obstacles.toml");
    let fs = FreeSpace::new(&s, 0, &Collision::new(&s));
    // Straight below the partition wall (x 2..5.5, y 2.6..2.9) the closet at (4, 5.8) is hidden.
    assert!(!fs.contains([4.0, 1.5]));
    assert!(fs.contains([4.0, 4.0]));
    // The query's start sees it past the low table's corner.
    assert!(fs.contains([7.5, 0.6]));
}

fn sample_hits(arc: &SpiralArc, a: P, b: P, n: usize) -> (bool, f64) {
    let mut hit = false;
    let mut closest = f64::INFINITY;
    let at = |psi: f64| {
        let r = (arc.rho0 + arc.kappa * (psi - arc.psi0)).exp();
        [arc.centre[0] + r * psi.cos(), arc.centre[1] + r * psi.sin()]
    };
    let mut prev = at(arc.psi_lo);
    for i in 1..=n {
        let q = at(arc.psi_lo + (arc.psi_hi - arc.psi_lo) * i as f64 / n as f64);
        hit |= segments_meet(prev, q, a, b);
        closest = closest.min(point_segment_distance(q, a, b));
        prev = q;
    }
    (hit, closest)
}

/// A random spiral arc about a centre near the origin: half-angle 0.2–1.3 rad of either sign,
/// start angle in `psi0`, angular span in `span`.
fn random_arc(
    rng: &mut ChaCha8Rng,
    psi0: std::ops::Range<f64>,
    span: std::ops::Range<f64>,
) -> SpiralArc {
    let phi: f64 = rng.random_range(0.2..1.3) * if rng.random_bool(0.5) { 1.0 } else { -1.0 };
    let psi0: f64 = rng.random_range(psi0);
    let span: f64 = rng.random_range(span);
    SpiralArc {
        centre: [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)],
        rho0: rng.random_range(-0.5..1.0),
        psi0,
        kappa: -1.0 / phi.tan(),
        psi_lo: psi0,
        psi_hi: psi0 + span,
    }
}

#[test]
fn spiral_test_agrees_with_dense_sampling() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (mut agreed, mut hits) = (0, 0);
    for _ in 0..3000 {
        let arc = random_arc(&mut rng, -3.0..3.0, 0.1..9.0);
        let a = [rng.random_range(-4.0..4.0), rng.random_range(-4.0..4.0)];
        let b = [rng.random_range(-4.0..4.0), rng.random_range(-4.0..4.0)];
        let (sampled, closest) = sample_hits(&arc, a, b, 20000);
        if !sampled && closest < 1e-3 {
            continue; // a near-tangency the sampling cannot decide
        }
        assert_eq!(
            arc.meets_segment(a, b),
            sampled,
            "arc {arc:?} segment {a:?}–{b:?}"
        );
        agreed += 1;
        hits += usize::from(sampled);
    }
    assert!(
        agreed > 2800 && hits > 300 && hits < agreed - 300,
        "{agreed} {hits}"
    );
}

#[test]
fn the_wedge_filter_never_drops_a_segment_the_arc_meets() {
    // Arcs spanning less than π get the half-plane filter; the answer must be the one without
    // it, on segments whose ends straddle or graze the arc's bounding rays.
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (mut filtered, mut hits) = (0, 0);
    for _ in 0..20000 {
        let arc = random_arc(&mut rng, -3.0..3.0, 0.05..3.1);
        let reach = arc.reach();
        assert!(reach.wedge.is_some());
        let plain = Reach {
            wedge: None,
            ..reach
        };
        let (r_lo, r_hi) = reach.radii;
        let end = |rng: &mut ChaCha8Rng| {
            let psi = if rng.random_bool(0.5) {
                arc.psi_lo
            } else {
                arc.psi_hi
            } + rng.random_range(-0.3..0.3);
            let r = rng.random_range(0.5 * r_lo..1.5 * r_hi);
            [arc.centre[0] + r * psi.cos(), arc.centre[1] + r * psi.sin()]
        };
        let (a, b) = (end(&mut rng), end(&mut rng));
        let with = arc.meets_segment_in(a, b, &reach);
        assert_eq!(
            with,
            arc.meets_segment_in(a, b, &plain),
            "arc {arc:?} segment {a:?}–{b:?}"
        );
        hits += usize::from(with);
        filtered += 1;
    }
    assert!(
        hits > 2000 && hits < filtered - 2000,
        "{hits} of {filtered}"
    );
}

#[test]
fn spiral_meets_a_radial_segment_where_it_crosses_its_angle() {
    // ρ = −ψ/2 from ψ = 0 (r = 1) to ψ = 2π + 1: crosses the +x axis at r = 1 and r = e^{−π}.
    let arc = SpiralArc {
        centre: [0.0, 0.0],
        rho0: 0.0,
        psi0: 0.0,
        kappa: -0.5,
        psi_lo: 0.0,
        psi_hi: std::f64::consts::TAU + 1.0,
    };
    let r2 = (-std::f64::consts::PI).exp();
    assert!(arc.meets_segment([r2 * 0.9, 0.0], [r2 * 1.1, 0.0]));
    assert!(!arc.meets_segment([r2 * 1.1, 0.0], [0.9, 0.0]));
    assert!(
        arc.meets_segment([-2.0, 0.0], [r2 * 1.01, 0.0]),
        "through the centre"
    );
}

#[test]
fn spiral_test_on_segments_nearly_through_the_centre_agrees_with_sampling() {
    // Shadow edges are rays from the landmark, radial only up to the rounding of the polygon
    // algebra: their supporting line passes within ~1e-9 of the centre, outside the radial
    // branch's threshold. Regression: the foot of the perpendicular was taken from a vector
    // that cancels to rounding noise there, and such crossings were missed (random scene 224).
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut hits = 0;
    for _ in 0..2000 {
        let phi: f64 = rng.random_range(0.2..1.3) * if rng.random_bool(0.5) { 1.0 } else { -1.0 };
        let psi0: f64 = rng.random_range(-3.0..3.0);
        let centre = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
        let arc = SpiralArc {
            centre,
            rho0: rng.random_range(-0.5..1.0),
            psi0,
            kappa: -1.0 / phi.tan(),
            psi_lo: psi0,
            psi_hi: psi0 + rng.random_range(0.1..3.0),
        };
        let ang: f64 = rng.random_range(-3.2..3.2);
        let (r0, r1) = (rng.random_range(0.2..2.0), rng.random_range(2.0..5.0));
        let off = rng.random_range(1e-11..1e-8) * if rng.random_bool(0.5) { 1.0 } else { -1.0 };
        let at = |r: f64| {
            [
                centre[0] + r * ang.cos() - off * ang.sin(),
                centre[1] + r * ang.sin() + off * ang.cos(),
            ]
        };
        let (a, b) = (at(r0), at(r1));
        let (sampled, closest) = sample_hits(&arc, a, b, 20000);
        if !sampled && closest < 1e-3 {
            continue;
        }
        assert_eq!(
            arc.meets_segment(a, b),
            sampled,
            "arc {arc:?} segment {a:?}–{b:?}"
        );
        hits += usize::from(sampled);
    }
    assert!(hits > 100, "{hits} crossings");
}

#[test]
fn validator_agrees_with_dense_sampling_of_synthesis_paths() {
    use crate::synthesis::{Fov, Pose, Query, shortest};
    let s = scene("obstacles.toml");
    let fs = FreeSpace::new(&s, 0, &Collision::new(&s));
    let fov = Fov {
        min: s.robot.fov.0,
        max: s.robot.fov.1,
    };
    let v = super::Validator { space: &fs, fov };
    let l = fs.position;
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let (mut decided, mut valid) = (0, 0);
    while decided < 300 {
        let mut pose = || loop {
            let p = [rng.random_range(0.4..7.6), rng.random_range(0.4..5.6)];
            if fs.contains(p) {
                let phi = rng.random_range(fov.min..fov.max);
                return Pose::new(p[0], p[1], (l[1] - p[1]).atan2(l[0] - p[0]) - phi);
            }
        };
        let (a, b) = (pose(), pose());
        let mut q = Query::new(a, b, l, fov, s.planner.q_backward);
        q.r_min = Some(s.robot.range.0);
        q.r_max = Some(s.robot.range.1);
        let Ok(path) = shortest(&q) else { continue };
        let (mut inside, mut closest) = (true, f64::INFINITY);
        for seg in path.segments() {
            let n = (seg.length / 0.002).ceil() as usize + 1;
            for j in 0..=n {
                let p = seg.pose_at(j as f64 / n as f64, l);
                inside &= fs.contains([p.x, p.y]);
                closest = closest.min(fs.clearance([p.x, p.y]));
            }
        }
        if inside && closest < 2e-3 {
            continue; // grazing: 2 mm sampling cannot decide
        }
        assert_eq!(
            v.path(path.segments()),
            inside,
            "{} from {a:?} to {b:?}",
            path.word()
        );
        decided += 1;
        valid += usize::from(inside);
    }
    assert!(valid > 30 && valid < 270, "{valid}/300 valid");
}

/// The fast paths of the connector grid and the roadmap (a row scanline for `component`, bounding
/// boxes and squared distances for `segment_clearance`) give what the direct definitions give.
#[test]
fn row_scanline_and_pruned_clearance_agree_with_the_direct_definitions() {
    use super::geometry::segment_segment_distance;
    let mut rng = ChaCha8Rng::seed_from_u64(41);
    for name in [
        "four_landmarks.toml",
        "paper_fig7_hard.toml",
        "obstacles.toml",
    ] {
        let s = scene(name);
        let c = Collision::new(&s);
        let b = &s.bounds;
        for k in 0..s.landmarks.len() {
            let fs = FreeSpace::new(&s, k, &c);
            let xs: Vec<f64> = (0..200)
                .map(|_| rng.random_range(b.min[0]..b.max[0]))
                .collect();
            for _ in 0..20 {
                let y = rng.random_range(b.min[1]..b.max[1]);
                let row = fs.components_on_row(y, &xs);
                for (x, got) in xs.iter().zip(&row) {
                    assert_eq!(
                        *got,
                        fs.component([*x, y]),
                        "{name} landmark {k} at ({x}, {y})"
                    );
                }
            }
            for _ in 0..300 {
                let p = |rng: &mut ChaCha8Rng| {
                    [
                        rng.random_range(b.min[0]..b.max[0]),
                        rng.random_range(b.min[1]..b.max[1]),
                    ]
                };
                let (a, q) = (p(&mut rng), p(&mut rng));
                let q = [a[0] + 0.1 * (q[0] - a[0]), a[1] + 0.1 * (q[1] - a[1])];
                let direct = fs
                    .edges()
                    .iter()
                    .map(|[c, d]| segment_segment_distance(a, q, *c, *d))
                    .fold(f64::INFINITY, f64::min);
                let fast = fs.segment_clearance(a, q);
                assert!(
                    (fast - direct).abs() <= 1e-15 * (1.0 + direct),
                    "{name} landmark {k}: {fast} vs {direct}"
                );
                assert_eq!(fast == 0.0, direct == 0.0);
                let bound = fs.clearance(a).min(fs.clearance(q));
                assert_eq!(fs.segment_clearance_below(a, q, bound), fast);
                let direct_p = fs
                    .edges()
                    .iter()
                    .map(|[c, d]| point_segment_distance(a, *c, *d))
                    .fold(f64::INFINITY, f64::min);
                assert_eq!(fs.clearance(a), direct_p);
            }
        }
    }
}

/// The box the validator uses to skip boundary edges holds every point of the arc, with
/// spans from a tenth of a turn to several turns.
#[test]
fn spiral_bounding_box_holds_the_arc() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for _ in 0..2000 {
        let arc = random_arc(&mut rng, -7.0..7.0, 0.05..9.0);
        let (lo, hi) = arc.bounding_box(arc.radii());
        for i in 0..=2000 {
            let psi = arc.psi_lo + (arc.psi_hi - arc.psi_lo) * i as f64 / 2000.0;
            let r = (arc.rho0 + arc.kappa * (psi - arc.psi0)).exp();
            let q = [arc.centre[0] + r * psi.cos(), arc.centre[1] + r * psi.sin()];
            assert!(
                q[0] >= lo[0] && q[0] <= hi[0] && q[1] >= lo[1] && q[1] <= hi[1],
                "{arc:?}: {q:?} outside {lo:?}–{hi:?}"
            );
        }
    }
}

#[test]
fn a_convex_obstacle_dilates_to_an_offset_polygon_that_holds_the_swept_disc_within_the_margin() {
    use super::geometry::segment_segment_distance;
    use super::shapes::{CORNER_SIDES, convex_dilated};
    use geo::coordinate_position::CoordinatePosition;
    use geo::{ConvexHull, Coord, MultiPoint, Point, coordinate_position::CoordPos};
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..300 {
        let n = rng.random_range(3..9);
        let pts: Vec<Point<f64>> = (0..n)
            .map(|_| Point::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)))
            .collect();
        let hull = MultiPoint(pts).convex_hull();
        let v: Vec<P> = hull
            .exterior()
            .coords()
            .skip(1)
            .map(|c| [c.x, c.y])
            .collect();
        let r = rng.random_range(0.05..0.5);
        let dilated = convex_dilated(&v, r).expect("a convex hull is convex");
        let ring: Vec<[P; 2]> = (0..v.len()).map(|i| [v[i], v[(i + 1) % v.len()]]).collect();
        // The obstacle is inside, and every edge of the offset polygon keeps at least r from
        // it: the polygon holds the disc-swept set.
        for c in &v {
            let at = dilated.coordinate_position(&Coord { x: c[0], y: c[1] });
            assert_eq!(at, CoordPos::Inside);
        }
        for l in dilated.exterior().lines() {
            let (a, b) = ([l.start.x, l.start.y], [l.end.x, l.end.y]);
            let d = ring
                .iter()
                .map(|[c, e]| segment_segment_distance(a, b, *c, *e))
                .fold(f64::INFINITY, f64::min);
            assert!(d >= r * (1.0 - 1e-12), "edge {a:?}–{b:?} at {d} < {r}");
        }
        // And its vertices lie within the circumscribed polygon's radius of the obstacle.
        let reach = r / (std::f64::consts::PI / CORNER_SIDES as f64).cos();
        for Coord { x, y } in dilated.exterior().coords() {
            let d = ring
                .iter()
                .map(|[a, b]| point_segment_distance([*x, *y], *a, *b))
                .fold(f64::INFINITY, f64::min);
            assert!(
                d <= reach * (1.0 + 1e-12),
                "vertex {x}, {y} at {d} > {reach}"
            );
        }
    }
    // A concave obstacle keeps the union construction.
    let l_shape = [
        [0.0, 0.0],
        [2.0, 0.0],
        [2.0, 1.0],
        [1.0, 1.0],
        [1.0, 2.0],
        [0.0, 2.0],
    ];
    assert!(convex_dilated(&l_shape, 0.3).is_none());
}

#[test]
fn a_nearly_straight_vertex_adds_no_corner_loop_to_the_offset_polygon() {
    use super::shapes::convex_dilated;
    use geo::{Area, Validation};
    // A square with a vertex on its bottom edge, pushed inward or outward by 1e-14 or exactly
    // on it: convex to rounding, so offset directly; the vertex turns by at most ±1e-14.
    for bump in [-1e-14, 0.0, 1e-14] {
        let v = [[0.0, 0.0], [1.0, bump], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
        let r = 0.25;
        let dilated = convex_dilated(&v, r).expect("convex to rounding");
        assert!(dilated.is_valid(), "bump {bump}: {dilated:?}");
        // The rounded square's area, to the corners' margin (no loop about the middle vertex).
        let exact = 4.0 + 4.0 * 2.0 * r + std::f64::consts::PI * r * r;
        let area = dilated.unsigned_area();
        assert!(
            (area - exact).abs() < 0.01 * exact,
            "bump {bump}: area {area}, expected ≈ {exact}"
        );
        let n = dilated.exterior().0.len();
        assert!(n < 4 * 16, "bump {bump}: {n} vertices");
    }
}
