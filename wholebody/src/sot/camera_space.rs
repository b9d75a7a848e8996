//! Levels that act through one camera, solved in the camera's 6-D velocity space.
//!
//! A gaze task's Jacobian is `J = L · F`, with `L` its interaction matrix (k×6) and `F = J_c(q)`
//! the optical-frame velocity Jacobian of its camera (6×n). Below a projector `P₀` (the levels
//! above), `B = P₀Fᵀ` (n×6) has the orthonormal basis `Q = BC⁻ᵀ` with `CCᵀ = BᵀB` (Cholesky
//! QR, done twice so that Q is orthonormal to working precision), and `FP₀ = CQᵀ`. If the
//! levels solved since then added only directions `Qu` (u: 6×r, orthonormal, Πu = u), the
//! current projector is `P = P₀ − QΠQᵀ` with `Π = Σuuᵀ`, and
//!
//! ```text
//! J̃ = L F P = L C (I − Π) Qᵀ = M Qᵀ,   M = L D,  D = C (I − Π)   (k×6)
//! ```
//!
//! The space is kept in coordinates of the part still free: an orthonormal basis N (6×d) of
//! the range of `I − Π` (d = 6 − the ranks taken so far), so that `D = C N Nᵀ` and
//! `J̃ = K (QN)ᵀ` with `K = L E`, `E = C N` (k×d). Since QN has orthonormal columns,
//! `J̃J̃ᵀ = KKᵀ`, the singular values of J̃ are those of K, and a level's basis and step are
//! `QN` times those of the d-column problem K: the centering task's 2 rows are factored over
//! 6 columns instead of n = 36, and `B`, the only product with the projector, is formed once
//! for all the levels on the camera. After a level of basis u (d×r, in these coordinates) N
//! and E are multiplied by an orthonormal basis of u's complement (from u's Householder QR);
//! any other level that adds to the projector ends the reuse (the space is rebuilt at the
//! projector's new rank).
//!
//! A level with at least d rows usually takes all that is left (the visual task's 8 rows
//! after the centering's 2, d = 4): when `KᵀK` (d×d) is certified non-singular with the
//! stack's rank test (`1/‖R⁻¹‖²_F > τ·tr KᵀK` for its Cholesky factor R, which proves every
//! singular value of J̃ above the threshold), the level's basis is QN itself and its damped
//! step `QN (KᵀK + k²I)⁻¹ Kᵀρ` (push-through identity): no pivoting, no basis to build or
//! re-orthonormalise, no dropped rows to check.
//!
//! The reduction is exact in exact arithmetic whenever C is invertible, i.e. when the levels
//! above leave every camera velocity reachable. It is used only when that is certified with
//! margin: `λ_min(BᵀB) ≥ 1/‖C⁻¹‖²_F > CAMERA_TOLERANCE · ‖F‖²_F` (σ_min(B) above ≈ 1e-4 of
//! F's size, so that the first Cholesky-QR pass loses at most ≈ 1e-8 of orthogonality and the
//! second restores it; measured against F, not B, because below a level that fixes the camera
//! B is rounding noise, which can be well conditioned relative to itself). Otherwise — a
//! camera the levels above lock in some direction, or a camera level below another level on
//! the same camera with a level between them — the level takes the general path, with the
//! same results up to rounding.

use super::dense;
use super::projector::Projector;
use crate::kinematics::camera_jacobian;
use crate::model::{Data, Model, ModelError};
use nalgebra::Matrix6xX;

/// The dimension of a camera's velocity screw `(v, ω)`.
pub(super) const DIM: usize = 6;

/// A camera space is used only when `λ_min(BᵀB) > CAMERA_TOLERANCE · ‖F‖²_F` (module
/// documentation).
const CAMERA_TOLERANCE: f64 = 1e-8;

