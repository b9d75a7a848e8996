//! The pattern generator: footprints → timing → reference ZMP → preview control of the
//! cart-table model (CoM) → swing-foot trajectories, sampled at the controller's period.

use serde::{Deserialize, Serialize, Serializer};

use super::error::PatternError;
use super::footstep::{Foot, Footstep, ReachLimits, SoleRectangle, validate_footsteps};
use nalgebra::Vector3;

use super::preview::{AxisTrajectory, PreviewController, PreviewParams, TrackState};
use super::support_polygon::{signed_distance, support_polygon};
use super::swing::{FootState, Swing};
use super::timing::{Phase, PhaseKind, Timing};
use super::zmp_reference::{ZmpTransfer, zmp_reference};

/// Every parameter of the pattern generator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PatternParams {
    /// Cart-table model and preview controller.
    pub preview: PreviewParams,
    /// Step timing.
    pub timing: Timing,
    /// The sole rectangle of either foot.
    pub sole: SoleRectangle,
    /// Reach limits used to validate footprints.
    pub reach: ReachLimits,
    /// Swing-foot apex height, metres.
    pub step_height: f64,
    /// Shape of the ZMP transfer in double support.
    pub zmp_transfer: ZmpTransfer,
}

impl Default for PatternParams {
    /// The defaults of each part and a 5 cm step height.
    fn default() -> Self {
        Self {
            preview: PreviewParams::default(),
            timing: Timing::default(),
            sole: SoleRectangle::default(),
            reach: ReachLimits::default(),
            step_height: 0.05,
            zmp_transfer: ZmpTransfer::default(),
        }
    }
}

/// Which feet carry the robot at a sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Support {
    /// Both feet on the ground (code 0).
    Double,
    /// Standing on the left foot (code 1).
    Left,
    /// Standing on the right foot (code 2).
    Right,
}

impl Support {
    /// 0 for double support, 1 for the left foot, 2 for the right foot.
    pub fn code(self) -> u8 {
        match self {
            Support::Double => 0,
            Support::Left => 1,
            Support::Right => 2,
        }
    }
}

impl Serialize for Support {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_u8(self.code())
    }
}

/// A generated walking pattern, one entry per sample k at time t = k T (world frame, SI units).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Pattern {
    /// Sampling period T, seconds.
    pub sample_period: f64,
    /// Sample times, seconds.
    pub t: Vec<f64>,
    /// CoM position (x, y, z), metres; z is the constant cart-table height.
    pub com: Vec<[f64; 3]>,
    /// CoM velocity, m/s.
    pub com_velocity: Vec<[f64; 3]>,
    /// CoM acceleration, m/s².
    pub com_acceleration: Vec<[f64; 3]>,
    /// CoM jerk (x, y) applied from this sample to the next, m/s³.
    pub com_jerk: Vec<[f64; 2]>,
    /// ZMP of the cart-table model, metres.
    pub zmp: Vec<[f64; 2]>,
    /// Reference ZMP, metres.
    pub zmp_reference: Vec<[f64; 2]>,
    /// Support phase of each sample.
    pub support: Vec<Support>,
    /// Left sole centre.
    pub left_foot: Vec<FootState>,
    /// Right sole centre.
    pub right_foot: Vec<FootState>,
    /// The phases of the walk (sample ranges).
    pub phases: Vec<Phase>,
    /// The footprints walked.
    pub footsteps: Vec<Footstep>,
}

impl Pattern {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True if the pattern has no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The footprints on the ground at sample `k` (one in single support, two in double).
    pub fn feet_on_ground(&self, k: usize) -> Vec<Footstep> {
        let at = |foot: Foot, state: &FootState| {
            Footstep::new(foot, state.position[0], state.position[1], state.yaw)
        };
        let left = at(Foot::Left, &self.left_foot[k]);
        let right = at(Foot::Right, &self.right_foot[k]);
        match self.support[k] {
            Support::Double => vec![left, right],
            Support::Left => vec![left],
            Support::Right => vec![right],
        }
    }

    /// Signed distance (metres, positive inside) from the cart-table ZMP at sample `k` to the
    /// boundary of the support polygon for soles `sole`.
    pub fn support_margin(&self, k: usize, sole: &SoleRectangle) -> f64 {
        signed_distance(&support_polygon(&self.feet_on_ground(k), sole), self.zmp[k])
    }

    /// The last footprint in use at sample `k`: footprints 0 and 1 are stood on from the
    /// start, footprint s once the swing onto it has begun. Footprints after it can still be
    /// moved ([`PatternGenerator::regenerate`]).
    pub fn footprints_in_use(&self, k: usize) -> usize {
        self.phases
            .iter()
            .filter_map(|p| match p.kind {
                PhaseKind::Single { step } if p.start <= k => Some(step),
                _ => None,
            })
            .max()
            .unwrap_or(1)
            .max(1)
    }

