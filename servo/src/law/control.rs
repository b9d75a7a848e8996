//! [`Law`]: one step of `v = −λ L̂⁺ e`, with the continuity term at a task switch.

use super::interaction::form;
use super::options::{Gain, GainArgument, Inversion, LawOptions};
use super::pinv::pinv_apply;
use crate::ServoError;
use crate::feature::ImagePoint;
use nalgebra::{DMatrix, DMatrixView, Vector6};

/// The image-based control law on point features, eye-in-hand (the velocity is the camera's):
///
/// ```text
/// e = s − s*,   w = L̂⁺ e  (or L̂ᵀ e),   v = −λ w
/// ```
///
/// and, after a task switch at time 0 (ViSP's `computeControlLaw(t)`),
/// `v = −λ w + λ e^{−μt} w(0)`, so that the velocity at the switch is continuous (0 from this
/// task; the caller adds the previous one). λ is evaluated at this step's `w` or `e`
/// ([`GainArgument`]). Sized for up to `max_points` points at construction; a step allocates
/// nothing.
#[derive(Clone, Debug)]
pub struct Law {
    options: LawOptions,
    /// L̂ (2n×6 over the first 2n rows, column-major buffer of 2·max_points rows).
    interaction: DMatrix<f64>,
    error: Vec<f64>,
    /// Work copies for the QR factorisation.
    work_l: Vec<f64>,
    work_e: Vec<f64>,
    rows: usize,
    /// `w(0)` stored at the last switch.
    initial: Option<Vector6<f64>>,
    last_gain: f64,
}

impl Law {
    /// A law with `options` for sets of up to `max_points` points (≥ 1).
    pub fn new(options: LawOptions, max_points: usize) -> Result<Self, ServoError> {
        options.check()?;
        if max_points == 0 {
            return Err(ServoError::Count {
                what: "features",
                reason: "a law needs room for at least one point".into(),
            });
        }
        let m = 2 * max_points;
        Ok(Law {
            options,
            interaction: DMatrix::zeros(m, 6),
            error: vec![0.0; m],
            work_l: vec![0.0; 6 * m],
            work_e: vec![0.0; m],
            rows: 0,
            initial: None,
            last_gain: 0.0,
        })
    }

    /// The options.
    pub fn options(&self) -> &LawOptions {
        &self.options
    }

    /// The interaction matrix `L̂` of the last step (2n×6).
    pub fn interaction(&self) -> DMatrixView<'_, f64> {
        self.interaction.rows(0, self.rows)
    }

    /// The error `e = s − s*` of the last step, `(x, y)` per point.
    pub fn error(&self) -> &[f64] {
        &self.error[..self.rows]
    }

    /// The gain λ used at the last step (1/s).
    pub fn gain(&self) -> f64 {
        self.last_gain
    }

    /// The camera velocity `(vx, vy, vz, ωx, ωy, ωz)` (m/s, rad/s, optical frame) that drives
    /// `current` to `desired` (the same number of points, in the same order).
    pub fn velocity(
        &mut self,
        current: &[ImagePoint],
        desired: &[ImagePoint],
    ) -> Result<[f64; 6], ServoError> {
        let w = self.direction(current, desired)?;
        Ok((-self.last_gain * w).into())
    }

    /// The velocity `t` seconds after a task switch, with the continuity term: at `t == 0`
    /// (or the first call after [`reset_switch`](Law::reset_switch)) `w(0)` is stored, and
    /// the result is `−λ w + λ e^{−μt} w(0)`. `mu` (1/s) sets how fast the term fades.
    pub fn velocity_after_switch(
        &mut self,
        current: &[ImagePoint],
        desired: &[ImagePoint],
        t: f64,
        mu: f64,
    ) -> Result<[f64; 6], ServoError> {
        if !(t.is_finite() && t >= 0.0) {
            return Err(ServoError::Option {
                option: "t",
                reason: format!("time since the switch {t} s is not finite and ≥ 0"),
            });
        }
        if !(mu.is_finite() && mu >= 0.0) {
            return Err(ServoError::Option {
                option: "mu",
                reason: format!("{mu} is not a finite number ≥ 0"),
            });
        }
        let w = self.direction(current, desired)?;
        if t.abs() < f64::EPSILON || self.initial.is_none() {
            self.initial = Some(w);
        }
        let w0 = self.initial.unwrap_or(w);
        let l = self.last_gain;
        Ok((-l * w + l * (-mu * t).exp() * w0).into())
    }

    /// Forgets the stored `w(0)`: the next [`velocity_after_switch`](Law::velocity_after_switch)
    /// stores a new one whatever its `t`.
    pub fn reset_switch(&mut self) {
        self.initial = None;
    }

    /// Checks the inputs, forms e and L̂, returns `w = L̂⁺e` (or `L̂ᵀe`) and sets the gain.
    fn direction(
        &mut self,
        current: &[ImagePoint],
        desired: &[ImagePoint],
    ) -> Result<Vector6<f64>, ServoError> {
        let m = form(
            self.options.interaction,
            self.options.depth,
            current,
            desired,
            &mut self.interaction,
            &mut self.error,
        )?;
        self.rows = m;
        let w = match self.options.inversion {
            Inversion::Transpose => {
                let l = self.interaction.rows(0, m);
                l.tr_mul(&nalgebra::DVectorView::from_slice(&self.error[..m], m))
                    .fixed_rows::<6>(0)
                    .into_owned()
            }
            Inversion::PseudoInverse => {
                let (wl, we) = (&mut self.work_l[..6 * m], &mut self.work_e[..m]);
                let rows = self.interaction.nrows();
                for (target, column) in wl
                    .chunks_exact_mut(m)
                    .zip(self.interaction.as_slice().chunks_exact(rows))
                {
                    target.copy_from_slice(&column[..m]);
                }
                we.copy_from_slice(&self.error[..m]);
                pinv_apply(wl, we)
            }
        };
        self.last_gain = match self.options.gain {
            Gain::Constant(l) => l,
            g @ Gain::Adaptive { of, .. } => g.at(match of {
                GainArgument::VelocityInfNorm => w.amax(),
                GainArgument::ErrorNorm => {
                    self.error[..m].iter().map(|x| x * x).sum::<f64>().sqrt()
                }
            }),
        };
        Ok(w)
    }
}
