//! Footprints (world frame) and the validation of a footprint list: finite values, alternating
//! feet, no overlapping soles, steps within the legs' reach.

use serde::{Deserialize, Serialize};

use super::error::PatternError;

/// Which foot a footprint belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Foot {
    /// The left foot (on the robot's +y side).
    Left,
    /// The right foot (on the robot's −y side).
    Right,
}

impl Foot {
    /// `"left"` or `"right"`.
    pub fn name(self) -> &'static str {
        match self {
            Foot::Left => "left",
            Foot::Right => "right",
        }
    }

    /// The other foot.
    pub fn other(self) -> Foot {
        match self {
            Foot::Left => Foot::Right,
            Foot::Right => Foot::Left,
        }
    }

    /// +1 for the left foot, −1 for the right foot: the sign of its lateral offset (along the
    /// stance foot's y axis) from the other foot.
    pub fn side(self) -> f64 {
        match self {
            Foot::Left => 1.0,
            Foot::Right => -1.0,
        }
    }
}

/// One footprint: the pose of a sole centre on the ground, world frame (z up, ground at z = 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Footstep {
    /// Which foot stands here.
    pub foot: Foot,
    /// Sole-centre x, world frame, metres.
    pub x: f64,
    /// Sole-centre y, world frame, metres.
    pub y: f64,
    /// Yaw of the sole (its x axis points forward), world frame, radians.
    pub theta: f64,
}

impl Footstep {
    /// A footprint of `foot` at (`x`, `y`) m with yaw `theta` rad, world frame.
    pub fn new(foot: Foot, x: f64, y: f64, theta: f64) -> Self {
        Self { foot, x, y, theta }
    }

    /// The sole's four corners (world frame, metres), counter-clockwise, for a sole of
    /// `sole.length` × `sole.width` centred on the footprint.
    pub fn corners(&self, sole: &SoleRectangle) -> [[f64; 2]; 4] {
        let (s, c) = self.theta.sin_cos();
        let (hl, hw) = (0.5 * sole.length, 0.5 * sole.width);
        [(hl, -hw), (hl, hw), (-hl, hw), (-hl, -hw)]
            .map(|(u, v)| [self.x + c * u - s * v, self.y + s * u + c * v])
    }

    /// This footprint's position and yaw expressed in the frame of `reference` (metres, radians;
    /// yaw wrapped to (−π, π]).
    pub fn relative_to(&self, reference: &Footstep) -> [f64; 3] {
        let (s, c) = reference.theta.sin_cos();
        let (dx, dy) = (self.x - reference.x, self.y - reference.y);
        [
            c * dx + s * dy,
            -s * dx + c * dy,
            wrap_angle(self.theta - reference.theta),
        ]
    }
}

/// The sole of either foot: a rectangle centred on the footprint, its length along the foot's x.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SoleRectangle {
    /// Length along the foot's x axis, metres.
    pub length: f64,
    /// Width along the foot's y axis, metres.
    pub width: f64,
}

impl Default for SoleRectangle {
    /// 0.24 m × 0.14 m, an HRP-2-scale sole.
    fn default() -> Self {
        Self {
            length: 0.24,
            width: 0.14,
        }
    }
}

/// How far a footprint may be from the previous (stance) footprint, measured in the stance
/// foot's frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReachLimits {
    /// Largest |forward offset| (along the stance foot's x), metres; applies to backward steps too.
    pub max_step_length: f64,
    /// Largest |lateral offset| (along the stance foot's y) between sole centres, metres.
    pub max_step_width: f64,
    /// Largest |yaw difference| between the two footprints, radians.
    pub max_turn: f64,
}

impl Default for ReachLimits {
    /// 0.30 m forward/backward, 0.35 m lateral, 0.5 rad of turn: conservative HRP-2-scale values.
    fn default() -> Self {
        Self {
            max_step_length: 0.30,
            max_step_width: 0.35,
            max_turn: 0.5,
        }
    }
}

