//! An independent checker of plans among obstacles: a plan is a start pose, a goal pose and
//! a sequence of pieces, each a `synthesis::Segment` (world frame) with the index of the
//! landmark that guides it. The checker reads only the plain data of the segments (kind,
//! direction, length, declared start and end poses) and shares no code with the planner's
//! validity tests: it re-derives every pose by integrating the unicycle from its own current
//! pose ([`motion`]), samples every [`Sampling::max_ds`] of travel (1 mm) and
//! [`Sampling::max_dtheta`] of rotation (0.1°), and tests at each sample:
//! - the robot disc (radius `radius`) inside the bounds and outside every obstacle polygon;
//! - the guiding landmark seen: bearing φ = wrap(atan2(Ly − y, Lx − x) − θ) inside
//!   [φ−, φ+], planar distance inside [r_min, r_max], the segment from the robot's centre to
//!   the landmark not entering the interior of any undilated obstacle (the last
//!   [`FACE_TOLERANCE`] before the landmark excepted, for landmarks on a face), and, for a
//!   landmark with a facing direction n, the angle between n and (p − L) within its
//!   incidence limit.
//!
//! Where the scene's camera rides up to `camera_offset` = e from the centre and the landmark
//! has a width, the sight rules hold for **every** camera position c within e of the centre
//! (each re-derived here from its definition, not from the planner's shapes):
//! - range: the nearest and farthest camera positions, d − e and d + e, inside [r_min, r_max];
//! - incidence: the centre inside the cone and at least e from both of its boundary rays;
//! - size: the face, w wide, projects w f cos α / d pixels across from c (α its incidence
//!   there, d the distance); it must be at least the detector's m pixels, i.e.
//!   g(c) = |c − L|² − D (c − L)·n ≤ 0 with D = w f / m. g is a quadratic with Hessian 2I, so
//!   its largest value over the camera disc is g(p) + e |∇g(p)| + e²; that must be ≤ 0.
//!   Without a facing, d + e ≤ D (the face seen face on);
//! - occlusion: from every c the whole face S (the segment of width w across the normal, its
//!   last [`FACE_TOLERANCE`] at both ends excepted) is in sight: the union of the triangles
//!   conv(c, S) over the camera disc is K = conv(disc ∪ S) = ∪_{λ∈[0,1]} (λ p + (1 − λ) S) ⊕
//!   λ e, and an obstacle edge E meets it iff h(λ) = dist(E, λ p + (1 − λ) S) − λ e ≤ 0 for
//!   some λ; h is convex (the distance between a segment and a linearly moving one is jointly
//!   convex), so it is minimised by golden-section search. λ below FACE_TOLERANCE / d (the
//!   last stretch before the face) is not tested. With e = 0 the triangle conv(p, S) is tested
//!   instead: its two long sides against every polygon, and no obstacle vertex inside it.
//!
//! Per piece it also tests exactly: a rotation's bearing sweep (φ moves linearly by −Δ and
//! must stay inside [φ−, φ+] throughout), a spiral's bearing equal to the FOV bound of its
//! sign, the kind/direction/length consistency, the declared start equal to the checker's
//! pose (continuity) and the declared end equal to the integrated end (nonholonomic
//! consistency); and for the plan: the start and goal reached, the cost recounted as forward
//! length + Q × backward length against the reported cost and the pieces' costs.
//!
//! Tolerances ([`Tolerance`]): 1e-6 m on positions and clearances, 1e-6 rad on angles,
//! 1e-9 relative on costs. Between 1 mm samples a disc can dip into an obstacle by at most
//! ds²/(8ρ) for a path of curvature radius ρ (below 1e-6 m for ρ ≥ 0.125 m).

use std::f64::consts::PI;

pub mod geometry;
pub mod motion;

use vigil_planner::scene::Scene;
use vigil_planner::synthesis::{Direction, Kind, Segment, Sign};

use geometry::{segment_enters, signed_area, signed_distance, wrap};
pub use motion::{Motion, Pose3};

/// Distance (metres) within which a landmark counts as mounted on an obstacle face; the
/// sightline's last stretch of this length is not tested for occlusion.
pub const FACE_TOLERANCE: f64 = 1e-3;

