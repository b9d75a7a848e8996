//! Kajita's ZMP preview controller on the cart-table model, in the integral (augmented) form of
//! Katayama et al.: the augmented state (Σ-error increment, Δx) is regulated with weights Q on
//! the ZMP error and R on the jerk increment; the DARE is solved once and the gains Gi, Gx and
//! the preview gains Gd(1..N) are precomputed.
//!
//! The control law for one axis, with x = (c, ċ, c̈) and e = Cx − p_ref, starting at rest:
//! u(k) = −Gi Σᵢ₌₀ᵏ e(i) − Gx (x(k) − x(0)) − Σⱼ₌₁ᴺ Gd(j) (p_ref(k + j) − p_ref(j − 1)),
//! the sum over time of the optimal increment Δu(k) = −Gi e(k) − Gx Δx(k) − Σⱼ Gd(j) Δp_ref(k + j).

use nalgebra::{Matrix4, RowVector3, Vector3, Vector4};
use serde::{Deserialize, Serialize};

use super::cart_table::CartTable;
use super::error::PatternError;
use super::riccati::{DareSolution, solve_dare, spectral_radius};

/// Parameters of the cart-table preview controller.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PreviewParams {
    /// Sampling period T, seconds.
    pub sample_period: f64,
    /// Constant CoM height z_c above the ground, metres.
    pub com_height: f64,
    /// Gravity g, m/s².
    pub gravity: f64,
    /// Preview horizon, seconds (N = round(preview_time / T) samples).
    pub preview_time: f64,
    /// Weight Q on the squared ZMP error (1/m²).
    pub q: f64,
    /// Weight R on the squared jerk increment (s⁶/m²).
    pub r: f64,
}

impl Default for PreviewParams {
    /// T = 5 ms, z_c = 0.80 m (HRP-2's CoM stands about 0.8 m high when walking with bent
    /// knees), g = 9.81 m/s², 1.6 s of preview (N = 320), Q = 1, R = 1e-6 as in jrl-walkgen.
    fn default() -> Self {
        Self {
            sample_period: 0.005,
            com_height: 0.80,
            gravity: 9.81,
            preview_time: 1.6,
            q: 1.0,
            r: 1e-6,
        }
    }
}

impl PreviewParams {
    fn validate(&self) -> Result<(), PatternError> {
        let fields = [
            ("sample_period", self.sample_period),
            ("com_height", self.com_height),
            ("gravity", self.gravity),
            ("preview_time", self.preview_time),
            ("q", self.q),
            ("r", self.r),
        ];
        for (name, value) in fields {
            if !(value.is_finite() && value > 0.0) {
                return Err(PatternError::Parameter {
                    name,
                    value,
                    reason: "must be positive and finite",
                });
            }
        }
        if self.preview_time < self.sample_period {
            return Err(PatternError::Parameter {
                name: "preview_time",
                value: self.preview_time,
                reason: "must be at least one sample period",
            });
        }
        Ok(())
    }
}

/// The precomputed preview controller (one axis; the same gains serve x and y).
#[derive(Debug, Clone, PartialEq)]
pub struct PreviewController {
    params: PreviewParams,
    model: CartTable,
    augmented_a: Matrix4<f64>,
    augmented_b: Vector4<f64>,
    riccati: DareSolution,
    gain_integral: f64,
    gain_state: RowVector3<f64>,
    gain_preview: Vec<f64>,
    closed_loop: Matrix4<f64>,
    spectral_radius: f64,
}

/// One axis of a tracked trajectory, one entry per sample.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AxisTrajectory {
    /// CoM (position m, velocity m/s, acceleration m/s²).
    pub state: Vec<[f64; 3]>,
    /// Cart-table ZMP, metres.
    pub zmp: Vec<f64>,
    /// Jerk applied from this sample to the next, m/s³.
    pub jerk: Vec<f64>,
}

impl PreviewController {
    /// Builds the augmented model, solves its DARE, checks that the closed loop is stable and
    /// precomputes Gi, Gx and Gd(1..N).
    pub fn new(params: &PreviewParams) -> Result<Self, PatternError> {
        params.validate()?;
        let model = CartTable::new(params.sample_period, params.com_height, params.gravity);
        let ca = model.c * model.a;
        let cb = (model.c * model.b)[0];
        let mut a = Matrix4::<f64>::zeros();
        a[(0, 0)] = 1.0;
        a.fixed_view_mut::<1, 3>(0, 1).copy_from(&ca);
        a.fixed_view_mut::<3, 3>(1, 1).copy_from(&model.a);
        let b = Vector4::new(cb, model.b[0], model.b[1], model.b[2]);
        let q = Matrix4::from_diagonal(&Vector4::new(params.q, 0.0, 0.0, 0.0));
        let riccati = solve_dare(&a, &b, &q, params.r)?;
        let p = riccati.p;
        let s = params.r + (b.transpose() * p * b)[0];
        let k = b.transpose() * p * a / s;
        let closed_loop = a - b * k;
        let spectral_radius = spectral_radius(&closed_loop);
        if spectral_radius >= 1.0 {
            return Err(PatternError::Riccati {
                reason: "closed loop is not stable",
                iterations: riccati.iterations,
                residual: riccati.residual,
            });
        }
        let horizon = (params.preview_time / params.sample_period).round() as usize;
        let mut gain_preview = Vec::with_capacity(horizon);
        gain_preview.push(-k[0]);
        let mut x = -closed_loop.transpose() * p.column(0);
        for _ in 1..horizon {
            gain_preview.push((b.transpose() * x)[0] / s);
            x = closed_loop.transpose() * x;
        }
        Ok(Self {
            params: *params,
            model,
            augmented_a: a,
            augmented_b: b,
            riccati,
            gain_integral: k[0],
            gain_state: RowVector3::new(k[1], k[2], k[3]),
            gain_preview,
            closed_loop,
            spectral_radius,
        })
    }

