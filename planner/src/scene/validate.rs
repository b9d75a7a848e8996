//! From the file as written to a [`Scene`]: every check, every unit conversion.

use std::f64::consts::PI;
use std::path::Path;

use geo::{Area, Contains, Distance, Euclidean, LineString, Point, Polygon, Validation};
use vigil_geom::mounting::{face_of, point_segment_distance};
use vigil_geom::wrap_angle as wrap;
use vigil_vision::apriltag::Family;

use super::ranges::{self, Range};
use super::raw::{RawFov, RawLandmarkKind, RawScene};
use super::{
    Bounds, Camera, DEFAULT_OBSTACLE_HEIGHT, Detection, Diagnostic, Landmark, LandmarkKind,
    Obstacle, PlannerParams, Query, ReducedRobot, Scene, SceneError, SpanIndex,
};

/// Collects problems with the field they belong to.
struct Checker<'a> {
    spans: &'a SpanIndex,
    found: Vec<Diagnostic>,
}

impl Checker<'_> {
    fn bad(&mut self, field: &str, reason: impl Into<String>) {
        let (line, column) = self.spans.line_col(self.spans.offset_of(field));
        self.found.push(Diagnostic {
            line,
            column,
            field: field.to_string(),
            reason: reason.into(),
        });
    }

    /// Records non-finite elements; true when all are finite.
    fn finite(&mut self, field: &str, values: &[f64]) -> bool {
        let mut ok = true;
        for (i, v) in values.iter().enumerate() {
            if !v.is_finite() {
                let path = if values.len() == 1 {
                    field.to_string()
                } else {
                    format!("{field}[{i}]")
                };
                self.bad(&path, format!("must be a finite number, got {v}"));
                ok = false;
            }
        }
        ok
    }

    /// Records a value that is not finite or lies outside `range`; true when it lies inside.
    fn within(&mut self, field: &str, v: f64, range: Range) -> bool {
        if !self.finite(field, &[v]) {
            return false;
        }
        if !range.contains(v) {
            self.bad(field, range.reason(v));
            return false;
        }
        true
    }

    /// [`Checker::within`] for each element `field[i]` of `values`, whose paths start at
    /// `first`; true when all lie inside.
    fn within_each(&mut self, field: &str, first: usize, values: &[f64], range: Range) -> bool {
        let mut ok = true;
        for (i, &v) in values.iter().enumerate() {
            ok &= self.within(&format!("{field}[{}]", first + i), v, range);
        }
        ok
    }
}

pub(super) fn build(raw: RawScene, source: &Path, spans: &SpanIndex) -> Result<Scene, SceneError> {
    let mut c = Checker {
        spans,
        found: Vec::new(),
    };
    let bounds = bounds(&mut c, &raw);
    let robot = robot(&mut c, &raw);
    let planner = planner(&mut c, &raw);
    let obstacles = obstacles(&mut c, &raw);
    let landmarks = landmarks(&mut c, &raw, source, bounds, &obstacles);
    let query = raw.query.as_ref().map(|q| {
        query(
            &mut c, q.start, q.goal, bounds, &robot, &obstacles, &landmarks,
        )
    });
    if !c.found.is_empty() {
        c.found.sort_by_key(|d| (d.line, d.column));
        return Err(SceneError::Invalid {
            file: source.to_path_buf(),
            diagnostics: c.found,
        });
    }
    Ok(Scene {
        source: source.to_path_buf(),
        bounds,
        robot,
        planner,
        landmarks,
        obstacles,
        query,
    })
}

fn bounds(c: &mut Checker, raw: &RawScene) -> Bounds {
    let b = Bounds {
        min: raw.bounds.min,
        max: raw.bounds.max,
    };
    let finite = c.within_each("bounds.min", 0, &b.min, ranges::COORDINATE)
        & c.within_each("bounds.max", 0, &b.max, ranges::COORDINATE);
    if finite && (b.min[0] >= b.max[0] || b.min[1] >= b.max[1]) {
        c.bad(
            "bounds.max",
            format!(
                "must exceed bounds.min in x and y, got min = {:?}, max = {:?}",
                b.min, b.max
            ),
        );
    }
    b
}