/// A landmark as the checker sees it.
#[derive(Clone, Debug, PartialEq)]
pub struct Seen {
    /// Planar position, metres.
    pub xy: [f64; 2],
    /// World heading of the outward normal (radians), if the landmark is seen from one side.
    pub facing: Option<f64>,
    /// Largest angle between the normal and the direction to the robot, radians.
    pub max_incidence: f64,
    /// Width across the face, metres (0: a point).
    pub width: f64,
    /// The faces of a tag column, each a faced landmark of its own (empty otherwise): the
    /// column is seen when one of them is.
    pub faces: Vec<Seen>,
}

/// The scene rules, in the checker's own terms (world frame, metres, radians).
#[derive(Clone, Debug, PartialEq)]
pub struct World {
    /// Walkable rectangle: min and max corners.
    pub bounds: [[f64; 2]; 2],
    /// Robot disc radius.
    pub radius: f64,
    /// Bearing limits (φ−, φ+).
    pub fov: (f64, f64),
    /// Sensor distance limits (r_min, r_max).
    pub range: (f64, f64),
    /// Backward penalty Q.
    pub q: f64,
    /// Undilated obstacle polygons.
    pub obstacles: Vec<Vec<[f64; 2]>>,
    /// Landmarks in scene order.
    pub landmarks: Vec<Seen>,
    /// How far the camera rides from the disc's centre, metres.
    pub camera_offset: f64,
    /// The detector's size rule: (focal length, smallest side), pixels.
    pub detection: Option<(f64, f64)>,
}

impl World {
    /// The rules of `scene`. A landmark within [`FACE_TOLERANCE`] of an obstacle's boundary
    /// faces along the outward normal of the nearest edge (derived here) and is seen from its
    /// front half-plane (incidence ≤ 90°); the others are seen from every side. The scene's
    /// explicit `facing` and `max_incidence` are used where given.
    pub fn from_scene(scene: &Scene) -> World {
        let obstacles: Vec<Vec<[f64; 2]>> =
            scene.obstacles.iter().map(|o| o.polygon.clone()).collect();
        let landmarks = scene
            .landmarks
            .iter()
            .map(|l| {
                let xy = [l.position[0], l.position[1]];
                // an explicit facing and incidence limit are taken from the scene;
                // face-mounted landmarks are resolved here, independently of the scene's
                // validation
                let (facing, max_incidence) = (
                    l.facing.or_else(|| face_normal(xy, &obstacles)),
                    l.max_incidence,
                );
                // a tag column: four faces on the sides of its square, normals along the
                // axes, each with the column's incidence limit
                let faces = l
                    .column
                    .map(|half| {
                        [0.0, 0.5 * PI, PI, 1.5 * PI]
                            .iter()
                            .map(|&n: &f64| Seen {
                                xy: [xy[0] + half * n.cos(), xy[1] + half * n.sin()],
                                facing: Some(n),
                                max_incidence,
                                width: l.width,
                                faces: Vec::new(),
                            })
                            .collect()
                    })
                    .unwrap_or_default();
                Seen {
                    xy,
                    facing,
                    max_incidence,
                    width: l.width,
                    faces,
                }
            })
            .collect();
        World {
            bounds: [scene.bounds.min, scene.bounds.max],
            radius: scene.robot.radius,
            fov: scene.robot.fov,
            range: scene.robot.range,
            q: scene.planner.q_backward,
            obstacles,
            landmarks,
            camera_offset: scene.robot.camera.offset,
            detection: scene.robot.camera.detection.map(|d| (d.focal_px, d.min_px)),
        }
    }

    /// The first rule the robot disc at `p` breaks, if any.
    pub fn disc_violation(&self, p: [f64; 2], tol: &Tolerance) -> Option<Breach> {
        let [lo, hi] = self.bounds;
        let r = self.radius - tol.position;
        if p[0] - r < lo[0] || p[1] - r < lo[1] || p[0] + r > hi[0] || p[1] + r > hi[1] {
            return Some(Breach::OutOfBounds);
        }
        for (k, polygon) in self.obstacles.iter().enumerate() {
            let clearance = signed_distance(p, polygon);
            if clearance < r {
                return Some(Breach::Collision {
                    obstacle: k,
                    clearance,
                });
            }
        }
        None
    }

