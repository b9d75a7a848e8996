//! Step timing: the walk as a sequence of support phases (initial double support, then single
//! and double support for each step, final double support), quantised to the sampling period.

use serde::{Deserialize, Serialize};

use super::error::PatternError;

/// Durations of the walk's phases, seconds. Every duration is rounded to a whole number of
/// samples of the preview controller's period.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    /// Time from one lift-off to the next (single + double support), seconds.
    pub step_period: f64,
    /// Fraction of `step_period` spent in double support, in (0, 1).
    pub double_support_ratio: f64,
    /// Standing phase before the first step, seconds: the ZMP starts between the feet and moves
    /// onto the first stance foot during the last `step_period` of the phase. For a smooth start
    /// from rest the ZMP should stay still for at least the preview time first (the controller
    /// reacts as soon as the transfer enters its preview window).
    pub initial_double_support: f64,
    /// Standing phase after the last step, seconds: the ZMP moves back between the feet during
    /// the first `step_period` of the phase.
    pub final_double_support: f64,
}

impl Default for Timing {
    /// 0.8 s steps with 20 % double support (0.64 s single, 0.16 s double), 2.4 s standing
    /// before (the 1.6 s preview, then one step period of ZMP transfer) and 1.6 s after.
    fn default() -> Self {
        Self {
            step_period: 0.8,
            double_support_ratio: 0.2,
            initial_double_support: 2.4,
            final_double_support: 1.6,
        }
    }
}

/// What happens during a phase; indices refer to the footprint list.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum PhaseKind {
    /// Standing on footprints 0 and 1 before the first step.
    InitialDouble,
    /// Single support on footprint `step − 1` while the other foot swings from footprint
    /// `step − 2` to footprint `step`.
    Single {
        /// Index of the footprint being stepped onto.
        step: usize,
    },
    /// Double support after footprint `step` has been reached; the ZMP moves from footprint
    /// `step − 1` to footprint `step`.
    Double {
        /// Index of the footprint just reached.
        step: usize,
    },
    /// Standing on the last two footprints.
    FinalDouble,
}

/// One phase of the walk: samples `start .. start + len` of the output.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Phase {
    /// What happens.
    #[serde(flatten)]
    pub kind: PhaseKind,
    /// First sample index.
    pub start: usize,
    /// Number of samples (≥ 1).
    pub len: usize,
}

impl Phase {
    /// One past the last sample index.
    pub fn end(&self) -> usize {
        self.start + self.len
    }
}

impl Timing {
    /// Number of samples of `step_period` at `sample_period` seconds (the end-phase ZMP transfer).
    pub fn step_samples(&self, sample_period: f64) -> usize {
        (self.step_period / sample_period).round() as usize
    }

    /// Checks the durations: finite, positive, and `double_support_ratio` in (0, 1).
    pub fn validate(&self) -> Result<(), PatternError> {
        let positive = [
            ("step_period", self.step_period),
            ("initial_double_support", self.initial_double_support),
            ("final_double_support", self.final_double_support),
        ];
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(PatternError::Parameter {
                    name,
                    value,
                    reason: "must be a positive number of seconds",
                });
            }
        }
        let ratio = self.double_support_ratio;
        if !(ratio > 0.0 && ratio < 1.0) {
            return Err(PatternError::Parameter {
                name: "double_support_ratio",
                value: ratio,
                reason: "must lie strictly between 0 and 1",
            });
        }
        Ok(())
    }

    /// The phases of a walk over `footprints` footprints (the first two are the initial stance,
    /// so there are `footprints − 2` steps), with durations rounded to multiples of
    /// `sample_period` seconds.
    pub fn schedule(
        &self,
        footprints: usize,
        sample_period: f64,
    ) -> Result<Vec<Phase>, PatternError> {
        self.validate()?;
        let samples = |name: &'static str, seconds: f64| {
            let n = (seconds / sample_period).round();
            if n >= 1.0 {
                Ok(n as usize)
            } else {
                Err(PatternError::Parameter {
                    name,
                    value: seconds,
                    reason: "is shorter than half a sample period",
                })
            }
        };
        let double = self.step_period * self.double_support_ratio;
        let n_single = samples("step_period", self.step_period - double)?;
        let n_double = samples("double_support_ratio", double)?;
        let n_initial = samples("initial_double_support", self.initial_double_support)?;
        let n_final = samples("final_double_support", self.final_double_support)?;

        let mut phases = Vec::with_capacity(2 * footprints);
        let mut start = 0;
        let mut push = |kind, len| {
            phases.push(Phase { kind, start, len });
            start += len;
        };
        push(PhaseKind::InitialDouble, n_initial);
        for step in 2..footprints {
            push(PhaseKind::Single { step }, n_single);
            if step + 1 < footprints {
                push(PhaseKind::Double { step }, n_double);
            }
        }
        push(PhaseKind::FinalDouble, n_final);
        Ok(phases)
    }
}