fn robot(c: &mut Checker, raw: &RawScene) -> ReducedRobot {
    let r = &raw.robot;
    c.within("robot.radius", r.radius, ranges::RADIUS);
    c.within("robot.step_length", r.step_length, ranges::STEP);
    c.within("robot.step_width", r.step_width, ranges::STEP);
    let (lo, hi) = match r.fov_deg {
        RawFov::HalfAngle(h) => {
            if c.finite("robot.fov_deg", &[h]) && !(h > 0.0 && h < 90.0) {
                c.bad(
                    "robot.fov_deg",
                    format!(
                        "half-angle must lie in (0°, 90°) so that the aperture lies in (0°, 180°), got {h}°"
                    ),
                );
            }
            (-h, h)
        }
        RawFov::Limits([lo, hi]) => {
            if c.finite("robot.fov_deg", &[lo, hi]) {
                if !(lo > -90.0 && hi < 90.0 && lo < hi) {
                    c.bad(
                        "robot.fov_deg",
                        format!(
                            "bearing limits [φ−, φ+] must satisfy -90° < φ− < φ+ < 90° (aperture in (0°, 180°)), got [{lo}°, {hi}°]"
                        ),
                    );
                } else if !(lo < 0.0 && hi > 0.0) {
                    c.bad(
                        "robot.fov_deg",
                        format!(
                            "the optical axis must lie inside the field of view (φ− < 0° < φ+), got [{lo}°, {hi}°]"
                        ),
                    );
                }
            }
            (lo, hi)
        }
    };
    // A landmark inside the robot's own disc has no bearing (and the sightline starts past it):
    // the effective r_min is at least the radius.
    let range = match r.range {
        None => (r.radius.max(0.0), f64::INFINITY),
        Some([rmin, rmax]) => {
            if c.finite("robot.range", &[rmin, rmax]) && !(0.0 <= rmin && rmin < rmax) {
                c.bad(
                    "robot.range",
                    format!("must be [r_min, r_max] with 0 <= r_min < r_max, got [{rmin}, {rmax}]"),
                );
            }
            if rmax.is_finite() && !ranges::RANGE_MAX.contains(rmax) {
                c.bad("robot.range[1]", ranges::RANGE_MAX.reason(rmax));
            }
            (rmin.max(r.radius), rmax)
        }
    };
    ReducedRobot {
        radius: r.radius,
        fov: (lo.to_radians(), hi.to_radians()),
        range,
        step_length: r.step_length,
        step_width: r.step_width,
        camera: camera(c, r),
    }
}

/// The camera's offset from the disc's centre and the detector's size rule.
fn camera(c: &mut Checker, r: &super::raw::RawRobot) -> Camera {
    let offset = r.camera_offset.unwrap_or(0.0);
    if c.finite("robot.camera_offset", &[offset])
        && r.radius.is_finite()
        && !(0.0..=r.radius).contains(&offset)
    {
        c.bad(
            "robot.camera_offset",
            format!(
                "must lie in [0, robot.radius] = [0, {}] m (the camera rides inside the robot's disc), got {offset}",
                r.radius
            ),
        );
    }
    let detection = match (r.camera_focal_px, r.min_landmark_px) {
        (None, None) => None,
        (Some(focal_px), Some(min_px)) => {
            for (field, v, lo, hi) in [
                ("robot.camera_focal_px", focal_px, 1.0, 1e5),
                ("robot.min_landmark_px", min_px, 1.0, 1e4),
            ] {
                if c.finite(field, &[v]) && !(lo..=hi).contains(&v) {
                    c.bad(field, format!("must lie in [{lo}, {hi}] px, got {v}"));
                }
            }
            Some(Detection { focal_px, min_px })
        }
        (Some(_), None) => {
            c.bad(
                "robot.camera_focal_px",
                "needs `min_landmark_px` too: the size rule is the pair",
            );
            None
        }
        (None, Some(_)) => {
            c.bad(
                "robot.min_landmark_px",
                "needs `camera_focal_px` too: the size rule is the pair",
            );
            None
        }
    };
    Camera { offset, detection }
}