    /// The first rule that keeps landmark `l` from being seen from `pose`, if any.
    pub fn sight_violation(&self, l: usize, pose: Pose3, tol: &Tolerance) -> Option<Breach> {
        let seen = &self.landmarks[l];
        let p = [pose[0], pose[1]];
        let (dx, dy) = (seen.xy[0] - pose[0], seen.xy[1] - pose[1]);
        let phi = wrap(dy.atan2(dx) - pose[2]);
        if phi < self.fov.0 - tol.angle || phi > self.fov.1 + tol.angle {
            return Some(Breach::OutsideFov { phi });
        }
        if seen.faces.is_empty() {
            return self.face_violation(seen, p, tol);
        }
        // a column: seen when some face is; else the breach of the face turned most towards p
        let mut best: Option<(f64, Breach)> = None;
        for face in &seen.faces {
            let breach = self.face_violation(face, p, tol)?;
            let n = face.facing.unwrap_or(0.0);
            let off = wrap((pose[1] - seen.xy[1]).atan2(pose[0] - seen.xy[0]) - n).abs();
            if best.as_ref().is_none_or(|(b, _)| off < *b) {
                best = Some((off, breach));
            }
        }
        best.map(|(_, b)| b)
    }

    /// The first rule other than the field of view that keeps `seen` (one landmark or one
    /// face of a column) from being seen from the camera disc about `p`.
    fn face_violation(&self, seen: &Seen, p: [f64; 2], tol: &Tolerance) -> Option<Breach> {
        let e = self.camera_offset;
        let (dx, dy) = (seen.xy[0] - p[0], seen.xy[1] - p[1]);
        let distance = dx.hypot(dy);
        if distance - e < self.range.0 - tol.position || distance + e > self.range.1 + tol.position
        {
            return Some(Breach::OutOfRange { distance });
        }
        if let Some(n) = seen.facing {
            let angle = wrap((-dy).atan2(-dx) - n).abs();
            if angle > seen.max_incidence + tol.angle {
                return Some(Breach::Incidence { angle });
            }
            if e > 0.0 && seen.max_incidence < PI {
                // the camera disc must stay inside the cone: e from both boundary rays
                for side in [-1.0, 1.0] {
                    let a = n + side * seen.max_incidence;
                    let far = [seen.xy[0] + a.cos(), seen.xy[1] + a.sin()];
                    let gap = geometry::ray_distance(p, seen.xy, far);
                    if gap < e - tol.position {
                        return Some(Breach::Incidence { angle });
                    }
                }
            }
        }
        if let Some((focal, min_px)) = self.detection
            && seen.width > 0.0
        {
            let big_d = seen.width * focal / min_px;
            let excess = match seen.facing {
                Some(n) => {
                    let (ux, uy) = (-dx, -dy); // p − L
                    let (nx, ny) = (n.cos(), n.sin());
                    let g = ux * ux + uy * uy - big_d * (ux * nx + uy * ny);
                    let grad = (2.0 * ux - big_d * nx).hypot(2.0 * uy - big_d * ny);
                    (g + e * grad + e * e) / big_d
                }
                None => distance + e - big_d,
            };
            if excess > tol.position {
                return Some(Breach::TooSmall { excess });
            }
        }
        if distance > FACE_TOLERANCE
            && let Some(k) = self.occluder(seen, p, distance, tol)
        {
            return Some(Breach::Occluded { obstacle: k });
        }
        None
    }

    /// The first obstacle that hides part of the face of `seen` from some camera position
    /// within the offset of `p`.
    fn occluder(&self, seen: &Seen, p: [f64; 2], distance: f64, tol: &Tolerance) -> Option<usize> {
        let e = self.camera_offset;
        let face = face_segment(seen);
        let lambda0 = FACE_TOLERANCE / distance;
        for (k, polygon) in self.obstacles.iter().enumerate() {
            let hidden = if e > 0.0 {
                (0..polygon.len()).any(|i| {
                    let edge = [polygon[i], polygon[(i + 1) % polygon.len()]];
                    geometry::sweep_meets(edge, p, face, e, lambda0, tol.position)
                })
            } else {
                let ends = [
                    geometry::towards(p, face[0], FACE_TOLERANCE),
                    geometry::towards(p, face[1], FACE_TOLERANCE),
                ];
                ends.iter()
                    .any(|&end| segment_enters(p, end, polygon, tol.position))
                    || polygon.iter().any(|&v| {
                        geometry::strictly_inside_triangle(v, [p, face[0], face[1]], tol.position)
                    })
            };
            if hidden {
                return Some(k);
            }
        }
        None
    }