    /// The parameters this controller was built with.
    pub fn params(&self) -> &PreviewParams {
        &self.params
    }

    /// The cart-table model (one axis).
    pub fn model(&self) -> &CartTable {
        &self.model
    }

    /// The augmented system (Ã, B̃) whose state is (e, Δc, Δċ, Δc̈).
    pub fn augmented(&self) -> (&Matrix4<f64>, &Vector4<f64>) {
        (&self.augmented_a, &self.augmented_b)
    }

    /// The DARE solution of the augmented system.
    pub fn riccati(&self) -> &DareSolution {
        &self.riccati
    }

    /// The integral gain Gi, s⁻³ (m/s³ of jerk per metre of summed ZMP error).
    pub fn gain_integral(&self) -> f64 {
        self.gain_integral
    }

    /// The state gain Gx on (c, ċ, c̈).
    pub fn gain_state(&self) -> &RowVector3<f64> {
        &self.gain_state
    }

    /// The preview gains Gd(1..N): `gain_preview()[j − 1]` weighs p_ref(k + j).
    pub fn gain_preview(&self) -> &[f64] {
        &self.gain_preview
    }

    /// The augmented closed-loop matrix Ã − B̃ [Gi Gx].
    pub fn closed_loop(&self) -> &Matrix4<f64> {
        &self.closed_loop
    }

    /// The largest eigenvalue modulus of the closed loop (< 1).
    pub fn spectral_radius(&self) -> f64 {
        self.spectral_radius
    }

    /// Number of preview samples N.
    pub fn horizon(&self) -> usize {
        self.gain_preview.len()
    }

    /// Tracks `reference` (ZMP, metres, one value per sample, at least `samples + N` values: the
    /// preview at the last sample looks N samples ahead) for `samples` samples, starting at rest
    /// with the CoM above `reference[0]`. Results are written into `out` (cleared first).
    pub fn track(&self, reference: &[f64], samples: usize, out: &mut AxisTrajectory) {
        let rest = TrackState {
            x: Vector3::new(reference[0], 0.0, 0.0),
            error_sum: 0.0,
        };
        self.track_from(reference, reference, 0, rest, samples, out);
    }

    /// The constant that summing the incremental law Δu(k) = −Gi e(k) − Gx Δx(k) −
    /// Σⱼ Gd(j) Δp_ref(k + j) from rest (x(−1) = x(0), u(−1) = 0) leaves, for a walk that
    /// started on `reference`.
    fn offset(&self, reference: &[f64]) -> f64 {
        let n = self.horizon();
        self.gain_state[0] * reference[0] + dot(&self.gain_preview, &reference[..n])
    }

    /// Continues a walk tracked by [`track`](Self::track) on `started` (its reference from
    /// sample 0) at sample `from`, in state `at` (the CoM state at `from` and the summed ZMP
    /// error of samples 0..from), on a `reference` whose future may differ from `started`'s.
    /// The incremental law is the same (its constant comes from `started`), so the jerk at
    /// `from` continues the one before. Writes samples `from..samples` into `out` (cleared
    /// first).
    pub fn track_from(
        &self,
        started: &[f64],
        reference: &[f64],
        from: usize,
        at: TrackState,
        samples: usize,
        out: &mut AxisTrajectory,
    ) {
        let TrackState { x, error_sum } = at;
        let n = self.horizon();
        assert!(
            reference.len() >= samples + n && started.len() >= n && from <= samples,
            "reference holds {} samples, {} needed",
            reference.len(),
            samples + n
        );
        out.state.clear();
        out.zmp.clear();
        out.jerk.clear();
        let state = Resume {
            x,
            error_sum,
            offset: self.offset(started),
        };
        self.run(reference, from, samples, state, out);
    }

    fn run(
        &self,
        reference: &[f64],
        from: usize,
        samples: usize,
        state: Resume,
        out: &mut AxisTrajectory,
    ) {
        let n = self.horizon();
        let gx = &self.gain_state;
        let Resume {
            mut x,
            mut error_sum,
            offset,
        } = state;
        for k in from..samples {
            let zmp = self.model.zmp(&x);
            error_sum += zmp - reference[k];
            let preview = dot(&self.gain_preview, &reference[k + 1..k + 1 + n]);
            let jerk = -self.gain_integral * error_sum - (gx * x)[0] - preview + offset;
            out.state.push([x[0], x[1], x[2]]);
            out.zmp.push(zmp);
            out.jerk.push(jerk);
            x = self.model.step(&x, jerk);
        }
    }
}

/// One axis of a tracked walk at a sample: what [`PreviewController::track_from`] continues
/// from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackState {
    /// CoM (position m, velocity m/s, acceleration m/s²) at the sample.
    pub x: Vector3<f64>,
    /// Σ (ZMP − reference) over the samples before it, metres.
    pub error_sum: f64,
}

/// Where [`PreviewController::run`] starts: CoM state, summed ZMP error, the law's constant.
struct Resume {
    x: Vector3<f64>,
    error_sum: f64,
    offset: f64,
}

/// Dot product of two equally long slices, with independent partial sums so that it vectorises.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    const LANES: usize = 8;
    let mut partial = [0.0; LANES];
    let (ca, cb) = (a.chunks_exact(LANES), b.chunks_exact(LANES));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (xa, xb) in ca.zip(cb) {
        for lane in 0..LANES {
            partial[lane] += xa[lane] * xb[lane];
        }
    }
    partial.iter().sum::<f64>() + tail
}