fn planner(c: &mut Checker, raw: &RawScene) -> PlannerParams {
    let p = &raw.planner;
    c.within("planner.q_backward", p.q_backward, ranges::Q_BACKWARD);
    c.within("planner.mu", p.mu, ranges::MU);
    c.within("planner.gamma", p.gamma, ranges::GAMMA);
    if p.shortcut_iterations > ranges::MAX_SHORTCUT_ITERATIONS {
        c.bad(
            "planner.shortcut_iterations",
            format!(
                "must lie in [0, {}], got {}",
                ranges::MAX_SHORTCUT_ITERATIONS,
                p.shortcut_iterations
            ),
        );
    }
    PlannerParams {
        q_backward: p.q_backward,
        mu: p.mu,
        gamma: p.gamma,
        shortcut_iterations: p.shortcut_iterations,
        seed: p.seed,
    }
}

fn landmarks(
    c: &mut Checker,
    raw: &RawScene,
    source: &Path,
    bounds: Bounds,
    obstacles: &[Obstacle],
) -> Vec<Landmark> {
    if raw.landmark.is_empty() {
        c.bad("landmark", "a scene needs at least one [[landmark]]");
    }
    let base = source.parent().unwrap_or(Path::new(""));
    let mut out: Vec<Landmark> = Vec::with_capacity(raw.landmark.len());
    for (i, l) in raw.landmark.iter().enumerate() {
        let f = |name: &str| format!("landmark[{i}].{name}");
        if l.name.trim().is_empty() {
            c.bad(&f("name"), "must not be empty");
        } else if out.iter().any(|o| o.name == l.name) {
            c.bad(&f("name"), format!("duplicate landmark name {:?}", l.name));
        }
        let planar = c.within_each(&f("position"), 0, &l.position[..2], ranges::COORDINATE);
        c.within_each(&f("position"), 2, &l.position[2..], ranges::HEIGHT);
        if planar && !bounds.contains([l.position[0], l.position[1]]) {
            c.bad(
                &f("position"),
                format!(
                    "({}, {}) lies outside the bounds {:?}..{:?}",
                    l.position[0], l.position[1], bounds.min, bounds.max
                ),
            );
        }
        let kind = match l.kind {
            RawLandmarkKind::Apriltag => {
                for (key, given) in [
                    ("model", l.model.is_some()),
                    ("init", l.init.is_some()),
                    ("texture", l.texture.is_some()),
                    ("tracker", l.tracker.is_some()),
                ] {
                    if given {
                        c.bad(&f(key), "only landmarks of kind \"model\" take this key");
                    }
                }
                let family = match &l.family {
                    None => {
                        c.bad(&f("kind"), "an apriltag landmark needs `family`");
                        String::new()
                    }
                    Some(fam)
                        if fam.parse::<Family>().ok().map(Family::name) != Some(fam.as_str()) =>
                    {
                        c.bad(
                            &f("family"),
                            format!(
                                "unknown AprilTag family {fam:?}; expected one of {}",
                                Family::ALL.map(Family::name).join(", ")
                            ),
                        );
                        fam.clone()
                    }
                    Some(fam) => fam.clone(),
                };
                let ids = match (l.id, &l.ids) {
                    (Some(id), None) => {
                        tag_id(c, &f("id"), &family, Some(id));
                        vec![id]
                    }
                    (None, Some(ids)) => {
                        if ids.len() != 4 {
                            c.bad(
                                &f("ids"),
                                format!(
                                    "a tag column has four faces: give four ids (east, north, west, south faces), got {}",
                                    ids.len()
                                ),
                            );
                        } else if (1..4).any(|j| ids[..j].contains(&ids[j])) {
                            c.bad(
                                &f("ids"),
                                format!(
                                    "the four ids must differ (the tracker tells the faces apart by id), got {ids:?}"
                                ),
                            );
                        }
                        for (j, &id) in ids.iter().enumerate() {
                            tag_id(c, &format!("{}[{j}]", f("ids")), &family, Some(id));
                        }
                        ids.clone()
                    }
                    (Some(_), Some(_)) => {
                        c.bad(
                            &f("ids"),
                            "give `id` (one board) or `ids` (a column of four), not both",
                        );
                        Vec::new()
                    }
                    (None, None) => {
                        c.bad(
                            &f("kind"),
                            "an apriltag landmark needs `id` (one board) or `ids` (a column of four tags)",
                        );
                        Vec::new()
                    }
                };
                let size = match l.size {
                    None => {
                        c.bad(&f("kind"), "an apriltag landmark needs `size` (metres)");
                        0.0
                    }
                    Some(s) => {
                        c.within(&f("size"), s, ranges::TAG_SIZE);
                        s
                    }
                };
                if l.width.is_some() {
                    c.bad(
                        &f("width"),
                        "an AprilTag's width is its `size`; `width` is for model landmarks",
                    );
                }
                LandmarkKind::Apriltag { family, ids, size }
            }
            RawLandmarkKind::Model => {
                for (key, given) in [
                    ("family", l.family.is_some()),
                    ("id", l.id.is_some()),
                    ("ids", l.ids.is_some()),
                    ("size", l.size.is_some()),
                ] {
                    if given {
                        c.bad(&f(key), "only landmarks of kind \"apriltag\" take this key");
                    }
                }
                let file = |c: &mut Checker, key: &str, rel: &str| {
                    let p = base.join(rel);
                    if !p.is_file() {
                        c.bad(
                            &f(key),
                            format!(
                                "file {rel:?} does not exist (paths are relative to the scene file's folder)"
                            ),
                        );
                    }
                    p
                };
                let model = match &l.model {
                    None => {
                        c.bad(&f("kind"), "a model landmark needs `model` (a .cao file)");
                        Default::default()
                    }
                    Some(m) => file(c, "model", m),
                };
                let init = l.init.as_ref().map(|i| file(c, "init", i));
                let texture = l.texture.as_ref().map(|t| file(c, "texture", t));
                let klt = match l.tracker.as_deref() {
                    None | Some("edges+klt") => true,
                    Some("edges") => false,
                    Some(other) => {
                        c.bad(
                            &f("tracker"),
                            format!(
                                "unknown tracker {other:?}; expected \"edges+klt\" (moving edges and KLT points, the default) or \"edges\" (for a face without texture)"
                            ),
                        );
                        true
                    }
                };
                LandmarkKind::Model {
                    model,
                    init,
                    texture,
                    klt,
                }
            }
        };
        let column = match &kind {
            LandmarkKind::Apriltag { family, ids, size } if l.ids.is_some() => {
                let half = family
                    .parse::<Family>()
                    .map(|fam| 0.5 * fam.grid().board_side(*size))
                    .unwrap_or(0.5 * size);
                if ids.len() == 4 && size.is_finite() {
                    column_clear_of_obstacles(c, i, l, half, obstacles);
                }
                Some(half)
            }
            _ => None,
        };
        let (facing, max_incidence) = facing(c, i, l, obstacles, column.is_some());
        if let Some(n) = facing {
            face_clear_of_obstacles(c, i, l, n, obstacles);
        }
        let width = match (&kind, l.width) {
            (LandmarkKind::Apriltag { size, .. }, _) => *size,
            (_, None) => 0.0,
            (_, Some(w)) => {
                if c.finite(&f("width"), &[w]) && !(0.0..=100.0).contains(&w) {
                    c.bad(&f("width"), format!("must lie in [0, 100] m, got {w}"));
                }
                w
            }
        };
        out.push(Landmark {
            name: l.name.clone(),
            position: l.position,
            kind,
            facing,
            max_incidence,
            width,
            column,
        });
    }
    out
}

