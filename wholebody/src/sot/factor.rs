//! A level's rank-revealing factorisation without an eigendecomposition: pivoted Cholesky of
//! the Gram matrix `G = J̃J̃ᵀ` (a×a) with a certificate that its rank decision is the one the
//! eigendecomposition would make, and the projector basis and damped step built from it.
//!
//! Pivoted Cholesky stops after r pivots `p` when the trace of the remaining Schur complement
//! `S` is at most `τ·max Gᵢᵢ` (τ = tolerance², a threshold on σ² = eigenvalues of G). It is
//! *certified* when, in addition, `1/‖L⁻¹‖²_F > τ·tr G` for the r×r factor `L` of `G_pp`:
//!
//! - dropped: by Weyl, `λ_{r+1}(G) ≤ ‖S‖ ≤ tr S ≤ τ·max Gᵢᵢ ≤ τ·λ_max`;
//! - kept: by Cauchy interlacing, `λ_r(G) ≥ λ_min(G_pp) = 1/‖L⁻ᵀL⁻¹‖ ≥ 1/‖L⁻¹‖²_F > τ·tr G ≥ τ·λ_max`;
//!
//! so the eigendecomposition would keep exactly r singular values too. Without the
//! certificate (a singular value close to the threshold) the caller falls back to the
//! eigendecomposition.
//!
//! With the factor `W` (a×r, `G ≈ WWᵀ`, `W_p = L`), the r pivot rows of J̃ span its row space:
//! `U = J̃_pᵀ L⁻ᵀ` is an orthonormal basis of it (`J̃⁺J̃ = UUᵀ`), and the damped step of the
//! rank-r level is `J̃ᵀ V_r(Σ_r² + k²)⁻¹V_rᵀ ρ = U (WᵀW + k²I)⁻¹ Wᵀ ρ` (push-through identity,
//! with `J̃ = W L⁻¹ J̃_p`).

use super::dense::{self, Product};

/// The largest `k²/λ_min(G)` for which [`PivotedCholesky::factor`] uses the factor of
/// `G + k²I` for the basis too (one Cholesky factorisation instead of two).
const MERGED_CONDITION: f64 = 1e3;

/// Scratch space of the factorisation of an a×a Gram matrix (sized once).
pub(super) struct PivotedCholesky {
    /// Remaining diagonal of the Schur complement.
    diagonal: Vec<f64>,
    chosen: Vec<bool>,
    /// Pivot rows, in pivoting order.
    pivots: Vec<usize>,
    /// W (a×r, column-major with leading dimension a).
    factor: Vec<f64>,
    /// L⁻¹ (r×r), then WᵀW + k²I and its Cholesky factor.
    small: Vec<f64>,
    /// Largest diagonal entry of the last Gram matrix (a lower bound on λ_max).
    largest: f64,
    /// Whether the last pivoted factorisation stopped before the full rank.
    deficient: bool,
    /// Whether the last factorisation was the unpivoted full-rank one (W = L).
    natural: bool,
    /// Whether that factor is the one of `G + k²I` (k > 0), not of G.
    damped: bool,
    /// The non-pivot columns of J̃ᵀ (n×(a − r)).
    gathered: Vec<f64>,
    /// Scratch space for a row of W and the certificate's `L⁻ᵀ` (a×a).
    scratch: Vec<f64>,
}

impl PivotedCholesky {
    /// Buffers for an a×a Gram matrix of a level with n-vector rows.
    pub(super) fn new(a: usize, n: usize) -> PivotedCholesky {
        PivotedCholesky {
            diagonal: vec![0.0; a],
            chosen: vec![false; a],
            pivots: Vec::with_capacity(a),
            factor: vec![0.0; a * a],
            small: vec![0.0; a * a],
            largest: 0.0,
            deficient: false,
            natural: false,
            damped: false,
            gathered: vec![0.0; n * a],
            scratch: vec![0.0; a * a],
        }
    }