/// One camera's velocity space below the projector at a given rank (sized once for n).
pub(super) struct CameraSpace {
    n: usize,
    /// The camera whose space is held, if any, and the projector rank it is valid at.
    camera: Option<usize>,
    rank: usize,
    /// Whether the certificate held (otherwise the levels on this camera take the general path).
    usable: bool,
    /// F = J_c(q) (6×n).
    jac: Matrix6xX<f64>,
    /// Fᵀ (n×6, column-major).
    jac_t: Vec<f64>,
    /// Q (n×6, column-major), and B = P₀Fᵀ and the first pass's Q before it.
    basis: Vec<f64>,
    work: Vec<f64>,
    /// E = C N (6×d, by columns; the columns from d on are zero).
    free: [[f64; DIM]; DIM],
    /// N (6×d, by columns; zero from d on): an orthonormal basis of the camera velocities
    /// still free, and d.
    frame: [[f64; DIM]; DIM],
    dim: usize,
    /// FFᵀ (6×6): `‖L_k F‖² = L_k FFᵀ L_kᵀ`, the scale of a row before projection, formed
    /// only when a level needs it ([`scale`](CameraSpace::scale)); and `‖F‖²_F`.
    norms: [f64; DIM * DIM],
    norms_ready: bool,
    frobenius2: f64,
    /// F q̇ at the current velocity.
    velocity: [f64; DIM],
    gram: [f64; DIM * DIM],
    gram2: [f64; DIM * DIM],
    scratch: [f64; DIM * DIM],
}

impl CameraSpace {
    pub(super) fn new(n: usize) -> CameraSpace {
        CameraSpace {
            n,
            camera: None,
            rank: 0,
            usable: false,
            jac: Matrix6xX::zeros(n),
            jac_t: vec![0.0; n * DIM],
            basis: vec![0.0; n * DIM],
            work: vec![0.0; n * DIM],
            free: [[0.0; DIM]; DIM],
            frame: [[0.0; DIM]; DIM],
            dim: 0,
            norms: [0.0; DIM * DIM],
            norms_ready: false,
            frobenius2: 0.0,
            velocity: [0.0; DIM],
            gram: [0.0; DIM * DIM],
            gram2: [0.0; DIM * DIM],
            scratch: [0.0; DIM * DIM],
        }
    }

    /// Forgets the space (new kinematics, or a pass that restarts with another projector).
    pub(super) fn invalidate(&mut self) {
        self.camera = None;
    }

    /// Makes the space of `camera` below `projector` current and returns whether it can be
    /// used; reuses it when it was built for that camera and the projector has grown only by
    /// the levels solved in it since.
    pub(super) fn prepare(
        &mut self,
        model: &Model,
        data: &Data,
        camera: usize,
        projector: &mut Projector,
    ) -> Result<bool, ModelError> {
        if self.camera == Some(camera) && self.rank == projector.rank() {
            return Ok(self.usable);
        }
        self.camera = Some(camera);
        self.rank = projector.rank();
        self.usable = false;
        let n = self.n;
        camera_jacobian(model, data, camera, &mut self.jac)?;
        if n <= DIM {
            return Ok(false);
        }
        dense::transpose(self.jac.as_slice(), DIM, n, &mut self.jac_t);
        self.norms_ready = false;
        self.frobenius2 = dense::dot(self.jac.as_slice(), self.jac.as_slice());
        projector.apply_columns(&self.jac_t, DIM, &mut self.work);
        let c = &mut self.gram;
        dense::gram(&self.work, DIM, n, n, 1.0, c);
        let trace: f64 = (0..DIM).map(|d| c[d + d * DIM]).sum();
        if trace.is_nan() || trace <= 0.0 || dense::cholesky(c, DIM).is_err() {
            return Ok(false);
        }
        // Relative to F itself, not to B: below a level that fixes the camera, B is rounding
        // noise, which can be well conditioned relative to its own size.
        let norm2 = dense::inverse_norm2(c, DIM, &mut self.scratch);
        if !(norm2.is_finite() && 1.0 / norm2 > CAMERA_TOLERANCE * self.frobenius2) {
            return Ok(false);
        }
        // Q = B C⁻ᵀ (C⁻ᵀ is in `scratch`), then once more Q ← Q R⁻ᵀ with QᵀQ = RRᵀ;
        // FP₀ = C Qᵀ = (C R) Q′ᵀ.
        upper_product(&self.work, n, &self.scratch, &mut self.basis);
        let r = &mut self.gram2;
        dense::gram(&self.basis, DIM, n, n, 1.0, r);
        if dense::cholesky(r, DIM).is_err() {
            return Ok(false);
        }
        let norm2 = dense::inverse_norm2(r, DIM, &mut self.scratch);
        if !norm2.is_finite() {
            return Ok(false);
        }
        upper_product(&self.basis, n, &self.scratch, &mut self.work);
        std::mem::swap(&mut self.basis, &mut self.work);
        let r = &self.gram2;
        // E = C R (both lower triangular; their strict upper triangles are not read), N = I.
        self.dim = DIM;
        for j in 0..DIM {
            for i in 0..DIM {
                self.frame[j][i] = if i == j { 1.0 } else { 0.0 };
                self.free[j][i] = if i < j {
                    0.0
                } else {
                    (j..=i).map(|k| c[i + k * DIM] * r[k + j * DIM]).sum()
                };
            }
        }
        self.usable = true;
        Ok(true)
    }