/// Checks a footprint list: at least three footprints (the initial stance and one step), finite values,
/// alternating feet, each sole disjoint from the previous one and each footprint within reach
/// of the previous one. The first error found is returned, naming the footprint index.
pub fn validate_footsteps(
    steps: &[Footstep],
    sole: &SoleRectangle,
    reach: &ReachLimits,
) -> Result<(), PatternError> {
    if steps.len() < 3 {
        return Err(PatternError::TooFewFootprints { count: steps.len() });
    }
    for (index, step) in steps.iter().enumerate() {
        for (field, value) in [("x", step.x), ("y", step.y), ("theta", step.theta)] {
            if !value.is_finite() {
                return Err(PatternError::NonFinite {
                    index,
                    field,
                    value,
                });
            }
        }
    }
    for index in 1..steps.len() {
        let (stance, step) = (&steps[index - 1], &steps[index]);
        let previous = index - 1;
        if stance.foot == step.foot {
            return Err(PatternError::NotAlternating {
                index,
                previous,
                foot: step.foot.name(),
            });
        }
        if let Some(depth) = penetration_depth(&stance.corners(sole), &step.corners(sole)) {
            return Err(PatternError::Overlapping {
                index,
                previous,
                foot: step.foot.name(),
                depth,
            });
        }
        check_reach(index, stance, step, reach)?;
    }
    Ok(())
}

fn check_reach(
    index: usize,
    stance: &Footstep,
    step: &Footstep,
    reach: &ReachLimits,
) -> Result<(), PatternError> {
    let [dx, dy, dtheta] = step.relative_to(stance);
    let outward = step.foot.side() * dy;
    let checks = [
        ("step length", dx.abs(), reach.max_step_length),
        ("step width", dy.abs(), reach.max_step_width),
        ("crossing", (-outward).max(0.0), 0.0),
        ("turn", dtheta.abs(), reach.max_turn),
    ];
    match checks.iter().find(|(_, value, limit)| value > limit) {
        Some(&(quantity, value, limit)) => Err(PatternError::BeyondReach {
            index,
            previous: index - 1,
            quantity,
            value,
            limit,
        }),
        None => Ok(()),
    }
}

/// Separating-axis test for two convex quadrilaterals: `None` if they are disjoint (touching
/// counts as disjoint), otherwise the smallest overlap along the four edge normals, metres.
fn penetration_depth(a: &[[f64; 2]; 4], b: &[[f64; 2]; 4]) -> Option<f64> {
    let mut depth = f64::INFINITY;
    for polygon in [a, b] {
        for i in 0..4 {
            let (p, q) = (polygon[i], polygon[(i + 1) % 4]);
            let (nx, ny) = (q[1] - p[1], p[0] - q[0]);
            let norm = nx.hypot(ny);
            let project = |quad: &[[f64; 2]; 4]| {
                quad.iter()
                    .map(|c| (c[0] * nx + c[1] * ny) / norm)
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                        (lo.min(v), hi.max(v))
                    })
            };
            let ((alo, ahi), (blo, bhi)) = (project(a), project(b));
            let overlap = ahi.min(bhi) - alo.max(blo);
            if overlap <= 0.0 {
                return None;
            }
            depth = depth.min(overlap);
        }
    }
    Some(depth)
}

/// Wraps an angle to (−π, π], radians.
pub fn wrap_angle(angle: f64) -> f64 {
    let wrapped = angle.rem_euclid(std::f64::consts::TAU);
    if wrapped > std::f64::consts::PI {
        wrapped - std::f64::consts::TAU
    } else {
        wrapped
    }
}

#[derive(Deserialize)]
struct FootprintDocument {
    footprints: Vec<Footstep>,
}

/// Reads the `footprints` array of a JSON document, `{"footprints": [{"foot": "left"|"right",
/// "x": …, "y": …, "theta": …}, …]}` (world frame, metres, radians); other top-level fields (as
/// in a Plan) are ignored. The list is not validated here: see [`validate_footsteps`].
pub fn footsteps_from_json(text: &str) -> Result<Vec<Footstep>, PatternError> {
    serde_json::from_str::<FootprintDocument>(text)
        .map(|doc| doc.footprints)
        .map_err(|e| PatternError::Json(e.to_string()))
}