/// The face of a landmark with a facing (its width across the normal, the last
/// [`super::FACE_TOLERANCE`] at both ends left out) must not run into any obstacle: a face
/// partly buried is never seen whole. The face is cut at every crossing with an obstacle's
/// edges and each piece's midpoint tested (the face it is mounted on touches, it does not
/// enter).
fn face_clear_of_obstacles(
    c: &mut Checker,
    i: usize,
    l: &super::raw::RawLandmark,
    n: f64,
    obstacles: &[Obstacle],
) {
    let (field, width) = match (l.kind, l.size, l.width) {
        (RawLandmarkKind::Apriltag, Some(w), _) => ("size", w),
        (RawLandmarkKind::Model, _, Some(w)) => ("width", w),
        _ => return,
    };
    let tol = super::FACE_TOLERANCE;
    let half = 0.5 * width - tol;
    if !(half.is_finite() && half > 0.0) {
        return;
    }
    let p = [l.position[0], l.position[1]];
    let t = [-n.sin() * half, n.cos() * half];
    let (a, b) = ([p[0] - t[0], p[1] - t[1]], [p[0] + t[0], p[1] + t[1]]);
    for (k, o) in obstacles.iter().enumerate() {
        if polygon_problem(&o.polygon).is_some() {
            continue;
        }
        let v = &o.polygon;
        let mut cuts = vec![0.0, 1.0];
        for j in 0..v.len() {
            let (e0, e1) = (v[j], v[(j + 1) % v.len()]);
            let d = [b[0] - a[0], b[1] - a[1]];
            let e = [e1[0] - e0[0], e1[1] - e0[1]];
            let den = d[0] * e[1] - d[1] * e[0];
            if den.abs() < 1e-300 {
                continue;
            }
            let w = [e0[0] - a[0], e0[1] - a[1]];
            let s = (w[0] * e[1] - w[1] * e[0]) / den;
            let u = (w[0] * d[1] - w[1] * d[0]) / den;
            if (0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&u) {
                cuts.push(s);
            }
        }
        cuts.sort_by(f64::total_cmp);
        let poly = to_geo(v);
        let buried = cuts.windows(2).any(|w| {
            let m = 0.5 * (w[0] + w[1]);
            let q = [a[0] + m * (b[0] - a[0]), a[1] + m * (b[1] - a[1])];
            let boundary = (0..v.len())
                .map(|j| point_segment_distance(q, v[j], v[(j + 1) % v.len()]))
                .fold(f64::INFINITY, f64::min);
            poly.contains(&Point::new(q[0], q[1])) && boundary > tol
        });
        if buried {
            c.bad(
                &format!("landmark[{i}].{field}"),
                format!(
                    "the landmark's {width} m face runs into obstacle[{k}]: part of it is buried and it is never seen whole"
                ),
            );
            return;
        }
    }
}

