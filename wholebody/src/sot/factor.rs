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
}

impl PivotedCholesky {
    pub(super) fn new(a: usize) -> PivotedCholesky {
        PivotedCholesky {
            diagonal: vec![0.0; a],
            chosen: vec![false; a],
            pivots: Vec::with_capacity(a),
            factor: vec![0.0; a * a],
            small: vec![0.0; a * a],
            largest: 0.0,
        }
    }

    /// Factors `gram` (a×a, column-major, symmetric positive semi-definite) and returns its
    /// certified rank r, or `None` when the rank decision at threshold `tau` (on eigenvalues)
    /// is not certain.
    pub(super) fn factor(&mut self, gram: &[f64], a: usize, tau: f64) -> Option<usize> {
        let (d, w) = (&mut self.diagonal[..a], &mut self.factor[..a * a]);
        let mut largest = 0.0_f64;
        for (i, x) in d.iter_mut().enumerate() {
            *x = gram[i + i * a];
            largest = largest.max(*x);
        }
        let trace: f64 = d.iter().sum();
        self.largest = largest;
        self.chosen[..a].fill(false);
        self.pivots.clear();
        if largest <= 0.0 {
            return Some(0);
        }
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
            for i in 0..a {
                column[i] = if self.chosen[i] {
                    0.0
                } else {
                    let mut x = gram[i + p * a];
                    for j in 0..r {
                        x -= done[i + j * a] * done[p + j * a];
                    }
                    x / s
                };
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
        // ‖L⁻¹‖²_F with L[k][j] = W[p_k][j], by forward substitution column by column.
        let inverse = &mut self.small[..r * r];
        let mut norm2 = 0.0;
        for c in 0..r {
            for k in 0..r {
                let mut x = if k == c { 1.0 } else { 0.0 };
                if k > c {
                    for j in c..k {
                        x -= w[self.pivots[k] + j * a] * inverse[j + c * r];
                    }
                }
                let x = if k < c {
                    0.0
                } else {
                    x / w[self.pivots[k] + k * a]
                };
                inverse[k + c * r] = x;
                norm2 += x * x;
            }
        }
        (1.0 / norm2 > tau * trace).then_some(r)
    }

    /// The largest diagonal entry of the last factored Gram matrix (≤ λ_max = σ²_max).
    pub(super) fn largest(&self) -> f64 {
        self.largest
    }

    /// Writes into `left` (n×r) the orthonormal basis `U = J̃_pᵀ L⁻ᵀ` of the row space of the
    /// level, from `projected_t` (J̃ᵀ, n×a) and the last [`factor`](PivotedCholesky::factor).
    pub(super) fn basis(&self, projected_t: &[f64], n: usize, a: usize, left: &mut [f64]) {
        let w = &self.factor;
        for (k, &p) in self.pivots.iter().enumerate() {
            let (done, column) = left.split_at_mut(k * n);
            let column = &mut column[..n];
            column.copy_from_slice(&projected_t[p * n..(p + 1) * n]);
            for j in 0..k {
                let l = w[p + j * a];
                for (x, &u) in column.iter_mut().zip(&done[j * n..(j + 1) * n]) {
                    *x -= l * u;
                }
            }
            let scale = 1.0 / w[p + k * a];
            for x in column.iter_mut() {
                *x *= scale;
            }
        }
    }

    /// `‖(I − UUᵀ) J̃ᵀ_q‖²_F` over the non-pivot columns `q` of `projected_t` (J̃ᵀ, n×a), with
    /// `left` the basis from [`basis`](PivotedCholesky::basis): the squared distance of the
    /// dropped rows from the row space kept, computed directly (not from the Gram matrix,
    /// whose rounding is of order ε·λ_max). `scratch` has length n.
    pub(super) fn dropped(
        &self,
        projected_t: &[f64],
        n: usize,
        a: usize,
        left: &[f64],
        scratch: &mut [f64],
    ) -> f64 {
        let r = self.pivots.len();
        let mut total = 0.0;
        for q in (0..a).filter(|&q| !self.chosen[q]) {
            scratch.copy_from_slice(&projected_t[q * n..(q + 1) * n]);
            for u in left[..n * r].chunks_exact(n) {
                let c: f64 = u
                    .iter()
                    .zip(&projected_t[q * n..(q + 1) * n])
                    .map(|(x, y)| x * y)
                    .sum();
                for (x, &y) in scratch.iter_mut().zip(u) {
                    *x -= c * y;
                }
            }
            total += scratch.iter().map(|x| x * x).sum::<f64>();
        }
        total
    }

    /// Writes into `out` (length r) the coefficients `z = (WᵀW + k²I)⁻¹ Wᵀ ρ` of the damped
    /// step `U z`, for the residual `residual` (length a). `Err` if `WᵀW + k²I` is not
    /// numerically positive definite.
    pub(super) fn coefficients(
        &mut self,
        a: usize,
        k2: f64,
        residual: &[f64],
        out: &mut [f64],
    ) -> Result<(), ()> {
        let r = self.pivots.len();
        let w = &self.factor;
        let m = &mut self.small[..r * r];
        for i in 0..r {
            let wi = &w[i * a..(i + 1) * a];
            for j in 0..=i {
                let wj = &w[j * a..(j + 1) * a];
                m[i + j * r] = wi.iter().zip(wj).map(|(x, y)| x * y).sum();
            }
            m[i + i * r] += k2;
            out[i] = wi.iter().zip(residual).map(|(x, y)| x * y).sum();
        }
        cholesky(m, r)?;
        for i in 0..r {
            let mut x = out[i];
            for k in 0..i {
                x -= m[i + k * r] * out[k];
            }
            out[i] = x / m[i + i * r];
        }
        for i in (0..r).rev() {
            let mut x = out[i];
            for k in i + 1..r {
                x -= m[k + i * r] * out[k];
            }
            out[i] = x / m[i + i * r];
        }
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
        for i in 0..r {
            for j in 0..=i {
                m[i + j * r] = dot(&left[i * n..(i + 1) * n], &left[j * n..(j + 1) * n]);
            }
        }
        cholesky(m, r)?;
        // R = Lᵀ: U′ = U L⁻ᵀ column by column (forward substitution), z ← Lᵀ z.
        for k in 0..r {
            let (done, column) = left.split_at_mut(k * n);
            let column = &mut column[..n];
            for j in 0..k {
                let l = m[k + j * r];
                for (x, &u) in column.iter_mut().zip(&done[j * n..(j + 1) * n]) {
                    *x -= l * u;
                }
            }
            let scale = 1.0 / m[k + k * r];
            for x in column.iter_mut() {
                *x *= scale;
            }
        }
        for i in 0..r {
            z[i] = (i..r).map(|k| m[k + i * r] * z[k]).sum();
        }
        Ok(())
    }
}

/// `x · y`.
fn dot(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}

/// In-place Cholesky factorisation `M = LLᵀ` of the r×r symmetric matrix in `m` (column-major;
/// the lower triangle is read and overwritten by L). `Err` if M is not numerically positive
/// definite.
fn cholesky(m: &mut [f64], r: usize) -> Result<(), ()> {
    for j in 0..r {
        let mut diagonal = m[j + j * r];
        for k in 0..j {
            diagonal -= m[j + k * r] * m[j + k * r];
        }
        if diagonal.is_nan() || diagonal <= 0.0 {
            return Err(());
        }
        let diagonal = diagonal.sqrt();
        m[j + j * r] = diagonal;
        for i in j + 1..r {
            let mut x = m[i + j * r];
            for k in 0..j {
                x -= m[i + k * r] * m[j + k * r];
            }
            m[i + j * r] = x / diagonal;
        }
    }
    Ok(())
}