    /// Factors `gram` (a×a, column-major, symmetric positive semi-definite; only its lower
    /// triangle is read) of a level damped by `k2` (= k²) and returns its certified rank r, or
    /// `None` when the rank decision at threshold `tau` (on eigenvalues) is not certain.
    pub(super) fn factor(&mut self, gram: &[f64], a: usize, tau: f64, k2: f64) -> Option<usize> {
        let d = &mut self.diagonal[..a];
        let mut largest = 0.0_f64;
        for (i, x) in d.iter_mut().enumerate() {
            *x = gram[i + i * a];
            largest = largest.max(*x);
        }
        let trace: f64 = d.iter().sum();
        self.largest = largest;
        self.natural = false;
        self.chosen[..a].fill(false);
        self.pivots.clear();
        if largest <= 0.0 {
            return Some(0);
        }
        // A level that was rank-deficient at the last step (a gaze task with more features
        // than camera freedoms) most likely still is: go straight to the pivoted loop.
        if !self.deficient
            && (self.full_rank(gram, a, tau * trace, k2)
                || self.full_rank(gram, a, tau * trace, 0.0))
        {
            return Some(a);
        }
        let (d, w) = (&mut self.diagonal[..a], &mut self.factor[..a * a]);
        let stop = tau * largest;
        for r in 0..a {
            let (mut rest, mut p) = (0.0, usize::MAX);
            for i in 0..a {
                if !self.chosen[i] {
                    rest += d[i].max(0.0);
                    if p == usize::MAX || d[i] > d[p] {
                        p = i;
                    }
                }
            }
            if rest <= stop {
                break;
            }
            let s = d[p].sqrt();
            let (done, column) = w.split_at_mut(r * a);
            let column = &mut column[..a];
            // Column p of G from its lower triangle: row p of the columns before p, then
            // column p from its diagonal down.
            for (i, x) in column[..p].iter_mut().enumerate() {
                *x = gram[p + i * a];
            }
            column[p..].copy_from_slice(&gram[p * a + p..(p + 1) * a]);
            // column −= W[:, ..r] · W[p, ..r]ᵀ
            let row = &mut self.scratch[..r];
            for (k, x) in row.iter_mut().enumerate() {
                *x = done[p + k * a];
            }
            dense::subtract_product(done, a, row, column);
            let scale = 1.0 / s;
            for (i, x) in column.iter_mut().enumerate() {
                *x = if self.chosen[i] { 0.0 } else { *x * scale };
            }
            column[p] = s;
            self.chosen[p] = true;
            self.pivots.push(p);
            for i in 0..a {
                if !self.chosen[i] {
                    d[i] -= column[i] * column[i];
                }
            }
        }
        let r = self.pivots.len();
        self.deficient = r < a;
        // ‖L⁻¹‖²_F with L[k][j] = W[p_k][j] (L gathered).
        let l = &mut self.small[..r * r];
        for (k, &p) in self.pivots.iter().enumerate() {
            for j in 0..=k {
                l[k + j * r] = w[p + j * a];
            }
        }
        let norm2 = dense::inverse_norm2(l, r, &mut self.scratch[..r * r]);
        (1.0 / norm2 > tau * trace).then_some(r)
    }

    /// The usual case first: the unpivoted Cholesky factor `L` of `G + k²I` (`gram` a×a,
    /// `k2` = k², 0 for the plain Gram matrix) with the certificate
    /// `1/‖L⁻¹‖²_F − k² > threshold` (= τ·tr G; λ_min(G) = λ_min(G + k²I) − k²) proves every
    /// eigenvalue above the threshold, i.e. full rank r = a, the decision the
    /// eigendecomposition would make; W = L with the pivots in their natural order. With
    /// k² > 0 the same factor also gives the damped step (see
    /// [`coefficients`](PivotedCholesky::coefficients)), provided that `k² ≤ 1e3·λ_min(G)` so
    /// that the basis `J̃ᵀL⁻ᵀ` (with `UᵀU = I − k²L⁻¹L⁻ᵀ`, condition ≤ 1 + k²/λ_min) is
    /// re-orthonormalised to working precision in one step. `false` (state to be rebuilt by
    /// the caller) otherwise.
    fn full_rank(&mut self, gram: &[f64], a: usize, threshold: f64, k2: f64) -> bool {
        let w = &mut self.factor[..a * a];
        w.copy_from_slice(&gram[..a * a]);
        for d in 0..a {
            w[d + d * a] += k2;
        }
        if dense::cholesky(w, a).is_err() {
            return false;
        }
        let norm2 = dense::inverse_norm2(w, a, &mut self.scratch[..a * a]);
        let bound = 1.0 / norm2 - k2;
        if !norm2.is_finite() || bound <= threshold || k2 > MERGED_CONDITION * bound {
            return false;
        }
        // W = L is read through its lower triangle only (`coefficients`): the strict upper
        // triangle the copy of the Gram matrix left is not cleared.
        self.chosen[..a].fill(true);
        self.pivots.clear();
        self.pivots.extend(0..a);
        self.natural = true;
        self.damped = k2 > 0.0;
        true
    }

    /// The largest diagonal entry of the last factored Gram matrix (≤ λ_max = σ²_max).
    pub(super) fn largest(&self) -> f64 {
        self.largest
    }

    /// Writes into `left` (n×r) the basis `U = J̃_pᵀ L⁻ᵀ` of the row space of the level
    /// (orthonormal up to the Gram matrix's rounding), from `projected_t` (J̃ᵀ, n×a) and the
    /// last [`factor`](PivotedCholesky::factor).
    pub(super) fn basis(&mut self, projected_t: &[f64], n: usize, a: usize, left: &mut [f64]) {
        if self.natural {
            // U = J̃ᵀ L⁻ᵀ with the certificate's L⁻ᵀ (still in `scratch`, upper triangular).
            dense::times(
                &projected_t[..n * a],
                n,
                &self.scratch[..a * a],
                a,
                a,
                Product::Upper,
                &mut left[..n * a],
            );
            return;
        }
        let r = self.pivots.len();
        let l = &mut self.small[..r * r];
        for (k, &p) in self.pivots.iter().enumerate() {
            left[k * n..(k + 1) * n].copy_from_slice(&projected_t[p * n..(p + 1) * n]);
            for j in 0..=k {
                l[k + j * r] = self.factor[p + j * a];
            }
        }
        dense::solve_right_transposed(l, r, left, n);
    }