/// A landmark mounted on the face a–b of obstacle `k` must fit on it: its width (an AprilTag's
/// `size`, a model's `width`) may not hang over the face's ends, where the obstacle turns away
/// and would hide or cut it.
fn mounted_width_fits(
    c: &mut Checker,
    i: usize,
    l: &super::raw::RawLandmark,
    p: [f64; 2],
    k: usize,
    a: [f64; 2],
    b: [f64; 2],
) {
    let (field, width) = match (l.kind, l.size, l.width) {
        (RawLandmarkKind::Apriltag, Some(w), _) => ("size", w),
        (RawLandmarkKind::Model, _, Some(w)) => ("width", w),
        _ => return,
    };
    if !(width.is_finite() && width > 0.0) {
        return;
    }
    let len = (b[0] - a[0]).hypot(b[1] - a[1]);
    let along = ((p[0] - a[0]) * (b[0] - a[0]) + (p[1] - a[1]) * (b[1] - a[1])) / len;
    let tol = super::FACE_TOLERANCE;
    if along - 0.5 * width < -tol || along + 0.5 * width > len + tol {
        c.bad(
            &format!("landmark[{i}].{field}"),
            format!(
                "{width} m does not fit on the face of obstacle[{k}] it is mounted on ({len:.3} m long, the landmark's centre {:.3} m from its nearer end): it would hang over the corner",
                along.min(len - along)
            ),
        );
    }
}