    /// d: the number of camera velocities the levels solved so far leave free (the length of
    /// the reduced rows).
    pub(super) fn dim(&self) -> usize {
        self.dim
    }

    /// The camera's Jacobian F (6×n) of the last [`prepare`](CameraSpace::prepare).
    pub(super) fn jacobian(&self) -> &Matrix6xX<f64> {
        &self.jac
    }

    /// For the active rows `active` of a level's interaction matrix `interaction` (m×6,
    /// column-major): their residuals `−λe − L_k F q̇` into `residual`, the reduced rows
    /// `K_kᵀ = Eᵀ L_kᵀ` as the columns of `projected_t` (d×a), and returns an upper bound of
    /// `max_k ‖L_k F‖²`: `max_k ‖L_k‖² ‖F‖²_F` (the exact value is [`scale`](CameraSpace::scale)).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn rows(
        &mut self,
        interaction: &[f64],
        active: &[usize],
        error: &[f64],
        qdot: &[f64],
        gain: f64,
        residual: &mut [f64],
        projected_t: &mut [f64],
    ) -> f64 {
        let (n, m, d) = (self.n, error.len(), self.dim);
        for (i, v) in self.velocity.iter_mut().enumerate() {
            *v = dense::dot(&self.jac_t[i * n..(i + 1) * n], qdot);
        }
        let mut scale = 0.0_f64;
        for (t, &k) in active.iter().enumerate() {
            let l: [f64; DIM] = std::array::from_fn(|c| interaction[k + c * m]);
            let jq: f64 = l.iter().zip(&self.velocity).map(|(a, b)| a * b).sum();
            residual[t] = -gain * error[k] - jq;
            scale = scale.max(l.iter().map(|x| x * x).sum());
            for (x, e) in projected_t[t * d..(t + 1) * d].iter_mut().zip(&self.free) {
                *x = dot6(&l, e);
            }
        }
        scale * self.frobenius2
    }

    /// `max_k ‖L_k F‖²` over the rows `active` of `interaction` (m×6, column-major).
    pub(super) fn scale(&mut self, interaction: &[f64], active: &[usize]) -> f64 {
        if !self.norms_ready {
            dense::gram(&self.jac_t, DIM, self.n, self.n, 1.0, &mut self.norms);
            dense::mirror(&mut self.norms, DIM);
            self.norms_ready = true;
        }
        let m = interaction.len() / DIM;
        active.iter().fold(0.0_f64, |worst, &k| {
            let l: [f64; DIM] = std::array::from_fn(|c| interaction[k + c * m]);
            let mut norm = 0.0;
            for j in 0..DIM {
                let s: f64 = (0..DIM).map(|i| l[i] * self.norms[i + j * DIM]).sum();
                norm += s * l[j];
            }
            worst.max(norm)
        })
    }

    /// Whether a level whose reduced rows are the a columns of `projected_t` (Kᵀ, d×a)
    /// takes all the d free velocities (module documentation); if so, writes its damped step
    /// `(KᵀK + k²I)⁻¹Kᵀρ` (length d) into `step`. `tau` is the stack's threshold on σ².
    pub(super) fn whole(
        &mut self,
        projected_t: &[f64],
        a: usize,
        residual: &[f64],
        tau: f64,
        k2: f64,
        step: &mut [f64],
    ) -> bool {
        let d = self.dim;
        if d == 0 || a < d {
            return false;
        }
        // KᵀK = Σ_k K_kᵀ K_k and Kᵀρ, from the columns K_kᵀ of `projected_t` (padded to 6).
        let mut full = [[0.0; DIM]; DIM];
        let mut rhs = [0.0; DIM];
        for (column, &rho) in projected_t[..d * a].chunks_exact(d).zip(residual) {
            let mut k = [0.0; DIM];
            k[..d].copy_from_slice(column);
            for (gj, &kj) in full.iter_mut().zip(&k) {
                for (g, &ki) in gj.iter_mut().zip(&k) {
                    *g += ki * kj;
                }
            }
            for (b, &ki) in rhs.iter_mut().zip(&k) {
                *b += ki * rho;
            }
        }
        let g = &mut self.gram[..d * d];
        for (j, gj) in g.chunks_exact_mut(d).zip(&full) {
            j.copy_from_slice(&gj[..d]);
        }
        step[..d].copy_from_slice(&rhs[..d]);
        let trace: f64 = (0..d).map(|i| g[i + i * d]).sum();
        let r = &mut self.scratch[..d * d];
        r.copy_from_slice(g);
        if dense::cholesky(r, d).is_err() {
            return false;
        }
        let mut inverse = [0.0; DIM * DIM];
        let norm2 = dense::inverse_norm2(r, d, &mut inverse[..d * d]);
        if !(norm2.is_finite() && 1.0 / norm2 > tau * trace) {
            return false;
        }
        for i in 0..d {
            g[i + i * d] += k2;
        }
        if dense::cholesky(g, d).is_err() {
            return false;
        }
        dense::solve_lower(g, d, &mut step[..d]);
        dense::solve_lower_transposed(g, d, &mut step[..d]);
        true
    }

    /// `out = QN X` (n×cols) for X (d×cols, column-major in `x`).
    pub(super) fn lift(&self, x: &[f64], cols: usize, out: &mut [f64]) {
        let (n, d) = (self.n, self.dim);
        if d == 0 {
            out[..n * cols].fill(0.0);
            return;
        }
        // Y = N X (6×cols), then out = Q Y.
        let mut y = [0.0; DIM * DIM];
        for (yc, xc) in y.chunks_exact_mut(DIM).zip(x.chunks_exact(d)).take(cols) {
            for (nk, &xk) in self.frame.iter().zip(xc) {
                for (t, &f) in yc.iter_mut().zip(nk) {
                    *t += f * xk;
                }
            }
        }
        dense::times_six_columns(&self.basis, n, &y, cols, out);
    }

    /// After a level solved in this space pushed `QN u` (u: the first `columns` columns of
    /// `u`, d×columns, orthonormal or zero) onto the projector, now of rank `rank`: N and E
    /// are multiplied by an orthonormal basis Y (d×(d − r)) of the complement of u's r
    /// non-zero columns, `Y = H₁⋯H_r [0; I]` with the Householder reflections `H_j` of their QR
    /// factorisation.
    pub(super) fn deflate(&mut self, u: &[f64], columns: usize, rank: usize) {
        self.rank = rank;
        let d = self.dim;
        // u's columns padded to 6 (zeros from d on, which the reflections keep), without the
        // zero columns the eigendecomposition's fallback leaves below its threshold.
        let mut a = [[0.0; DIM]; DIM];
        let mut r = 0;
        for uc in u[..d * columns].chunks_exact(d.max(1)) {
            if r < d && uc.iter().any(|x| *x != 0.0) {
                a[r][..d].copy_from_slice(uc);
                r += 1;
            }
        }
        let rest = d - r;
        if rest == 0 {
            self.dim = 0;
            return;
        }
        let mut reflectors = [[0.0; DIM]; DIM];
        for j in 0..r {
            let mut v = [0.0; DIM];
            v[j..].copy_from_slice(&a[j][j..]);
            let norm = dot6(&v, &v).sqrt();
            v[j] -= if v[j] > 0.0 { -norm } else { norm };
            let vv = dot6(&v, &v);
            if vv == 0.0 {
                continue;
            }
            let scale = 1.0 / vv.sqrt();
            for t in &mut v {
                *t *= scale;
            }
            for column in &mut a[j..r] {
                reflect(&v, column);
            }
            reflectors[j] = v;
        }
        // Y = H₁⋯H_r [0; I], applied from H_r down to H₁.
        let mut y = [[0.0; DIM]; DIM];
        for (c, yc) in y[..rest].iter_mut().enumerate() {
            yc[r + c] = 1.0;
            for v in reflectors[..r].iter().rev() {
                reflect(v, yc);
            }
        }
        for m in [&mut self.frame, &mut self.free] {
            let old = *m;
            for (mc, yc) in m.iter_mut().zip(&y) {
                *mc = [0.0; DIM];
                for (ok, &yk) in old.iter().zip(yc) {
                    for (t, &o) in mc.iter_mut().zip(ok) {
                        *t += o * yk;
                    }
                }
            }
        }
        self.dim = rest;
    }
}

