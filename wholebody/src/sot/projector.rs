//! The null-space projector of the levels solved so far, kept as `P = I − UUᵀ` with the
//! stacked orthonormal bases U of their row spaces (n×R, R ≤ the sum of their ranks), never
//! formed: every use is a product with U and Uᵀ, which costs O(nR) per vector instead of the
//! O(n²R) of updating an explicit n×n P after each level.

use super::dense::{self, Product};

/// `P = I − UUᵀ` for the columns of U pushed since the last [`reset`](Projector::reset).
pub(super) struct Projector {
    n: usize,
    /// U, n×capacity column-major; the first `rank` columns are in use.
    basis: Vec<f64>,
    rank: usize,
    /// `Uᵀx` (length capacity), then other R-vectors.
    small: Vec<f64>,
    /// Rows of U gathered as columns (capacity × n), or `UᵀX` for a block X of columns.
    gathered: Vec<f64>,
}

impl Projector {
    /// Room for `capacity` basis columns of length n, and for products with up to `width`
    /// columns (≥ n).
    pub(super) fn new(n: usize, capacity: usize, width: usize) -> Projector {
        Projector {
            n,
            basis: vec![0.0; n * capacity],
            rank: 0,
            small: vec![0.0; capacity],
            gathered: vec![0.0; capacity * width.max(n)],
        }
    }

    /// Back to `P = I`.
    pub(super) fn reset(&mut self) {
        self.rank = 0;
    }

    /// The number of basis columns in use.
    pub(super) fn rank(&self) -> usize {
        self.rank
    }

    /// Back to the projector of the first `rank` columns (`rank` ≤ the current one).
    pub(super) fn truncate(&mut self, rank: usize) {
        self.rank = self.rank.min(rank);
    }

    /// Appends the r columns of `u` (n×r, orthonormal and orthogonal to those already in):
    /// `P ← P − uuᵀ`.
    pub(super) fn push(&mut self, u: &[f64], r: usize) {
        let n = self.n;
        self.basis[self.rank * n..(self.rank + r) * n].copy_from_slice(&u[..n * r]);
        self.rank += r;
    }

    /// `out += P x` (x and out of length n).
    pub(super) fn add_applied(&mut self, x: &[f64], out: &mut [f64]) {
        for (o, v) in out.iter_mut().zip(x) {
            *o += v;
        }
        if self.rank == 0 {
            return;
        }
        let (n, r) = (self.n, self.rank);
        let t = &mut self.small[..r];
        dense::tr_product(&self.basis[..n * r], r, &x[..n], 1, n, n, t);
        dense::subtract_product(&self.basis[..n * r], n, t, &mut out[..n]);
    }

    /// `out = P x`.
    pub(super) fn apply(&mut self, x: &[f64], out: &mut [f64]) {
        out[..self.n].fill(0.0);
        self.add_applied(x, out);
    }

    /// `out = P · X` for X (n×a, column-major in `x`).
    pub(super) fn apply_columns(&mut self, x: &[f64], a: usize, out: &mut [f64]) {
        let (n, r) = (self.n, self.rank);
        out[..n * a].copy_from_slice(&x[..n * a]);
        if r == 0 {
            return;
        }
        let coefficients = &mut self.gathered[..r * a];
        dense::tr_product(&self.basis[..n * r], r, &x[..n * a], a, n, n, coefficients);
        dense::times(
            &self.basis[..n * r],
            n,
            coefficients,
            r,
            a,
            Product::Subtract,
            &mut out[..n * a],
        );
    }

    /// Gathers rows `rows` of U as the columns of `gathered` (R×k).
    fn gather_rows(&mut self, rows: &[usize]) {
        let (n, r) = (self.n, self.rank);
        for (k, &j) in rows.iter().enumerate() {
            for (c, g) in self.gathered[k * r..(k + 1) * r].iter_mut().enumerate() {
                *g = self.basis[c * n + j];
            }
        }
    }

    /// The lower triangle of `out = P[rows, rows]` (k×k, column-major; the strict upper
    /// triangle is undefined, see [`dense::gram`]): `δ − U_rows U_rowsᵀ`.
    pub(super) fn block(&mut self, rows: &[usize], out: &mut [f64]) {
        let (k, r) = (rows.len(), self.rank);
        if r == 0 {
            out[..k * k].fill(0.0);
        } else {
            self.gather_rows(rows);
            dense::gram(&self.gathered[..r * k], k, r, r, -1.0, &mut out[..k * k]);
        }
        for (b, &jb) in rows.iter().enumerate() {
            for (a, &ja) in rows.iter().enumerate() {
                if ja == jb {
                    out[a + b * k] += 1.0;
                }
            }
        }
    }

    /// `out = P[:, columns]` (n×k) and the lower triangle of `gram = P[columns, columns]`
    /// (k×k), column-major.
    pub(super) fn columns(&mut self, columns: &[usize], out: &mut [f64], gram: &mut [f64]) {
        let (n, k, r) = (self.n, columns.len(), self.rank);
        self.block(columns, gram);
        out[..n * k].fill(0.0);
        for (c, &j) in columns.iter().enumerate() {
            out[c * n + j] = 1.0;
        }
        if r == 0 {
            return;
        }
        // `block` left U's rows `columns` in `gathered` (R×k): out −= U · gathered.
        dense::times(
            &self.basis[..n * r],
            n,
            &self.gathered[..r * k],
            r,
            k,
            Product::Subtract,
            &mut out[..n * k],
        );
    }

    /// `out −= P[:, columns] t` (t of length k = `columns.len()`, out of length n).
    pub(super) fn subtract_columns(&mut self, columns: &[usize], t: &[f64], out: &mut [f64]) {
        let (n, r) = (self.n, self.rank);
        for (&j, &tj) in columns.iter().zip(t) {
            out[j] -= tj;
        }
        if r == 0 {
            return;
        }
        // out += U (U_columnsᵀ t)
        self.gather_rows(columns);
        let k = columns.len();
        let s = &mut self.small[..r];
        s.fill(0.0);
        dense::add_product(&self.gathered[..r * k], r, &t[..k], s);
        dense::add_product(&self.basis[..n * r], n, s, &mut out[..n]);
    }
}