/// The landmark's facing (explicit, or the outward normal of the obstacle face it sits on) and
/// its largest incidence angle, radians; reports a landmark buried in an obstacle, a facing
/// that points into the face it is mounted on and an incidence limit outside (0°, 180°].
fn facing(
    c: &mut Checker,
    i: usize,
    l: &super::raw::RawLandmark,
    obstacles: &[Obstacle],
    column: bool,
) -> (Option<f64>, f64) {
    let f = |name: &str| format!("landmark[{i}].{name}");
    if column {
        return column_facing(c, i, l);
    }
    let max_incidence = match l.max_incidence_deg {
        None => PI / 2.0,
        Some(a) => {
            if c.finite(&f("max_incidence_deg"), &[a]) && !(a > 0.0 && a <= 180.0) {
                c.bad(
                    &f("max_incidence_deg"),
                    format!("must lie in (0°, 180°], got {a}°"),
                );
            }
            a.to_radians()
        }
    };
    let explicit = l.facing_deg.and_then(|d| {
        c.within(&f("facing_deg"), d, ranges::HEADING)
            .then_some(wrap(d.to_radians()))
    });
    let p = [l.position[0], l.position[1]];
    if !p.iter().all(|&v| ranges::COORDINATE.contains(v)) {
        return (explicit, max_incidence);
    }
    // The face the landmark is mounted on: the nearest boundary edge within FACE_TOLERANCE
    // (vigil-geom's `mounting`, obstacle by obstacle so that a landmark buried in an obstacle
    // before any face is found is reported).
    let mut face: Option<vigil_geom::Mounting> = None;
    for (k, o) in obstacles.iter().enumerate() {
        if polygon_problem(&o.polygon).is_some() {
            continue;
        }
        if let Some(m) = face_of(p, k, &o.polygon)
            && face.is_none_or(|best| m.distance < best.distance)
        {
            face = Some(m);
        }
        if face.is_none() && to_geo(&o.polygon).contains(&Point::new(p[0], p[1])) {
            c.bad(
                &f("position"),
                format!(
                    "({}, {}) lies inside obstacle[{k}], where it cannot be seen (a landmark on a face must lie within {} m of its boundary)",
                    p[0],
                    p[1],
                    super::FACE_TOLERANCE
                ),
            );
        }
    }
    if let Some(m) = face {
        let polygon = &obstacles[m.obstacle].polygon;
        let (a, b) = (polygon[m.edge], polygon[(m.edge + 1) % polygon.len()]);
        mounted_width_fits(c, i, l, p, m.obstacle, a, b);
    }
    match (explicit, face.map(|m| (m.obstacle, m.normal))) {
        (Some(n), Some((k, normal))) => {
            if wrap(n - normal).abs() >= PI / 2.0 {
                c.bad(
                    &f("facing_deg"),
                    format!(
                        "{}° points into obstacle[{k}], on whose face the landmark sits (outward normal {:.1}°)",
                        l.facing_deg.unwrap_or(f64::NAN),
                        normal.to_degrees()
                    ),
                );
            }
            (Some(n), max_incidence)
        }
        (Some(n), None) => (Some(n), max_incidence),
        (None, Some((_, normal))) => (Some(normal), max_incidence),
        (None, None) => {
            if l.max_incidence_deg.is_some() {
                c.bad(
                    &f("max_incidence_deg"),
                    "needs `facing_deg`: a free-standing landmark without a facing is a point seen from every side",
                );
            }
            (None, max_incidence)
        }
    }
}

/// The incidence limit of each face of a tag column when the scene gives none, degrees.
pub const COLUMN_INCIDENCE_DEG: f64 = 60.0;

/// A tag column is seen from every side: no `facing_deg`, and each face's incidence limit in (45°, 90°] so that the four faces cover every
/// direction with some margin (60° by default).
fn column_facing(c: &mut Checker, i: usize, l: &super::raw::RawLandmark) -> (Option<f64>, f64) {
    let f = |name: &str| format!("landmark[{i}].{name}");
    if l.facing_deg.is_some() {
        c.bad(
            &f("facing_deg"),
            "a tag column is seen from every side (its faces look east, north, west and south); for one board seen from one side give `id` and `facing_deg`",
        );
    }
    let a = l.max_incidence_deg.unwrap_or(COLUMN_INCIDENCE_DEG);
    if l.max_incidence_deg.is_some()
        && c.finite(&f("max_incidence_deg"), &[a])
        && !(a > 45.0 && a <= 90.0)
    {
        c.bad(
            &f("max_incidence_deg"),
            format!(
                "a tag column's faces must each be seen up to more than 45° (so that the four cover every side) and at most 90°: must lie in (45°, 90°], got {a}°"
            ),
        );
    }
    (None, a.to_radians())
}