/// `out = X U` for X (n×6, column-major in `x`) and the upper-triangular 6×6 `u` (zeros below
/// the diagonal, as [`dense::inverse_norm2`] leaves `L⁻ᵀ`): the full product, whose zero
/// terms leave each sum unchanged.
fn upper_product(x: &[f64], n: usize, u: &[f64], out: &mut [f64]) {
    dense::times_six_columns(x, n, u, DIM, out);
}

/// The dot product of two 6-vectors.
#[inline(always)]
fn dot6(a: &[f64; DIM], b: &[f64; DIM]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `x ← (I − 2vvᵀ) x` for the unit 6-vector v.
#[inline(always)]
fn reflect(v: &[f64; DIM], x: &mut [f64; DIM]) {
    let s = 2.0 * dot6(v, x);
    for (t, &vi) in x.iter_mut().zip(v) {
        *t -= s * vi;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deflating_skips_the_zero_columns_of_a_fallback_basis() {
        let mut space = CameraSpace::new(12);
        space.dim = DIM;
        for j in 0..DIM {
            space.frame[j] = std::array::from_fn(|i| if i == j { 1.0 } else { 0.0 });
            space.free[j] = std::array::from_fn(|i| ((i + 2 * j) as f64 * 0.7).sin());
        }
        let before = space.free;
        // Three columns, the middle one zero (a singular value below the threshold).
        let (c, s) = (0.6, 0.8);
        let mut u = vec![0.0; DIM * 3];
        u[0] = c;
        u[1] = s;
        u[2 * DIM + 1] = -c;
        u[2 * DIM] = s;
        u[2 * DIM + 4] = 0.0;
        space.deflate(&u, 3, 7);
        assert_eq!((space.dim, space.rank), (4, 7));
        let kept: Vec<[f64; DIM]> = [0, 2]
            .iter()
            .map(|&k| std::array::from_fn(|i| u[k * DIM + i]))
            .collect();
        for a in 0..4 {
            for b in 0..4 {
                let g = dot6(&space.frame[a], &space.frame[b]);
                assert!(
                    (g - if a == b { 1.0 } else { 0.0 }).abs() < 1e-15,
                    "NᵀN ({a}, {b})"
                );
            }
            for k in &kept {
                assert!(dot6(&space.frame[a], k).abs() < 1e-15, "N ⟂ u");
            }
            // E = E₀N (E₀ the space before, N the new frame in the old coordinates, N₀ = I).
            for (i, &got) in space.free[a].iter().enumerate() {
                let e: f64 = (0..DIM).map(|k| before[k][i] * space.frame[a][k]).sum();
                assert!((got - e).abs() < 1e-14, "E column {a}");
            }
        }
        assert!(space.frame[4..].iter().all(|c| c.iter().all(|&x| x == 0.0)));
    }
}