    /// Samples `motion` over `extent` (metres of travel, or 1 for a rotation of `turn`
    /// radians) and appends the first breach of each kind, guided by landmark `l`, to `out`,
    /// tagged with `piece`. Returns the number of samples.
    #[allow(clippy::too_many_arguments)]
    pub fn check_motion(
        &self,
        piece: usize,
        motion: &Motion,
        extent: f64,
        turn: f64,
        l: usize,
        sampling: &Sampling,
        out: &mut Vec<Violation>,
    ) -> usize {
        let n = if let Motion::Rotate { .. } = motion {
            (turn.abs() / sampling.max_dtheta).ceil().max(1.0) as usize
        } else {
            (extent / sampling.max_ds).ceil().max(1.0) as usize
        };
        let tol = &sampling.tolerance;
        let mut seen_kinds: Vec<std::mem::Discriminant<Breach>> = Vec::new();
        for i in 0..=n {
            let s = extent * i as f64 / n as f64;
            let pose = motion.at(s);
            let breaches = [
                self.disc_violation([pose[0], pose[1]], tol),
                self.sight_violation(l, pose, tol),
            ];
            for breach in breaches.into_iter().flatten() {
                let kind = std::mem::discriminant(&breach);
                if !seen_kinds.contains(&kind) {
                    seen_kinds.push(kind);
                    out.push(Violation::Sample {
                        piece,
                        s,
                        pose,
                        landmark: l,
                        breach,
                    });
                }
            }
        }
        n + 1
    }
}

/// The outward normal heading of the obstacle edge within [`FACE_TOLERANCE`] of `xy`, if any.
fn face_normal(xy: [f64; 2], obstacles: &[Vec<[f64; 2]>]) -> Option<f64> {
    let mut best: Option<(f64, f64)> = None;
    for polygon in obstacles {
        let ccw = signed_area(polygon) > 0.0;
        for i in 0..polygon.len() {
            let (a, b) = (polygon[i], polygon[(i + 1) % polygon.len()]);
            let d = geometry::segment_distance(xy, a, b);
            if d <= FACE_TOLERANCE && best.is_none_or(|(bd, _)| d < bd) {
                let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
                // the interior is on the left of a counter-clockwise edge: outward is right
                let normal = if ccw { (ey, -ex) } else { (-ey, ex) };
                best = Some((d, normal.1.atan2(normal.0)));
            }
        }
    }
    best.map(|(_, heading)| heading)
}

/// Tolerances of the checker.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    /// Positions, clearances, range (metres).
    pub position: f64,
    /// Bearings, headings, incidence (radians).
    pub angle: f64,
    /// Relative, on costs.
    pub cost: f64,
}

impl Default for Tolerance {
    /// 1e-6 m, 1e-6 rad, 1e-9 relative.
    fn default() -> Tolerance {
        Tolerance {
            position: 1e-6,
            angle: 1e-6,
            cost: 1e-9,
        }
    }
}

/// How densely the checker samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sampling {
    /// Largest travel between samples, metres.
    pub max_ds: f64,
    /// Largest rotation between samples, radians.
    pub max_dtheta: f64,
    /// Tolerances of the tests.
    pub tolerance: Tolerance,
}

impl Default for Sampling {
    /// 1 mm, 0.1°, default tolerances.
    fn default() -> Sampling {
        Sampling {
            max_ds: 1e-3,
            max_dtheta: 0.1f64.to_radians(),
            tolerance: Tolerance::default(),
        }
    }
}

/// A rule broken at one sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Breach {
    /// The disc leaves the bounds.
    OutOfBounds,
    /// The disc enters obstacle `obstacle` (clearance of the centre, metres, below the radius).
    Collision { obstacle: usize, clearance: f64 },
    /// The guiding landmark's bearing is outside the field of view.
    OutsideFov { phi: f64 },
    /// The guiding landmark is out of range.
    OutOfRange { distance: f64 },
    /// The sightline enters obstacle `obstacle`.
    Occluded { obstacle: usize },
    /// The landmark is seen at `angle` from its normal, beyond its limit (or some camera
    /// position within the offset is).
    Incidence { angle: f64 },
    /// From some camera position the landmark projects smaller than the detector needs
    /// (`excess`: how far, in metres of the size disc's radius, it is beyond the rule).
    TooSmall { excess: f64 },
}

