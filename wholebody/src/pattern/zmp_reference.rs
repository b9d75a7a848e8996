//! The reference ZMP: constant at the sole centre of the stance foot in single support, moved
//! from one foot to the next in double support, sampled at the controller's period.

use serde::{Deserialize, Serialize};

use super::footstep::Footstep;
use super::smoothstep::smoothstep;
use super::timing::{Phase, PhaseKind};

/// How the reference ZMP moves between feet during double support.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ZmpTransfer {
    /// At constant speed (Kajita et al. 2003).
    Linear,
    /// Along the quintic smooth-step (zero ZMP velocity and acceleration at both ends).
    #[default]
    Smooth,
}

impl ZmpTransfer {
    fn shape(self, tau: f64) -> f64 {
        match self {
            ZmpTransfer::Linear => tau.clamp(0.0, 1.0),
            ZmpTransfer::Smooth => smoothstep(tau)[0],
        }
    }
}

fn centre(step: &Footstep) -> [f64; 2] {
    [step.x, step.y]
}

fn midpoint(a: &Footstep, b: &Footstep) -> [f64; 2] {
    [0.5 * (a.x + b.x), 0.5 * (a.y + b.y)]
}

/// Writes the reference ZMP (world frame, metres) of every sample of `phases` into `x` and `y`
/// (cleared first), then appends `tail` copies of the last value (the preview window beyond the
/// end of the walk sees the robot standing still). In the initial (final) double support the
/// ZMP moves during the last (first) `end_transfer` samples of the phase (the whole phase if it
/// is shorter); in the other double supports during the whole phase.
pub fn zmp_reference(
    steps: &[Footstep],
    phases: &[Phase],
    transfer: ZmpTransfer,
    end_transfer: usize,
    tail: usize,
    x: &mut Vec<f64>,
    y: &mut Vec<f64>,
) {
    x.clear();
    y.clear();
    let n = steps.len();
    for phase in phases {
        let ramp = end_transfer.min(phase.len);
        // The ZMP moves from `from` to `to` during samples `begin .. begin + duration`.
        let (from, to, begin, duration) = match phase.kind {
            PhaseKind::InitialDouble => (
                midpoint(&steps[0], &steps[1]),
                centre(&steps[1]),
                phase.len - ramp,
                ramp,
            ),
            PhaseKind::Single { step } => {
                let c = centre(&steps[step - 1]);
                (c, c, 0, phase.len)
            }
            PhaseKind::Double { step } => {
                (centre(&steps[step - 1]), centre(&steps[step]), 0, phase.len)
            }
            PhaseKind::FinalDouble => (
                centre(&steps[n - 2]),
                midpoint(&steps[n - 2], &steps[n - 1]),
                0,
                ramp,
            ),
        };
        for j in 0..phase.len {
            let tau = (j as f64 - begin as f64) / duration as f64;
            let s = transfer.shape(tau);
            x.push(from[0] + s * (to[0] - from[0]));
            y.push(from[1] + s * (to[1] - from[1]));
        }
    }
    let (last_x, last_y) = (x[x.len() - 1], y[y.len() - 1]);
    x.extend(std::iter::repeat_n(last_x, tail));
    y.extend(std::iter::repeat_n(last_y, tail));
}
