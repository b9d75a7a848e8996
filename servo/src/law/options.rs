//! The options of the control law: which interaction matrix, which inverse, which gain.

use crate::ServoError;
use crate::feature::DepthChoice;

/// Which interaction matrix `L̂` the law inverts (ViSP's `vpServoIteractionMatrixType`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum InteractionChoice {
    /// `L(s)`, at the current features (with the depths of [`DepthChoice`]).
    #[default]
    Current,
    /// `L(s*)`, at the desired features and their depths.
    Desired,
    /// `(L(s) + L(s*)) / 2`.
    Mean,
}

/// How `L̂` is inverted (ViSP's `vpServoInversionType`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Inversion {
    /// The Moore–Penrose pseudo-inverse `L̂⁺`, singular values below `1e-6 σ_max` dropped
    /// (ViSP's threshold).
    #[default]
    PseudoInverse,
    /// The transpose `L̂ᵀ` (a gradient step, no inversion).
    Transpose,
}

/// The gain λ (1/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Gain {
    /// A constant λ.
    Constant(f64),
    /// `λ(x) = (λ0 − λ∞)·exp(−λ′0 x / (λ0 − λ∞)) + λ∞`: λ0 at x = 0, λ∞ for large x, slope
    /// −λ′0 at 0 (ViSP's `vpAdaptiveGain`; when λ0 = λ∞ it is that constant). `x` is chosen by
    /// `of`.
    Adaptive {
        /// λ0, the gain at x = 0.
        at_zero: f64,
        /// λ∞, the gain as x → ∞.
        at_infinity: f64,
        /// λ′0, minus the slope at x = 0.
        slope_at_zero: f64,
        /// The quantity the gain is a function of.
        of: GainArgument,
    },
}

/// What an adaptive gain is a function of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GainArgument {
    /// `‖L̂⁺e‖∞`, the largest entry of the velocity before the gain: what vpServo uses
    /// (`lambda(e1)` with `e1 = J⁺e`, `vpAdaptiveGain` taking the infinity norm).
    VelocityInfNorm,
    /// `‖e‖₂`, the Euclidean norm of the feature error.
    ErrorNorm,
}

impl Gain {
    /// The gain at `x`.
    pub fn at(&self, x: f64) -> f64 {
        match *self {
            Gain::Constant(l) => l,
            Gain::Adaptive {
                at_zero,
                at_infinity,
                slope_at_zero,
                ..
            } => {
                let a = at_zero - at_infinity;
                let b = if a.abs() <= f64::EPSILON {
                    0.0
                } else {
                    slope_at_zero / a
                };
                a * (-b * x).exp() + at_infinity
            }
        }
    }

    fn check(&self) -> Result<(), ServoError> {
        let bad = |option, v: f64| {
            Err(ServoError::Option {
                option,
                reason: format!("{v} is not a finite number > 0"),
            })
        };
        match *self {
            Gain::Constant(l) if !(l.is_finite() && l > 0.0) => bad("gain", l),
            Gain::Adaptive {
                at_zero,
                at_infinity,
                slope_at_zero,
                ..
            } => {
                if !(at_zero.is_finite() && at_zero > 0.0) {
                    bad("gain.at_zero", at_zero)
                } else if !(at_infinity.is_finite() && at_infinity > 0.0) {
                    bad("gain.at_infinity", at_infinity)
                } else if !(slope_at_zero.is_finite() && slope_at_zero >= 0.0) {
                    Err(ServoError::Option {
                        option: "gain.slope_at_zero",
                        reason: format!("{slope_at_zero} is not a finite number ≥ 0"),
                    })
                } else {
                    Ok(())
                }
            }
            _ => Ok(()),
        }
    }
}

/// Every option of the law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LawOptions {
    /// Which `L̂`.
    pub interaction: InteractionChoice,
    /// Pseudo-inverse or transpose.
    pub inversion: Inversion,
    /// λ.
    pub gain: Gain,
    /// The depths of the current features' interaction matrix.
    pub depth: DepthChoice,
}

impl Default for LawOptions {
    /// Current L̂, pseudo-inverse, λ = 0.5 /s, each point's own depth.
    fn default() -> Self {
        LawOptions {
            interaction: InteractionChoice::Current,
            inversion: Inversion::PseudoInverse,
            gain: Gain::Constant(0.5),
            depth: DepthChoice::Current,
        }
    }
}

impl LawOptions {
    /// Checks the gain and the constant depth.
    pub fn check(&self) -> Result<(), ServoError> {
        self.gain.check()?;
        if let DepthChoice::Constant(z) = self.depth
            && !(z.is_finite() && z > 0.0)
        {
            return Err(ServoError::Option {
                option: "depth",
                reason: format!("constant depth {z} m is not finite and > 0"),
            });
        }
        Ok(())
    }
}