    /// Largest distance between the cart-table ZMP and the reference ZMP, metres.
    pub fn max_tracking_error(&self) -> f64 {
        self.zmp
            .iter()
            .zip(&self.zmp_reference)
            .map(|(p, r)| (p[0] - r[0]).hypot(p[1] - r[1]))
            .fold(0.0, f64::max)
    }
}

/// The pattern generator: parameters and the precomputed preview controller.
#[derive(Debug, Clone, PartialEq)]
pub struct PatternGenerator {
    params: PatternParams,
    controller: PreviewController,
}

impl PatternGenerator {
    /// Checks `params` and precomputes the preview controller (one Riccati solve).
    pub fn new(params: PatternParams) -> Result<Self, PatternError> {
        params.timing.validate()?;
        for (name, value) in [
            ("sole.length", params.sole.length),
            ("sole.width", params.sole.width),
            ("reach.max_step_length", params.reach.max_step_length),
            ("reach.max_step_width", params.reach.max_step_width),
            ("reach.max_turn", params.reach.max_turn),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(PatternError::Parameter {
                    name,
                    value,
                    reason: "must be positive and finite",
                });
            }
        }
        if !(params.step_height.is_finite() && params.step_height >= 0.0) {
            return Err(PatternError::Parameter {
                name: "step_height",
                value: params.step_height,
                reason: "must be a non-negative number of metres",
            });
        }
        let controller = PreviewController::new(&params.preview)?;
        Ok(Self { params, controller })
    }

    /// The parameters.
    pub fn params(&self) -> &PatternParams {
        &self.params
    }

    /// The precomputed preview controller.
    pub fn controller(&self) -> &PreviewController {
        &self.controller
    }

    /// Validates `steps` (see [`validate_footsteps`]) and generates the walk: standing on
    /// footprints 0 and 1 with the CoM above their midpoint, one step per further footprint,
    /// standing on the last two at the end.
    pub fn generate(&self, steps: &[Footstep]) -> Result<Pattern, PatternError> {
        let params = &self.params;
        validate_footsteps(steps, &params.sole, &params.reach)?;
        let period = params.preview.sample_period;
        let phases = params.timing.schedule(steps.len(), period)?;
        let samples = phases.last().map_or(0, Phase::end);

        let (ref_x, ref_y) = self.reference(steps, &phases);
        let (mut axis_x, mut axis_y) = (AxisTrajectory::default(), AxisTrajectory::default());
        self.controller.track(&ref_x, samples, &mut axis_x);
        self.controller.track(&ref_y, samples, &mut axis_y);

        let z = params.preview.com_height;
        let (left_foot, right_foot, support) = self.feet(steps, &phases, samples);
        Ok(Pattern {
            sample_period: period,
            t: (0..samples).map(|k| k as f64 * period).collect(),
            com: (0..samples)
                .map(|k| [axis_x.state[k][0], axis_y.state[k][0], z])
                .collect(),
            com_velocity: (0..samples)
                .map(|k| [axis_x.state[k][1], axis_y.state[k][1], 0.0])
                .collect(),
            com_acceleration: (0..samples)
                .map(|k| [axis_x.state[k][2], axis_y.state[k][2], 0.0])
                .collect(),
            com_jerk: (0..samples)
                .map(|k| [axis_x.jerk[k], axis_y.jerk[k]])
                .collect(),
            zmp: (0..samples)
                .map(|k| [axis_x.zmp[k], axis_y.zmp[k]])
                .collect(),
            zmp_reference: (0..samples).map(|k| [ref_x[k], ref_y[k]]).collect(),
            support,
            left_foot,
            right_foot,
            phases,
            footsteps: steps.to_vec(),
        })
    }

    /// The walk of `old` (generated by this generator) continued from sample `from` onto the
    /// footprints `steps`: the same number of footprints, those already stood on or being
    /// stepped onto at `from` unchanged, the others moved (a re-anchored plan). Samples
    /// 0..=from are `old`'s; from `from` on, the preview controller continues from `old`'s CoM
    /// state and summed ZMP error towards the new ZMP reference, so the CoM, its velocity,
    /// acceleration and jerk are continuous. Fails on invalid `steps` (as
    /// [`generate`](Self::generate)), on a different count, or on a changed footprint that
    /// is already in use at `from`.
    pub fn regenerate(
        &self,
        old: &Pattern,
        from: usize,
        steps: &[Footstep],
    ) -> Result<Pattern, PatternError> {
        let params = &self.params;
        let period = params.preview.sample_period;
        if steps.len() != old.footsteps.len() || from >= old.len() {
            return Err(PatternError::Regenerate {
                reason: format!(
                    "{} footprints for a walk of {}, from sample {from} of {}",
                    steps.len(),
                    old.footsteps.len(),
                    old.len()
                ),
            });
        }
        validate_footsteps(steps, &params.sole, &params.reach)?;
        let phases = params.timing.schedule(steps.len(), period)?;
        if phases != old.phases {
            return Err(PatternError::Regenerate {
                reason: "the walk was generated with another timing".into(),
            });
        }
        let used = old.footprints_in_use(from);
        if let Some(i) = (0..=used).find(|&i| steps[i] != old.footsteps[i]) {
            return Err(PatternError::Regenerate {
                reason: format!("footprint {i} is already in use at sample {from}"),
            });
        }
        let samples = old.len();
        let (started_x, started_y) = self.reference(&old.footsteps, &phases);
        let (ref_x, ref_y) = self.reference(steps, &phases);
        let mut axes = [AxisTrajectory::default(), AxisTrajectory::default()];
        for (axis, (started, new)) in [(&started_x, &ref_x), (&started_y, &ref_y)]
            .into_iter()
            .enumerate()
        {
            let error_sum = (0..from).map(|k| old.zmp[k][axis] - started[k]).sum();
            let at = TrackState {
                x: Vector3::new(
                    old.com[from][axis],
                    old.com_velocity[from][axis],
                    old.com_acceleration[from][axis],
                ),
                error_sum,
            };
            self.controller
                .track_from(started, new, from, at, samples, &mut axes[axis]);
        }
        let [axis_x, axis_y] = axes;
        let (left_foot, right_foot, support) = self.feet(steps, &phases, samples);
        let mut out = old.clone();
        for k in from..samples {
            let (sx, sy) = (axis_x.state[k - from], axis_y.state[k - from]);
            let z = old.com[k][2];
            out.com[k] = [sx[0], sy[0], z];
            out.com_velocity[k] = [sx[1], sy[1], 0.0];
            out.com_acceleration[k] = [sx[2], sy[2], 0.0];
            out.com_jerk[k] = [axis_x.jerk[k - from], axis_y.jerk[k - from]];
            out.zmp[k] = [axis_x.zmp[k - from], axis_y.zmp[k - from]];
            out.zmp_reference[k] = [ref_x[k], ref_y[k]];
            out.left_foot[k] = left_foot[k];
            out.right_foot[k] = right_foot[k];
            out.support[k] = support[k];
        }
        out.footsteps = steps.to_vec();
        Ok(out)
    }

    /// The reference ZMP (x, y) of `steps` walked with `phases`, with the preview's tail.
    fn reference(&self, steps: &[Footstep], phases: &[Phase]) -> (Vec<f64>, Vec<f64>) {
        let params = &self.params;
        let (mut x, mut y) = (Vec::new(), Vec::new());
        zmp_reference(
            steps,
            phases,
            params.zmp_transfer,
            params.timing.step_samples(params.preview.sample_period),
            self.controller.horizon(),
            &mut x,
            &mut y,
        );
        (x, y)
    }

    /// Foot states and support of every sample.
    fn feet(
        &self,
        steps: &[Footstep],
        phases: &[Phase],
        samples: usize,
    ) -> (Vec<FootState>, Vec<FootState>, Vec<Support>) {
        let period = self.params.preview.sample_period;
        let mut left = Vec::with_capacity(samples);
        let mut right = Vec::with_capacity(samples);
        let mut support = Vec::with_capacity(samples);
        let mut latest = [0, 1];
        if steps[0].foot == Foot::Right {
            latest.swap(0, 1);
        }
        let slot = |foot: Foot| usize::from(foot == Foot::Right);
        for phase in phases {
            let swing = match phase.kind {
                PhaseKind::Single { step } => {
                    let foot = steps[step].foot;
                    let swing = Swing {
                        from: steps[latest[slot(foot)]],
                        to: steps[step],
                        duration: phase.len as f64 * period,
                        height: self.params.step_height,
                    };
                    latest[slot(foot)] = step;
                    Some((foot, swing))
                }
                _ => None,
            };
            let kind = match swing {
                Some((Foot::Left, _)) => Support::Right,
                Some((Foot::Right, _)) => Support::Left,
                None => Support::Double,
            };
            let standing = latest.map(|i| FootState::standing(&steps[i]));
            for j in 0..phase.len {
                let mut states = standing;
                if let Some((foot, swing)) = &swing {
                    states[slot(*foot)] = swing.at(j as f64 * period);
                }
                left.push(states[0]);
                right.push(states[1]);
                support.push(kind);
            }
        }
        (left, right, support)
    }
}
