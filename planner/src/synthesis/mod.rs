//! Optimal free-space synthesis for the reduced model (paper §4.2, `docs/synthesis.md` §2–4): the
//! cheapest path between two poses of a differential-drive robot that keeps a landmark
//! inside its camera's horizontal field of view, made of logarithmic spirals S±, straight
//! lines L and rotations in place R, with backward motion costing Q per metre (eq. 4).
//!
//! [`shortest`] normalises the query (landmark at the origin, start at distance 1 on the
//! x axis, optionally mirrored), evaluates every candidate word family in closed form (at
//! most one monotone 1-D root each; `words`), for both orientations and the windings that
//! can matter, keeps the cheapest valid one and maps it back to the world. Behind the
//! landmark, where no optimum exists (W9), it returns an ε-optimal path that keeps the
//! sensor's minimum range and says so ([`Optimality::EpsilonOptimal`]).
//!
//! Frames and units: world frame, metres, radians; headings counter-clockwise from world
//! x; the bearing φ of the landmark is measured counter-clockwise from the heading.
//!
//! ```
//! use vigil_planner::synthesis::{shortest, Fov, Optimality, Pose, Query};
//! let query = Query::new(
//!     Pose::new(3.0, 0.0, std::f64::consts::PI),   // facing the landmark
//!     Pose::new(0.0, 2.0, -std::f64::consts::FRAC_PI_2),
//!     [0.0, 0.0],
//!     Fov::symmetric(30f64.to_radians()),
//!     1.0,
//! );
//! let path = shortest(&query).unwrap();
//! assert_eq!(path.optimality(), Optimality::Optimal);
//! assert!(path.cost() >= 1.0 && path.cost() < 5.0);
//! println!("{}: {:.3} m", path.word(), path.length());
//! ```

mod build;
mod constants;
mod error;
mod line;
mod normalise;
mod path;
mod pose;
mod primitive;
mod root;
mod spiral;
mod tangent;
mod words;

pub use error::SynthesisError;
pub use path::{Optimality, Path};
pub use pose::{Fov, Pose, Query};
pub use primitive::{Direction, Kind, Sample, Segment, Sign, bearing, wrap};

use build::{Builder, chatter_pieces, shape_pieces};
use constants::Constants;
use normalise::{Frame, Polar};
use std::f64::consts::TAU;
use words::{Shape, w9_via_landmark::Chatter};

/// Default minimum range, as a fraction of the smaller start/goal distance.
pub const DEFAULT_R_MIN_FRACTION: f64 = 0.01;
/// Largest winding tried (a guard; the sweep bound stops far earlier).
const MAX_WINDINGS: usize = 64;

/// The cheapest path of `query` (see the module documentation), or why there is none.
pub fn shortest(query: &Query) -> Result<Path, SynthesisError> {
    let checked = validate(query)?;
    let Checked {
        frame,
        g,
        r_min_n,
        same_place,
    } = checked;
    let (start, goal, fov, q) = (query.start, query.goal, query.fov, query.q);
    let segments_of = |plan: &Plan| -> Vec<Segment> {
        let frame = Frame {
            mirror: plan.mirror,
            ..frame
        };
        let mut builder = Builder::new(frame, fov, q, start, goal, plan.g);
        match &plan.kind {
            PlanKind::Shape(shape) => shape_pieces(shape, plan.g, |p| builder.push(p)),
            PlanKind::Chatter(ch, c) => chatter_pieces(ch, c, plan.g, |p| builder.push(p)),
        }
        builder.finish()
    };
    if same_place {
        let plan = Plan {
            kind: PlanKind::Shape(Shape {
                cost: 0.0,
                t: g,
                x: g,
                tg: g,
            }),
            mirror: false,
            g,
        };
        return Ok(finish(segments_of(&plan), query, Optimality::Optimal));
    }
    let orientations = [
        (false, Constants::new(fov.max, -fov.min, q), g.psi),
        (true, Constants::new(-fov.min, fov.max, q), -g.psi),
    ];
    for (mirror, c, beta) in &orientations {
        let gk = Polar { r: g.r, psi: *beta };
        if *beta >= 0.0
            && let Some(shape) = words::w1_line_forward::candidate(c, gk)
        {
            // The straight line is the Euclidean shortest path: optimal for every Q.
            let plan = Plan {
                kind: PlanKind::Shape(shape),
                mirror: *mirror,
                g: gk,
            };
            return Ok(finish(segments_of(&plan), query, Optimality::Optimal));
        }
    }
    let mut best_all: Option<(f64, Plan)> = None;
    let mut best_ok: Option<(f64, Plan)> = None;
    for (mirror, c, beta) in &orientations {
        let base = beta.rem_euclid(TAU);
        for k in 0..MAX_WINDINGS {
            let psi = base + TAU * k as f64;
            if k > 1 && psi > c.sweep_max {
                break;
            }
            let gk = Polar { r: g.r, psi };
            words::for_each(c, gk, |shape| {
                let plan = Plan {
                    kind: PlanKind::Shape(shape),
                    mirror: *mirror,
                    g: gk,
                };
                keep(&mut best_all, shape.cost, plan);
                if shape.x.r >= r_min_n * (1.0 - words::SLACK) {
                    keep(&mut best_ok, shape.cost, plan);
                }
            });
        }
    }
    let infimum = 1.0 + q * g.r;
    let lower = best_all
        .as_ref()
        .map_or(infimum, |(cost, _)| cost.min(infimum));
    if let Some((cost, plan)) = &best_ok
        && *cost <= lower * (1.0 + 1e-12)
    {
        return Ok(finish(segments_of(plan), query, Optimality::Optimal));
    }
    for (mirror, c, beta) in &orientations {
        let gk = Polar {
            r: g.r,
            psi: beta.rem_euclid(TAU),
        };
        if let Some(ch) = words::w9_via_landmark::candidate(c, gk, r_min_n) {
            let plan = Plan {
                kind: PlanKind::Chatter(ch, *c),
                mirror: *mirror,
                g: gk,
            };
            keep(&mut best_ok, ch.cost, plan);
        }
    }
    let Some((cost, plan)) = best_ok else {
        return Err(SynthesisError::InvalidRange {
            field: "r_min",
            reason: format!(
                "no path keeps the distance to the landmark above r_min = {} m between these poses",
                r_min_n * frame.scale
            ),
        });
    };
    let optimality = Optimality::EpsilonOptimal {
        r_min: r_min_n * frame.scale,
        excess_bound: (cost - lower).max(0.0) * frame.scale,
    };
    Ok(finish(segments_of(&plan), query, optimality))
}