/// The square of a tag column (half side `half`) must not run into any obstacle: a face
/// partly buried is never seen whole.
fn column_clear_of_obstacles(
    c: &mut Checker,
    i: usize,
    l: &super::raw::RawLandmark,
    half: f64,
    obstacles: &[Obstacle],
) {
    let (x, y) = (l.position[0], l.position[1]);
    if !(x.is_finite() && y.is_finite() && half.is_finite()) {
        return;
    }
    let square = to_geo(&[
        [x - half, y - half],
        [x + half, y - half],
        [x + half, y + half],
        [x - half, y + half],
    ]);
    for (k, o) in obstacles.iter().enumerate() {
        if polygon_problem(&o.polygon).is_some() {
            continue;
        }
        if Euclidean.distance(&square, &to_geo(&o.polygon)) <= super::FACE_TOLERANCE {
            c.bad(
                &format!("landmark[{i}].position"),
                format!(
                    "the tag column ({:.3} m square) at ({x}, {y}) runs into obstacle[{k}]",
                    2.0 * half
                ),
            );
        }
    }
}

/// Reports an AprilTag id outside its family's codes (unknown families are reported apart).
fn tag_id(c: &mut Checker, field: &str, family: &str, id: Option<u32>) {
    let (Some(id), Ok(family)) = (id, family.parse::<Family>()) else {
        return;
    };
    let codes = family.code_count();
    if id >= codes {
        c.bad(
            field,
            format!(
                "{} has {codes} codes: must lie in [0, {}], got {id}",
                family.name(),
                codes - 1
            ),
        );
    }
}

fn obstacles(c: &mut Checker, raw: &RawScene) -> Vec<Obstacle> {
    let mut out = Vec::with_capacity(raw.obstacle.len());
    for (i, o) in raw.obstacle.iter().enumerate() {
        let field = format!("obstacle[{i}].polygon");
        let height = o.height.unwrap_or(DEFAULT_OBSTACLE_HEIGHT);
        if o.height.is_some() {
            c.within(&format!("obstacle[{i}].height"), height, ranges::HEIGHT);
        }
        let mut polygon = o.polygon.clone();
        let mut finite = true;
        for (j, v) in polygon.iter().enumerate() {
            finite &= c.within_each(&format!("{field}[{j}]"), 0, v, ranges::COORDINATE);
        }
        if !finite {
            out.push(Obstacle { polygon, height });
            continue;
        }
        if let Some(reason) = polygon_problem(&polygon) {
            c.bad(&field, reason);
        } else if signed_area(&polygon) < 0.0 {
            polygon.reverse();
        }
        out.push(Obstacle { polygon, height });
    }
    out
}

fn to_geo(points: &[[f64; 2]]) -> Polygon<f64> {
    Polygon::new(
        LineString::from(points.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>()),
        vec![],
    )
}

fn signed_area(points: &[[f64; 2]]) -> f64 {
    to_geo(points).signed_area()
}