    /// `‖(I − UUᵀ) J̃ᵀ_q‖²_F` over the non-pivot columns `q` of `projected_t` (J̃ᵀ, n×a), with
    /// `left` the orthonormal basis (after
    /// [`reorthonormalize`](PivotedCholesky::reorthonormalize)): the squared distance of the
    /// dropped rows from the row space kept, computed directly (not from the Gram matrix,
    /// whose rounding is of order ε·λ_max).
    pub(super) fn dropped(&mut self, projected_t: &[f64], n: usize, a: usize, left: &[f64]) -> f64 {
        let r = self.pivots.len();
        let q = a - r;
        let rest = &mut self.gathered[..n * q];
        for (column, c) in rest
            .chunks_exact_mut(n)
            .zip((0..a).filter(|&c| !self.chosen[c]))
        {
            column.copy_from_slice(&projected_t[c * n..(c + 1) * n]);
        }
        let coefficients = &mut self.small[..r * q];
        dense::tr_product(&left[..n * r], r, rest, q, n, n, coefficients);
        dense::times(
            &left[..n * r],
            n,
            coefficients,
            r,
            q,
            Product::Subtract,
            rest,
        );
        rest.iter().map(|x| x * x).sum()
    }

    /// Writes into `out` (length r) the coefficients `z = (WᵀW + k²I)⁻¹ Wᵀ ρ` of the damped
    /// step `U z`, for the residual `residual` (length a) and the factored `gram` (a×a). After
    /// an unpivoted full-rank factorisation (W = L, `LLᵀ = G`) this is `z = Lᵀ(G + k²I)⁻¹ρ`
    /// (push-through identity), without forming `WᵀW`. `Err` if the matrix to factor is not
    /// numerically positive definite.
    pub(super) fn coefficients(
        &mut self,
        gram: &[f64],
        a: usize,
        k2: f64,
        residual: &[f64],
        out: &mut [f64],
    ) -> Result<(), ()> {
        if self.natural && self.damped {
            // L Lᵀ = G + k²I: J̃ᵀ(G + k²I)⁻¹ρ = (J̃ᵀL⁻ᵀ)(L⁻¹ρ) = U z with z = L⁻¹ρ.
            out[..a].copy_from_slice(&residual[..a]);
            dense::solve_lower(&self.factor[..a * a], a, &mut out[..a]);
            return Ok(());
        }
        if self.natural {
            let m = &mut self.small[..a * a];
            m.copy_from_slice(&gram[..a * a]);
            for i in 0..a {
                m[i + i * a] += k2;
            }
            dense::cholesky(m, a)?;
            let y = &mut self.scratch[..a];
            y.copy_from_slice(&residual[..a]);
            dense::solve_lower(m, a, y);
            dense::solve_lower_transposed(m, a, y);
            // z = Lᵀy: z_j = Σ_{i ≥ j} L_ij y_i.
            for (j, z) in out[..a].iter_mut().enumerate() {
                *z = dense::dot(&self.factor[j * a + j..(j + 1) * a], &y[j..a]);
            }
            return Ok(());
        }
        let r = self.pivots.len();
        // WᵀW + k²I and Wᵀρ (W: the first r columns of `factor`, a×r).
        let m = &mut self.small[..r * r];
        dense::gram(&self.factor[..a * r], r, a, a, 1.0, m);
        for i in 0..r {
            m[i + i * r] += k2;
        }
        dense::tr_product(
            &self.factor[..a * r],
            r,
            &residual[..a],
            1,
            a,
            a,
            &mut out[..r],
        );
        dense::cholesky(m, r)?;
        dense::solve_lower(m, r, &mut out[..r]);
        dense::solve_lower_transposed(m, r, &mut out[..r]);
        Ok(())
    }

    /// Makes the basis `left` (n×r, orthonormal up to the Gram matrix's rounding, ≈ ε·κ²)
    /// orthonormal to working precision by one Cholesky-QR step `U = U′R` (`UᵀU = RᵀR`), and
    /// rewrites the step coefficients `z` (length r) as `Rz` so that `U z = U′(Rz)`.
    pub(super) fn reorthonormalize(
        &mut self,
        left: &mut [f64],
        n: usize,
        z: &mut [f64],
    ) -> Result<(), ()> {
        let r = self.pivots.len();
        let m = &mut self.small[..r * r];
        dense::gram(&left[..n * r], r, n, n, 1.0, m);
        dense::cholesky(m, r)?;
        // R = Lᵀ: U′ = U L⁻ᵀ, z ← Lᵀ z.
        dense::solve_right_transposed(m, r, left, n);
        for i in 0..r {
            z[i] = (i..r).map(|k| m[k + i * r] * z[k]).sum();
        }
        Ok(())
    }
}