/// A chosen candidate with its orientation and normalised goal.
#[derive(Clone, Copy, Debug)]
struct Plan {
    kind: PlanKind,
    mirror: bool,
    g: Polar,
}

#[derive(Clone, Copy, Debug)]
enum PlanKind {
    Shape(Shape),
    Chatter(Chatter, Constants),
}

fn keep(best: &mut Option<(f64, Plan)>, cost: f64, plan: Plan) {
    if best.as_ref().is_none_or(|(c, _)| cost < *c) {
        *best = Some((cost, plan));
    }
}

fn finish(segments: Vec<Segment>, query: &Query, optimality: Optimality) -> Path {
    Path {
        segments,
        landmark: query.landmark,
        start: query.start,
        optimality,
    }
}

/// A validated query in the normalised frame.
struct Checked {
    frame: Frame,
    /// Normalised goal, ψ = β ∈ (−π, π].
    g: Polar,
    /// Normalised minimum range.
    r_min_n: f64,
    /// Start and goal positions coincide (only the heading may change).
    same_place: bool,
}

fn validate(query: &Query) -> Result<Checked, SynthesisError> {
    let numbers = [
        ("start.x", query.start.x),
        ("start.y", query.start.y),
        ("start.theta", query.start.theta),
        ("goal.x", query.goal.x),
        ("goal.y", query.goal.y),
        ("goal.theta", query.goal.theta),
        ("landmark.x", query.landmark[0]),
        ("landmark.y", query.landmark[1]),
        ("q", query.q),
        ("r_min", query.r_min.unwrap_or(1.0)),
        ("r_max", query.r_max.unwrap_or(1.0)),
    ];
    for (field, value) in numbers {
        if !value.is_finite() {
            return Err(SynthesisError::NotFinite { field, value });
        }
    }
    query.fov.validate()?;
    if query.q < 1.0 {
        return Err(SynthesisError::InvalidQ(query.q));
    }
    let l = query.landmark;
    let polar = |p: Pose| {
        let (dx, dy) = (p.x - l[0], p.y - l[1]);
        (dx.hypot(dy), dy.atan2(dx))
    };
    let (rs, psi_s) = polar(query.start);
    let (rg, psi_g) = polar(query.goal);
    for (field, r) in [("start", rs), ("goal", rg)] {
        if r == 0.0 {
            return Err(SynthesisError::AtLandmark { field });
        }
    }
    let r_min = query.r_min.unwrap_or(DEFAULT_R_MIN_FRACTION * rs.min(rg));
    let r_max = query.r_max.unwrap_or(f64::INFINITY);
    if r_min <= 0.0 {
        return Err(SynthesisError::InvalidRange {
            field: "r_min",
            reason: format!("the minimum range must be positive, got {r_min}"),
        });
    }
    if r_max <= r_min {
        return Err(SynthesisError::InvalidRange {
            field: "r_max",
            reason: format!("the maximum range {r_max} must exceed the minimum range {r_min}"),
        });
    }
    for (field, r) in [("start", rs), ("goal", rg)] {
        if r < r_min || r > r_max {
            return Err(SynthesisError::OutOfRange {
                field,
                distance: r,
                r_min,
                r_max,
            });
        }
    }
    let fov = query.fov;
    for (field, pose) in [("start.theta", query.start), ("goal.theta", query.goal)] {
        let phi = bearing(pose, l);
        let slack = 1e-12;
        if phi < fov.min - slack || phi > fov.max + slack {
            return Err(SynthesisError::HeadingOutsideFov {
                field,
                phi_deg: phi.to_degrees(),
                min_deg: fov.min.to_degrees(),
                max_deg: fov.max.to_degrees(),
            });
        }
    }
    let same_place =
        (query.goal.x - query.start.x).hypot(query.goal.y - query.start.y) <= 1e-12 * rs;
    let g = if same_place {
        Polar::START
    } else {
        Polar {
            r: rg / rs,
            psi: wrap(psi_g - psi_s),
        }
    };
    Ok(Checked {
        frame: Frame {
            landmark: l,
            scale: rs,
            psi0: psi_s,
            mirror: false,
        },
        g,
        r_min_n: r_min / rs,
        same_place,
    })
}