/// The face of `seen` as a segment across its normal, its last [`FACE_TOLERANCE`] at both
/// ends left out; both ends at the centre for a point landmark or one without a facing.
fn face_segment(seen: &Seen) -> [[f64; 2]; 2] {
    let half = 0.5 * seen.width - FACE_TOLERANCE;
    match seen.facing {
        Some(n) if half > 0.0 => {
            let (tx, ty) = (-n.sin() * half, n.cos() * half);
            [
                [seen.xy[0] - tx, seen.xy[1] - ty],
                [seen.xy[0] + tx, seen.xy[1] + ty],
            ]
        }
        _ => [seen.xy, seen.xy],
    }
}

/// One failed test.
#[derive(Clone, Debug, PartialEq)]
pub enum Violation {
    /// A sample of piece `piece` at `s` (metres along it, or fraction of a rotation) breaks a
    /// rule.
    Sample {
        piece: usize,
        s: f64,
        pose: Pose3,
        landmark: usize,
        breach: Breach,
    },
    /// The piece names no landmark of the scene.
    BadLandmark { piece: usize, landmark: usize },
    /// The piece's kind, direction and length do not fit together.
    Malformed { piece: usize, reason: &'static str },
    /// The piece holds a non-finite number.
    NotFinite { piece: usize },
    /// The piece does not start where the checker's pose is.
    Discontinuous { piece: usize, gap: f64, turn: f64 },
    /// The declared end is not where the primitive leads (nonholonomic inconsistency).
    EndMismatch { piece: usize, gap: f64, turn: f64 },
    /// A spiral's bearing is not the FOV bound of its sign.
    SpiralOffBound { piece: usize, phi: f64, bound: f64 },
    /// A rotation sweeps the bearing out of the field of view (from → to, unwrapped).
    SweepLeavesFov { piece: usize, from: f64, to: f64 },
    /// A piece's declared cost is not its length (× Q backward).
    PieceCost {
        piece: usize,
        declared: f64,
        recounted: f64,
    },
    /// The reported plan cost is not the recounted one.
    PlanCost { reported: f64, recounted: f64 },
    /// The plan does not start at the start pose.
    StartMissed { gap: f64, turn: f64 },
    /// The plan does not end at the goal pose.
    GoalMissed { gap: f64, turn: f64 },
}

/// The checker's verdict.
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    /// Every failed test (the first of each breach kind per piece).
    pub violations: Vec<Violation>,
    /// Recounted cost: forward length + Q × backward length, metres.
    pub cost: f64,
    /// Recounted length, metres.
    pub length: f64,
    /// Number of poses tested.
    pub samples: usize,
}

impl Report {
    /// Whether every test passed.
    pub fn is_valid(&self) -> bool {
        self.violations.is_empty()
    }
}

fn pose_gap(a: Pose3, b: Pose3) -> (f64, f64) {
    ((a[0] - b[0]).hypot(a[1] - b[1]), wrap(a[2] - b[2]).abs())
}

