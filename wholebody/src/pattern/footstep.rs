//! Footprints (world frame) and the validation of a footprint list: finite values, alternating
//! feet, no overlapping soles, steps within the legs' reach.

use serde::{Deserialize, Serialize};

use super::error::PatternError;

/// Feet, footprints and the sole are vigil-geom's; `Footstep` and `SoleRectangle` are the
/// names this crate's API has always used for them.
pub use vigil_geom::{Foot, Footprint as Footstep, Sole as SoleRectangle, wrap_angle};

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
        if let Some(depth) = sole.overlap(stance, step) {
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

/// Reads the `footprints` array of a JSON document, `{"footprints": [{"foot": "left"|"right",
/// "x": …, "y": …, "theta": …}, …]}` (world frame, metres, radians); other top-level fields (as
/// in a Plan) are ignored. The list is not validated here: see [`validate_footsteps`].
pub fn footsteps_from_json(text: &str) -> Result<Vec<Footstep>, PatternError> {
    vigil_geom::footprints_from_json(text).map_err(|e| PatternError::Json(e.to_string()))
}