/// Why `points` is not a simple polygon with positive area, if it is not.
fn polygon_problem(points: &[[f64; 2]]) -> Option<String> {
    if points.len() < 3 {
        return Some(format!(
            "a polygon needs at least 3 vertices, got {}",
            points.len()
        ));
    }
    for (i, w) in points.windows(2).enumerate() {
        if w[0] == w[1] {
            return Some(format!(
                "vertices {i} and {} are the same point {:?}",
                i + 1,
                w[0]
            ));
        }
    }
    if points.first() == points.last() {
        return Some(
            "the first vertex is repeated as the last: polygons close themselves, give each vertex once"
                .into(),
        );
    }
    let (p0, p1) = (points[0], points[1]);
    let scale = (p1[0] - p0[0]).hypot(p1[1] - p0[1]);
    let collinear = points.iter().all(|p| {
        let cross = (p1[0] - p0[0]) * (p[1] - p0[1]) - (p1[1] - p0[1]) * (p[0] - p0[0]);
        cross.abs() <= 1e-12 * scale * scale.max((p[0] - p0[0]).hypot(p[1] - p0[1]))
    });
    if collinear {
        return Some("degenerate polygon: its vertices are collinear (zero area)".into());
    }
    let poly = to_geo(points);
    if let Some(err) = poly.validation_errors().first() {
        let text = err.to_string();
        let text = text.replace("exterior ring", "the polygon");
        return Some(if text.contains("self-intersection") {
            "the polygon intersects itself: give the vertices in order around its boundary".into()
        } else {
            text
        });
    }
    None
}

fn query(
    c: &mut Checker,
    start: [f64; 3],
    goal: [f64; 3],
    bounds: Bounds,
    robot: &ReducedRobot,
    obstacles: &[Obstacle],
    landmarks: &[Landmark],
) -> Query {
    for (name, cfg) in [("query.start", start), ("query.goal", goal)] {
        let planar = c.within_each(name, 0, &cfg[..2], ranges::COORDINATE);
        if !(c.within_each(name, 2, &cfg[2..], ranges::HEADING) && planar) {
            continue;
        }
        for reason in pose_problems(cfg, bounds, robot, obstacles, landmarks) {
            c.bad(name, reason);
        }
    }
    Query {
        start: [start[0], start[1], start[2].to_radians()],
        goal: [goal[0], goal[1], goal[2].to_radians()],
    }
}

/// Why the configuration `cfg` = [x, y, heading in degrees] breaks the scene's rules for a start
/// or goal: outside the bounds, inside an obstacle or its dilation by the robot radius, or a
/// heading that keeps no landmark in the field of view. Empty when it is fine.
pub(super) fn pose_problems(
    cfg: [f64; 3],
    bounds: Bounds,
    robot: &ReducedRobot,
    obstacles: &[Obstacle],
    landmarks: &[Landmark],
) -> Vec<String> {
    let mut out = Vec::new();
    if !cfg.iter().all(|v| v.is_finite()) {
        out.push(format!("must be finite numbers, got {cfg:?}"));
        return out;
    }
    let p = [cfg[0], cfg[1]];
    if !bounds.contains(p) {
        out.push(format!(
            "({}, {}) lies outside the bounds {:?}..{:?}",
            p[0], p[1], bounds.min, bounds.max
        ));
        return out;
    }
    for (i, o) in obstacles.iter().enumerate() {
        if polygon_problem(&o.polygon).is_some() {
            continue;
        }
        let poly = to_geo(&o.polygon);
        let point = Point::new(p[0], p[1]);
        if poly.contains(&point) {
            out.push(format!("({}, {}) lies inside obstacle[{i}]", p[0], p[1]));
        } else {
            let d = Euclidean.distance(&point, &poly);
            if d < robot.radius {
                out.push(format!(
                    "({}, {}) lies inside obstacle[{i}] dilated by the robot radius {} m (clearance {d:.3} m)",
                    p[0], p[1], robot.radius
                ));
            }
        }
    }
    let theta = cfg[2].to_radians();
    let (lo, hi) = robot.fov;
    let bearings: Vec<(String, f64)> = landmarks
        .iter()
        .map(|l| {
            let phi = wrap((l.position[1] - p[1]).atan2(l.position[0] - p[0]) - theta);
            (l.name.clone(), phi)
        })
        .collect();
    if !bearings.is_empty() && !bearings.iter().any(|(_, phi)| (lo..=hi).contains(phi)) {
        let seen: Vec<String> = bearings
            .iter()
            .map(|(n, phi)| format!("{n} at {:.1}°", phi.to_degrees()))
            .collect();
        out.push(format!(
            "heading {}° keeps no landmark in the field of view [{:.1}°, {:.1}°] (bearings: {})",
            cfg[2],
            lo.to_degrees(),
            hi.to_degrees(),
            seen.join(", ")
        ));
    }
    out
}