/// Checks the plan `pieces` (segment, guiding landmark index) from `start` to `goal` whose
/// reported cost is `reported_cost`, against `world` (see the module documentation).
pub fn check_plan(
    world: &World,
    start: Pose3,
    goal: Pose3,
    pieces: &[(Segment, usize)],
    reported_cost: f64,
    sampling: &Sampling,
) -> Report {
    let tol = sampling.tolerance;
    let mut out = Vec::new();
    let (mut cost, mut length, mut samples) = (0.0, 0.0, 0usize);
    let mut at = start;
    for (piece, (segment, l)) in pieces.iter().enumerate() {
        let l = *l;
        let numbers = [
            segment.start.x,
            segment.start.y,
            segment.start.theta,
            segment.end.x,
            segment.end.y,
            segment.end.theta,
            segment.length,
            segment.cost,
        ];
        if numbers.iter().any(|v| !v.is_finite()) {
            out.push(Violation::NotFinite { piece });
            return Report {
                violations: out,
                cost,
                length,
                samples,
            };
        }
        if l >= world.landmarks.len() {
            out.push(Violation::BadLandmark { piece, landmark: l });
            continue;
        }
        let declared_start = [segment.start.x, segment.start.y, segment.start.theta];
        let (gap, turn) = pose_gap(declared_start, at);
        if gap > tol.position || turn > tol.angle {
            out.push(Violation::Discontinuous { piece, gap, turn });
        }
        let d = match (segment.kind, segment.direction) {
            (Kind::Rotate, Direction::InPlace) => 0.0,
            (Kind::Rotate, _) => {
                out.push(Violation::Malformed {
                    piece,
                    reason: "a rotation must be in place",
                });
                0.0
            }
            (_, Direction::InPlace) => {
                out.push(Violation::Malformed {
                    piece,
                    reason: "a line or spiral must move",
                });
                continue;
            }
            (_, Direction::Forward) => 1.0,
            (_, Direction::Backward) => -1.0,
        };
        if segment.length < 0.0 || (d == 0.0 && segment.length != 0.0) {
            out.push(Violation::Malformed {
                piece,
                reason: "negative length, or a rotation with a length",
            });
        }
        let declared_end = [segment.end.x, segment.end.y, segment.end.theta];
        let (motion, extent, turn) = match segment.kind {
            Kind::Rotate => {
                let turn = wrap(segment.end.theta - segment.start.theta);
                (Motion::Rotate { start: at, turn }, 1.0, turn)
            }
            Kind::Line => (Motion::Line { start: at, d }, segment.length, 0.0),
            Kind::Spiral(sign) => {
                let motion = Motion::spiral(at, world.landmarks[l].xy, d);
                if let Motion::Spiral { phi, .. } = motion {
                    let bound = match sign {
                        Sign::Plus => world.fov.1,
                        Sign::Minus => world.fov.0,
                    };
                    if (phi - bound).abs() > tol.angle {
                        out.push(Violation::SpiralOffBound { piece, phi, bound });
                    }
                }
                (motion, segment.length, 0.0)
            }
        };
        if let Motion::Rotate { turn, .. } = motion {
            let from = bearing(world.landmarks[l].xy, at);
            let to = from - turn;
            let (lo, hi) = (world.fov.0 - tol.angle, world.fov.1 + tol.angle);
            if from < lo || from > hi || to < lo || to > hi {
                out.push(Violation::SweepLeavesFov { piece, from, to });
            }
        }
        samples += world.check_motion(piece, &motion, extent, turn, l, sampling, &mut out);
        let end = motion.at(extent);
        let (gap, turn_gap) = pose_gap(declared_end, end);
        if gap > tol.position || turn_gap > tol.angle {
            out.push(Violation::EndMismatch {
                piece,
                gap,
                turn: turn_gap,
            });
        }
        let factor = if d < 0.0 { world.q } else { 1.0 };
        let recounted = factor * segment.length;
        if (segment.cost - recounted).abs() > tol.cost * recounted.max(1.0) {
            out.push(Violation::PieceCost {
                piece,
                declared: segment.cost,
                recounted,
            });
        }
        cost += recounted;
        length += segment.length;
        at = [end[0], end[1], wrap(end[2])];
    }
    if pieces.is_empty() {
        // start = goal: the start pose alone must be free and see some landmark
        samples += 1;
        if let Some(breach) = world.disc_violation([start[0], start[1]], &tol) {
            out.push(Violation::Sample {
                piece: 0,
                s: 0.0,
                pose: start,
                landmark: 0,
                breach,
            });
        }
        let sees =
            (0..world.landmarks.len()).any(|l| world.sight_violation(l, start, &tol).is_none());
        if !sees {
            out.push(Violation::Malformed {
                piece: 0,
                reason: "an empty plan whose pose sees no landmark",
            });
        }
    }
    let (gap, turn) = pose_gap(at, goal);
    if gap > tol.position || turn > tol.angle {
        out.push(Violation::GoalMissed { gap, turn });
    }
    if let Some((first, _)) = pieces.first() {
        let (gap, turn) = pose_gap([first.start.x, first.start.y, first.start.theta], start);
        if gap > tol.position || turn > tol.angle {
            out.push(Violation::StartMissed { gap, turn });
        }
    }
    if (reported_cost - cost).abs() > tol.cost * cost.max(1.0) {
        out.push(Violation::PlanCost {
            reported: reported_cost,
            recounted: cost,
        });
    }
    Report {
        violations: out,
        cost,
        length,
        samples,
    }
}

/// Bearing of `landmark` from `pose`, radians, wrapped.
fn bearing(landmark: [f64; 2], pose: Pose3) -> f64 {
    wrap((landmark[1] - pose[1]).atan2(landmark[0] - pose[0]) - pose[2])
}

#[cfg(test)]
mod tests;
