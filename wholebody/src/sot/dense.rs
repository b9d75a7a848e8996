//! Small dense kernels for the solver's per-level matrices (column-major, a few dozen rows at
//! most): Cholesky factorisation, single-vector triangular solves, the certificate's `‖L⁻¹‖_F`
//! and matrix–vector products, written as plain loops over contiguous columns.
//!
//! At these sizes a general library routine spends more time choosing its blocking and kernels
//! than on the arithmetic: faer's Cholesky of a 30×30 matrix takes 1.55 µs, this loop 0.84 µs
//! (same run). Each kernel is compiled twice — for the baseline target and with AVX2 — and
//! picks the AVX2 version at run time when the CPU has it (no build flags). Both versions run
//! the same operations in the same order (no reassociation), so they give the same results
//! bit for bit (tested against each kernel's `_baseline` twin). The products and updates that
//! carry the solver's flops are fused multiply-adds — the dot products of [`tr_product`] and
//! [`gram`], the column updates of [`cholesky`], [`inverse_norm2`], [`add_product`] and
//! [`subtract_product`], the products with many right-hand sides ([`times`],
//! [`solve_right_transposed`]) and the camera space's 6-term products ([`times_six_columns`]) —
//! written as `mul_add` in both builds (AVX2 + FMA at run time, the exact software routine
//! otherwise): one rounding a term instead of two, and a third fewer instructions in the dot
//! products (servo step 125.3k → 121.2k instructions; the 6-term products 114.2k → 113.6k).
//!
//! Orders up to 16 (the solver's levels: 2, 6, 8, 15 in the benchmark) take a fixed-size path
//! in [`cholesky`] and [`inverse_norm2`]: the size a const generic chosen by a match on n, the
//! matrix copied into columns of a multiple of four rows on the stack, the groups of four
//! rows of a column kept in registers across all its updates. Each entry takes the same
//! operations in the same order as in the general loop (tested bit for bit for n = 1..=20,
//! errors included); the set-up per column, not the arithmetic, was the cost. Per call
//! (callgrind, AVX2 build): Cholesky 15×15 1.67k instructions against 4.2k for the loop, 8×8
//! 0.61k; `‖L⁻¹‖²_F` 15×15 2.07k against 6.8k, 8×8 0.67k.
//!
//! The products `XᵀY` and Gram matrices `XᵀX` of columns of length 36 ([`tr_product`],
//! [`gram`]) are dot products blocked four at a time with explicit AVX2 vectors: a 15×15 Gram
//! matrix 0.56 µs against faer's 0.84–0.92 µs, 8×8 0.19 against 0.30, 2×2 0.03 against 0.18
//! (same runs, 2026-12-18). The products `X·T` (T triangular), `Y − X·C` and the triangular
//! solve `X L⁻ᵀ` with many right-hand sides ([`times`], [`solve_right_transposed`]) hold a
//! block of up to 40 rows of a result column in registers across all its terms, with fused
//! multiply-adds: the servo benchmark's step 136.6k → 133.5k instructions against faer's
//! product and solve (whose set-up dominates at 36×15) with blocks of up to 16 rows, and
//! 112.8k → 106.6k with blocks of up to 40 (a column of 36 rows in one block instead of three,
//! so each term of the column is loaded once).

use nalgebra::DMatrixViewMut;

/// Defines a kernel `fn $name` that runs its body compiled with AVX2 when the CPU supports it,
/// and for the baseline target otherwise; `$baseline` is the body alone (the baseline build,
/// inlined into both; the tests compare the two bit for bit). A kernel that starts with `fma;`
/// is compiled with AVX2 and FMA, and needs both at run time.
macro_rules! kernel {
    (fma; $($kernel:tt)*) => {
        kernel!(@build "avx2,fma", is_x86_feature_detected!("fma"); $($kernel)*);
    };
    (
        @build $features:literal, $also:expr;
        $(#[$doc:meta])*
        fn $name:ident / $baseline:ident($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)? $body:block
    ) => {
        #[doc = concat!("[`", stringify!($name), "`] without run-time dispatch.")]
        #[inline(always)]
        pub(super) fn $baseline($($arg: $ty),*) $(-> $ret)? $body

        $(#[$doc])*
        pub(super) fn $name($($arg: $ty),*) $(-> $ret)? {
            #[cfg(target_arch = "x86_64")]
            {
                use std::arch::is_x86_feature_detected;
                #[target_feature(enable = $features)]
                fn avx2($($arg: $ty),*) $(-> $ret)? {
                    $baseline($($arg),*)
                }
                if is_x86_feature_detected!("avx2") && $also {
                    // SAFETY: the CPU supports the features enabled, checked just above.
                    return unsafe { avx2($($arg),*) };
                }
            }
            $baseline($($arg),*)
        }
    };
    ($($kernel:tt)*) => {
        kernel!(@build "avx2", true; $($kernel)*);
    };
}

kernel! {
    fma;
    /// `M = LLᵀ` in place for the n×n symmetric matrix in `m` (column-major, leading dimension
    /// n): the lower triangle is read and overwritten by L, the strict upper triangle is not
    /// touched. `Err` if a pivot is not positive (M not numerically positive definite, or NaN),
    /// with the columns before it factored and its own column updated but not scaled. n ≤ 16
    /// runs [`cholesky_small`], larger n [`cholesky_general`]: the same operations in the same
    /// order (tested bit for bit).
    fn cholesky / cholesky_baseline(m: &mut [f64], n: usize) -> Result<(), ()> {
        match n {
            1 => cholesky_small::<1, 4>(m),
            2 => cholesky_small::<2, 4>(m),
            3 => cholesky_small::<3, 4>(m),
            4 => cholesky_small::<4, 4>(m),
            5 => cholesky_small::<5, 8>(m),
            6 => cholesky_small::<6, 8>(m),
            7 => cholesky_small::<7, 8>(m),
            8 => cholesky_small::<8, 8>(m),
            9 => cholesky_small::<9, 12>(m),
            10 => cholesky_small::<10, 12>(m),
            11 => cholesky_small::<11, 12>(m),
            12 => cholesky_small::<12, 12>(m),
            13 => cholesky_small::<13, 16>(m),
            14 => cholesky_small::<14, 16>(m),
            15 => cholesky_small::<15, 16>(m),
            16 => cholesky_small::<16, 16>(m),
            _ => cholesky_general(m, n),
        }
    }
}

/// [`cholesky`]'s loop for any n. Left-looking: column j takes the updates of the columns
/// before it ([`axpy_columns`]), then is scaled.
#[inline(always)]
fn cholesky_general(m: &mut [f64], n: usize) -> Result<(), ()> {
    for j in 0..n {
        let (done, rest) = m.split_at_mut(j * n);
        let column = &mut rest[j..n];
        // column −= L[j.., ..j] · L[j, ..j]ᵀ, four columns of L at a time.
        axpy_columns(&done[j..], n, j, |k| done[j + k * n], column);
        let pivot = column[0];
        if pivot.is_nan() || pivot <= 0.0 {
            return Err(());
        }
        let s = pivot.sqrt();
        column[0] = s;
        let scale = 1.0 / s;
        for x in &mut column[1..] {
            *x *= scale;
        }
    }
    Ok(())
}

/// [`cholesky_general`] for n = N ≤ R ≤ 16 (R a multiple of 4): M is copied into columns of R
/// rows (the rows from N on are padding, computed and dropped), each column is updated as
/// groups of four rows held in registers across all its updates ([`cholesky_column`]), and
/// the lower triangles of the columns are copied back. Each entry of L takes the same
/// operations in the same order as in [`cholesky_general`].
#[inline(always)]
fn cholesky_small<const N: usize, const R: usize>(m: &mut [f64]) -> Result<(), ()> {
    let m = &mut m[..N * N];
    let mut a: [[f64; R]; N] = std::array::from_fn(|j| {
        let mut column = [0.0; R];
        column[..N].copy_from_slice(&m[j * N..(j + 1) * N]);
        column
    });
    let mut result = Ok(());
    for j in 0..N {
        // Column j from the group of rows that holds its diagonal entry.
        let step = match j / 4 {
            0 => cholesky_column::<R, 0>(&mut a, j),
            1 => cholesky_column::<R, 1>(&mut a, j),
            2 => cholesky_column::<R, 2>(&mut a, j),
            _ => cholesky_column::<R, 3>(&mut a, j),
        };
        if step.is_err() {
            result = Err(());
            break;
        }
    }
    // The rows above j in the group of the diagonal of each column j (values of no use) given
    // back their values, then the columns copied whole (the rows of the groups before it were
    // not written; the columns after an error are as they were).
    for (j, (column, m_j)) in a.iter_mut().zip(m.chunks_exact_mut(N)).enumerate() {
        let top = 4 * (j / 4);
        column[top..j].copy_from_slice(&m_j[top..j]);
        m_j.copy_from_slice(&column[..N]);
    }
    result
}

/// Column j (with `j / 4 = G0`) of [`cholesky_small`]: its row groups G0.. (rows 4·G0.. of R)
/// take the updates of the columns before it, four at a time then one at a time, as
/// [`axpy_columns`] does, then are scaled. The rows of group G0 above j are computed too (the
/// strict upper triangle's values, not copied back).
// Indexed loops over the groups: the iterator forms (`enumerate().take().skip()`) compiled to
// slower code (15.1k instructions a solve in the 7 calls, against 4.3k).
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn cholesky_column<const R: usize, const G0: usize>(
    a: &mut [[f64; R]],
    j: usize,
) -> Result<(), ()> {
    let (done, rest) = a.split_at_mut(j);
    let column = &mut rest[0];
    let mut y = [[0.0; 4]; 4];
    for g in G0..R / 4 {
        y[g] = group(column, g);
    }
    let mut k = 0;
    while k + 4 <= j {
        let (c0, c1, c2, c3) = (&done[k], &done[k + 1], &done[k + 2], &done[k + 3]);
        let (s0, s1, s2, s3) = (c0[j], c1[j], c2[j], c3[j]);
        for (g, yg) in y.iter_mut().enumerate().take(R / 4).skip(G0) {
            for (l, t) in yg.iter_mut().enumerate() {
                let i = 4 * g + l;
                *t -= four_terms([s0, s1, s2, s3], [c0[i], c1[i], c2[i], c3[i]]);
            }
        }
        k += 4;
    }
    while k < j {
        let c = &done[k];
        let s = c[j];
        for (g, yg) in y.iter_mut().enumerate().take(R / 4).skip(G0) {
            for (l, t) in yg.iter_mut().enumerate() {
                *t = (-s).mul_add(c[4 * g + l], *t);
            }
        }
        k += 1;
    }
    // The updated column, as an error leaves it.
    for g in G0..R / 4 {
        set_group(column, g, y[g]);
    }
    let pivot = column[j];
    if pivot.is_nan() || pivot <= 0.0 {
        return Err(());
    }
    let s = pivot.sqrt();
    let scale = 1.0 / s;
    for g in G0..R / 4 {
        set_group(column, g, y[g].map(|x| x * scale));
    }
    column[j] = s;
    Ok(())
}

/// `e_l` among four rows (a table, so that the compiler treats the four rows alike).
const UNIT: [[f64; 4]; 4] = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

/// Rows 4g..4g + 4 of a column.
#[inline(always)]
fn group<const R: usize>(column: &[f64; R], g: usize) -> [f64; 4] {
    column[4 * g..4 * g + 4].try_into().unwrap()
}

/// Rows 4g..4g + 4 of a column set to `v`.
#[inline(always)]
fn set_group<const R: usize>(column: &mut [f64; R], g: usize, v: [f64; 4]) {
    column[4 * g..4 * g + 4].copy_from_slice(&v);
}

kernel! {
    /// `b ← L⁻¹ b` for the n×n lower-triangular `l` (column-major; its upper triangle is not
    /// read) and a vector `b` of length n.
    fn solve_lower / solve_lower_baseline(l: &[f64], n: usize, b: &mut [f64]) {
        for j in 0..n {
            let column = &l[j * n..(j + 1) * n];
            let x = b[j] / column[j];
            b[j] = x;
            for (y, c) in b[j + 1..n].iter_mut().zip(&column[j + 1..]) {
                *y -= x * c;
            }
        }
    }
}

kernel! {
    /// `b ← L⁻ᵀ b` for the n×n lower-triangular `l` (column-major; its upper triangle is not
    /// read) and a vector `b` of length n.
    fn solve_lower_transposed / solve_lower_transposed_baseline(l: &[f64], n: usize, b: &mut [f64]) {
        for j in (0..n).rev() {
            let column = &l[j * n..(j + 1) * n];
            let (head, tail) = b.split_at_mut(j + 1);
            let s = dot(&column[j + 1..], &tail[..n - j - 1]);
            head[j] = (head[j] - s) / column[j];
        }
    }
}

kernel! {
    fma;
    /// `‖L⁻¹‖²_F` for the r×r lower-triangular `l` (column-major; its upper triangle is not
    /// read), from the upper-triangular `X = L⁻ᵀ` built column by column in `scratch` (length
    /// ≥ r²; it holds X, r×r column-major with zeros below the diagonal, on return):
    /// `X_j = (e_j − Σ_{k<j} L_jk X_k) / L_jj`, where `X_k` is zero below row k. r ≤ 16 runs
    /// [`inverse_norm2_small`], larger r [`inverse_norm2_general`]: the same operations in the
    /// same order (tested bit for bit).
    fn inverse_norm2 / inverse_norm2_baseline(l: &[f64], r: usize, scratch: &mut [f64]) -> f64 {
        match r {
            1 => inverse_norm2_small::<1, 4>(l, scratch),
            2 => inverse_norm2_small::<2, 4>(l, scratch),
            3 => inverse_norm2_small::<3, 4>(l, scratch),
            4 => inverse_norm2_small::<4, 4>(l, scratch),
            5 => inverse_norm2_small::<5, 8>(l, scratch),
            6 => inverse_norm2_small::<6, 8>(l, scratch),
            7 => inverse_norm2_small::<7, 8>(l, scratch),
            8 => inverse_norm2_small::<8, 8>(l, scratch),
            9 => inverse_norm2_small::<9, 12>(l, scratch),
            10 => inverse_norm2_small::<10, 12>(l, scratch),
            11 => inverse_norm2_small::<11, 12>(l, scratch),
            12 => inverse_norm2_small::<12, 12>(l, scratch),
            13 => inverse_norm2_small::<13, 16>(l, scratch),
            14 => inverse_norm2_small::<14, 16>(l, scratch),
            15 => inverse_norm2_small::<15, 16>(l, scratch),
            16 => inverse_norm2_small::<16, 16>(l, scratch),
            _ => inverse_norm2_general(l, r, scratch),
        }
    }
}

/// [`inverse_norm2`]'s loop for any r: column j of X is `e_j` updated by [`axpy_columns`]
/// (over rows 0..=j), then scaled, its squares added to the total in row order.
#[inline(always)]
fn inverse_norm2_general(l: &[f64], r: usize, scratch: &mut [f64]) -> f64 {
    let mut total = 0.0;
    for j in 0..r {
        let (done, rest) = scratch.split_at_mut(j * r);
        rest[..r].fill(0.0);
        let column = &mut rest[..=j];
        column[j] = 1.0;
        axpy_columns(done, r, j, |k| l[j + k * r], column);
        let scale = 1.0 / l[j + j * r];
        for x in column.iter_mut() {
            *x *= scale;
            total += *x * *x;
        }
    }
    total
}

/// [`inverse_norm2_general`] for r = N ≤ R ≤ 16 (R a multiple of 4): X is built in columns of
/// R rows (zero from row j + 1 of column j on), each column as groups of four rows held in
/// registers across all its updates ([`inverse_column`]), then copied into `scratch` while the
/// total sums the squares of rows 0..=j of each column j in the same order as the loop.
#[inline(always)]
fn inverse_norm2_small<const N: usize, const R: usize>(l: &[f64], scratch: &mut [f64]) -> f64 {
    let l = l[..N * N].as_chunks::<N>().0;
    let scratch = &mut scratch[..N * N];
    let mut x = [[0.0; R]; N];
    for j in 0..N {
        // Column j down to the group of rows that holds its diagonal entry.
        match j / 4 {
            0 => inverse_column::<N, R, 1>(l, &mut x, j),
            1 => inverse_column::<N, R, 2>(l, &mut x, j),
            2 => inverse_column::<N, R, 3>(l, &mut x, j),
            _ => inverse_column::<N, R, 4>(l, &mut x, j),
        }
    }
    let mut total = 0.0;
    for (j, (column, s_j)) in x.iter().zip(scratch.chunks_exact_mut(N)).enumerate() {
        s_j.copy_from_slice(&column[..N]);
        for x in &column[..=j] {
            total += x * x;
        }
    }
    total
}

/// Column j (with `j / 4 + 1 = G`) of [`inverse_norm2_small`]: its row groups 0..G start as
/// `e_j`, take the updates of the columns before it as [`axpy_columns`] does and are scaled
/// (the rows of group G − 1 past j too, then set back to zero).
#[inline(always)]
fn inverse_column<const N: usize, const R: usize, const G: usize>(
    l: &[[f64; N]],
    x: &mut [[f64; R]],
    j: usize,
) {
    let (done, rest) = x.split_at_mut(j);
    let column = &mut rest[0];
    let lane = j % 4;
    let mut y = [[0.0; 4]; 4];
    y[G - 1] = UNIT[lane];
    let (quads, singles) = done.as_chunks::<4>();
    for (q, [c0, c1, c2, c3]) in quads.iter().enumerate() {
        let k = 4 * q;
        let (s0, s1, s2, s3) = (l[k][j], l[k + 1][j], l[k + 2][j], l[k + 3][j]);
        for (g, yg) in y.iter_mut().enumerate().take(G) {
            for (r, t) in yg.iter_mut().enumerate() {
                let i = 4 * g + r;
                *t -= four_terms([s0, s1, s2, s3], [c0[i], c1[i], c2[i], c3[i]]);
            }
        }
    }
    for (k, c) in singles.iter().enumerate() {
        let s = l[4 * quads.len() + k][j];
        for (g, yg) in y.iter_mut().enumerate().take(G) {
            for (r, t) in yg.iter_mut().enumerate() {
                *t = (-s).mul_add(c[4 * g + r], *t);
            }
        }
    }
    let scale = 1.0 / l[j][j];
    for (g, yg) in y.iter().enumerate().take(G) {
        set_group(column, g, yg.map(|x| x * scale));
    }
    // Rows past j (in its group) set back to zero, one at a time (`fill` calls memset).
    for i in 1..4 {
        if lane + i < 4 {
            column[j + i] = 0.0;
        }
    }
}

/// `Jᵀ` (n×m, column-major: row r of J becomes column r) of J (m×n, column-major in `jac`):
/// the AVX2 build moves 4×4 blocks through registers (four loads, eight shuffles, four
/// stores), the baseline four columns of J at a time, so that each row of Jᵀ gets four
/// contiguous entries per store. A copy: both give the same matrix (tested).
pub(super) fn transpose(jac: &[f64], m: usize, n: usize, jac_t: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked just above.
            unsafe { transpose_avx2(jac, m, n, jac_t) };
            return;
        }
    }
    transpose_baseline(jac, m, n, jac_t);
}

/// [`transpose`] for the baseline target.
pub(super) fn transpose_baseline(jac: &[f64], m: usize, n: usize, jac_t: &mut [f64]) {
    let blocks = n / 4;
    for b in 0..blocks {
        let c = 4 * b;
        let columns = &jac[c * m..(c + 4) * m];
        let (c0, rest) = columns.split_at(m);
        let (c1, rest) = rest.split_at(m);
        let (c2, c3) = rest.split_at(m);
        for (r, row) in jac_t[..n * m].chunks_exact_mut(n).enumerate() {
            row[c..c + 4].copy_from_slice(&[c0[r], c1[r], c2[r], c3[r]]);
        }
    }
    for c in 4 * blocks..n {
        let column = &jac[c * m..(c + 1) * m];
        for (row, &x) in jac_t[..n * m].chunks_exact_mut(n).zip(column) {
            row[c] = x;
        }
    }
}

/// [`transpose`] with 256-bit vectors: 4×4 blocks, each row left over as four gathered entries
/// and one store, the columns left over entry by entry.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn transpose_avx2(jac: &[f64], m: usize, n: usize, jac_t: &mut [f64]) {
    use std::arch::x86_64::{
        _mm256_loadu_pd, _mm256_permute2f128_pd, _mm256_set_pd, _mm256_storeu_pd,
        _mm256_unpackhi_pd, _mm256_unpacklo_pd,
    };
    let (jac, jac_t) = (&jac[..m * n], &mut jac_t[..n * m]);
    let (cb, rb) = (n - n % 4, m - m % 4);
    let (src, dst) = (jac.as_ptr(), jac_t.as_mut_ptr());
    for c in (0..cb).step_by(4) {
        for r in (0..rb).step_by(4) {
            // SAFETY: columns c..c + 4 < n at rows r..r + 4 ≤ m of the m×n `jac`, and rows
            // c..c + 4 of columns r..r + 4 < m of the n×m `jac_t` (both lengths checked above).
            unsafe {
                let a0 = _mm256_loadu_pd(src.add(c * m + r));
                let a1 = _mm256_loadu_pd(src.add((c + 1) * m + r));
                let a2 = _mm256_loadu_pd(src.add((c + 2) * m + r));
                let a3 = _mm256_loadu_pd(src.add((c + 3) * m + r));
                // (a0[0], a1[0], a0[2], a1[2]), (a0[1], a1[1], a0[3], a1[3]), the same for a2, a3.
                let (t0, t1) = (_mm256_unpacklo_pd(a0, a1), _mm256_unpackhi_pd(a0, a1));
                let (t2, t3) = (_mm256_unpacklo_pd(a2, a3), _mm256_unpackhi_pd(a2, a3));
                _mm256_storeu_pd(dst.add(r * n + c), _mm256_permute2f128_pd::<0x20>(t0, t2));
                _mm256_storeu_pd(
                    dst.add((r + 1) * n + c),
                    _mm256_permute2f128_pd::<0x20>(t1, t3),
                );
                _mm256_storeu_pd(
                    dst.add((r + 2) * n + c),
                    _mm256_permute2f128_pd::<0x31>(t0, t2),
                );
                _mm256_storeu_pd(
                    dst.add((r + 3) * n + c),
                    _mm256_permute2f128_pd::<0x31>(t1, t3),
                );
            }
        }
        for r in rb..m {
            // SAFETY: as above, for one row r < m.
            unsafe {
                let v = _mm256_set_pd(
                    *src.add((c + 3) * m + r),
                    *src.add((c + 2) * m + r),
                    *src.add((c + 1) * m + r),
                    *src.add(c * m + r),
                );
                _mm256_storeu_pd(dst.add(r * n + c), v);
            }
        }
    }
    for c in cb..n {
        for r in 0..m {
            jac_t[r * n + c] = jac[c * m + r];
        }
    }
}

/// For the rows `active` of a level (columns `r` of Jᵀ, length n, in `jac_t`):
/// `residual[k] = −gain·error[r_k] − J_{r_k}·q̇`; returns `max_k ‖J_{r_k}‖²` (0 if none). The
/// dot products are [`dot`]'s sums; the AVX2 build runs them in one 256-bit accumulator whose
/// lanes are [`dot`]'s four, reduced in its order (bit for bit the same, tested).
pub(super) fn scales_and_residuals(
    jac_t: &[f64],
    n: usize,
    active: &[usize],
    qdot: &[f64],
    gain: f64,
    error: &[f64],
    residual: &mut [f64],
) -> f64 {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked just above.
            return unsafe {
                scales_and_residuals_avx2(jac_t, n, active, qdot, gain, error, residual)
            };
        }
    }
    scales_and_residuals_baseline(jac_t, n, active, qdot, gain, error, residual)
}

/// [`scales_and_residuals`] for the baseline target.
pub(super) fn scales_and_residuals_baseline(
    jac_t: &[f64],
    n: usize,
    active: &[usize],
    qdot: &[f64],
    gain: f64,
    error: &[f64],
    residual: &mut [f64],
) -> f64 {
    let mut scale = 0.0_f64;
    for (k, &r) in active.iter().enumerate() {
        let row = &jac_t[r * n..(r + 1) * n];
        scale = scale.max(dot(row, row));
        residual[k] = -gain * error[r] - dot(row, qdot);
    }
    scale
}

/// [`scales_and_residuals`] with 256-bit vectors: both dot products of a row in one pass.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn scales_and_residuals_avx2(
    jac_t: &[f64],
    n: usize,
    active: &[usize],
    qdot: &[f64],
    gain: f64,
    error: &[f64],
    residual: &mut [f64],
) -> f64 {
    use std::arch::x86_64::{
        __m256d, _mm_add_sd, _mm_cvtsd_f64, _mm_unpackhi_pd, _mm256_add_pd, _mm256_castpd256_pd128,
        _mm256_extractf128_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_setzero_pd,
    };
    let body = n - n % 4;
    let q = &qdot[..n];
    // (acc₀ + acc₁) + (acc₂ + acc₃), as `dot` adds its four sums.
    let reduce = |acc: __m256d| -> f64 {
        let (lo, hi) = (_mm256_castpd256_pd128(acc), _mm256_extractf128_pd::<1>(acc));
        let a = _mm_add_sd(lo, _mm_unpackhi_pd(lo, lo));
        let b = _mm_add_sd(hi, _mm_unpackhi_pd(hi, hi));
        _mm_cvtsd_f64(_mm_add_sd(a, b))
    };
    let mut scale = 0.0_f64;
    for (k, &r) in active.iter().enumerate() {
        let row = &jac_t[r * n..(r + 1) * n];
        let (mut squares, mut products) = (_mm256_setzero_pd(), _mm256_setzero_pd());
        let mut i = 0;
        while i < body {
            // SAFETY: i + 4 ≤ body ≤ n = row.len() = q.len().
            unsafe {
                let x = _mm256_loadu_pd(row.as_ptr().add(i));
                let y = _mm256_loadu_pd(q.as_ptr().add(i));
                squares = _mm256_add_pd(squares, _mm256_mul_pd(x, x));
                products = _mm256_add_pd(products, _mm256_mul_pd(x, y));
            }
            i += 4;
        }
        // `dot`'s tail: the leftover products summed in order from the empty sum's value (as
        // `Iterator::sum` does), added last.
        let zero: f64 = std::iter::empty::<f64>().sum();
        let (mut ts, mut tp) = (zero, zero);
        for j in body..n {
            ts += row[j] * row[j];
            tp += row[j] * q[j];
        }
        scale = scale.max(reduce(squares) + ts);
        residual[k] = -gain * error[r] - (reduce(products) + tp);
    }
    scale
}

kernel! {
    /// `J = L·C` for L (k×6, column-major in `l`) and C (6×n, column-major in `c`), written
    /// into `jac` (k×n, any column stride, contiguous columns): each entry summed over L's
    /// columns in order, `((L_r0 C_0j + L_r1 C_1j) + …) + L_r5 C_5j`, four rows at a time in
    /// the AVX2 build. A gaze task's `L_s·J_c`: faer's product spends more on its set-up than
    /// on the 6k·n multiplications.
    fn times_six / times_six_baseline(l: &[f64], c: &[f64], jac: &mut DMatrixViewMut<'_, f64>) {
        let k = jac.nrows();
        let l = &l[..6 * k];
        let (l0, rest) = l.split_at(k);
        let (l1, rest) = rest.split_at(k);
        let (l2, rest) = rest.split_at(k);
        let (l3, rest) = rest.split_at(k);
        let (l4, l5) = rest.split_at(k);
        for (mut column, cj) in jac.column_iter_mut().zip(c.chunks_exact(6)) {
            let out = &mut column.as_mut_slice()[..k];
            for r in 0..k {
                out[r] = ((((l0[r] * cj[0] + l1[r] * cj[1]) + l2[r] * cj[2]) + l3[r] * cj[3])
                    + l4[r] * cj[4])
                    + l5[r] * cj[5];
            }
        }
    }
}

kernel! {
    fma;
    /// `y ← y + A x` for A (rows×k, column-major with leading dimension `ld` ≥ rows, in `a`),
    /// `x` of length k and `y` of length rows.
    fn add_product / add_product_baseline(a: &[f64], ld: usize, x: &[f64], y: &mut [f64]) {
        axpy_columns(a, ld, x.len(), |k| -x[k], y);
    }
}

kernel! {
    fma;
    /// `y ← y − A x` for A (rows×k, column-major with leading dimension `ld` ≥ rows, in `a`),
    /// `x` of length k and `y` of length rows.
    fn subtract_product / subtract_product_baseline(a: &[f64], ld: usize, x: &[f64], y: &mut [f64]) {
        axpy_columns(a, ld, x.len(), |k| x[k], y);
    }
}

/// Runs `$block::<B>(args…, i)` over the rows `0..$rows` in blocks of B rows held in registers:
/// the largest multiple of four up to 40 rows (ten 256-bit accumulators) that fits, then the
/// rows left one at a time. A level's columns (n = 36 for hrp2c) then take one block instead
/// of three: each block reloads every term of its column.
macro_rules! row_blocks {
    ($rows:expr, $block:ident($($arg:expr),*)) => {{
        let rows = $rows;
        let mut i = 0;
        while i + 4 <= rows {
            let b = ((rows - i) / 4 * 4).min(40);
            match b {
                40 => $block::<40>($($arg,)* i),
                36 => $block::<36>($($arg,)* i),
                32 => $block::<32>($($arg,)* i),
                28 => $block::<28>($($arg,)* i),
                24 => $block::<24>($($arg,)* i),
                20 => $block::<20>($($arg,)* i),
                16 => $block::<16>($($arg,)* i),
                12 => $block::<12>($($arg,)* i),
                8 => $block::<8>($($arg,)* i),
                _ => $block::<4>($($arg,)* i),
            }
            i += b;
        }
        while i < rows {
            $block::<1>($($arg,)* i);
            i += 1;
        }
    }};
}

/// What [`times`] computes from C.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Product {
    /// `out = X T` for the upper-triangular T (cols×cols; its entries below the diagonal are
    /// not read).
    Upper,
    /// `out −= X C`.
    Subtract,
}

kernel! {
    fma;
    /// `out = X T` ([`Product::Upper`]) or `out −= X C` ([`Product::Subtract`]) for X
    /// (rows×depth, column-major with leading dimension rows, in `x`) and C (depth×cols,
    /// column-major, in `c`; depth = cols for T). The rows are independent: each block of rows
    /// of a column of the result is held in registers across all its terms
    /// ([`times_block`]), which are added (or subtracted) in the order of k by fused
    /// multiply-adds.
    fn times / times_baseline(
        x: &[f64],
        rows: usize,
        c: &[f64],
        depth: usize,
        cols: usize,
        kind: Product,
        out: &mut [f64],
    ) {
        row_blocks!(rows, times_block(x, rows, c, depth, cols, kind, out));
    }
}

/// Rows `i0..i0 + B` of [`times`]'s result.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn times_block<const B: usize>(
    x: &[f64],
    rows: usize,
    c: &[f64],
    depth: usize,
    cols: usize,
    kind: Product,
    out: &mut [f64],
    i0: usize,
) {
    for j in 0..cols {
        let cj = &c[j * depth..(j + 1) * depth];
        let o: &mut [f64; B] = (&mut out[j * rows + i0..j * rows + i0 + B])
            .try_into()
            .expect("a block of B rows");
        let mut acc = [0.0; B];
        match kind {
            Product::Upper => {
                for (xk, &s) in x.chunks_exact(rows).zip(&cj[..=j]) {
                    let xk = block::<B>(xk, i0);
                    for t in 0..B {
                        acc[t] = xk[t].mul_add(s, acc[t]);
                    }
                }
            }
            Product::Subtract => {
                acc = *o;
                for (xk, &s) in x.chunks_exact(rows).zip(cj) {
                    let xk = block::<B>(xk, i0);
                    for t in 0..B {
                        acc[t] = (-xk[t]).mul_add(s, acc[t]);
                    }
                }
            }
        }
        *o = acc;
    }
}

/// `x[start..start + B]` as an array.
#[inline(always)]
fn block<const B: usize>(x: &[f64], start: usize) -> &[f64; B] {
    x[start..start + B].try_into().expect("a block of B rows")
}

kernel! {
    fma;
    /// `X ← X L⁻ᵀ` for X (rows×r, column-major in `x`) and the r×r lower-triangular `l`
    /// (column-major; its upper triangle is not read): column j of the result is
    /// `(X_j − Σ_{k<j} L_jk Y_k) / L_jj`, the terms subtracted in the order of k by fused
    /// multiply-adds and the division a product by `1/L_jj`; each block of rows is held in
    /// registers across a column's terms ([`solve_right_block`]).
    fn solve_right_transposed / solve_right_transposed_baseline(
        l: &[f64],
        r: usize,
        x: &mut [f64],
        rows: usize,
    ) {
        row_blocks!(rows, solve_right_block(l, r, x, rows));
    }
}

/// Rows `i0..i0 + B` of [`solve_right_transposed`].
#[inline(always)]
fn solve_right_block<const B: usize>(l: &[f64], r: usize, x: &mut [f64], rows: usize, i0: usize) {
    for j in 0..r {
        let (done, rest) = x.split_at_mut(j * rows);
        let mut acc = *block::<B>(rest, i0);
        for (k, yk) in done.chunks_exact(rows).enumerate() {
            let (yk, s) = (block::<B>(yk, i0), l[j + k * r]);
            for t in 0..B {
                acc[t] = (-yk[t]).mul_add(s, acc[t]);
            }
        }
        let inverse = 1.0 / l[j + j * r];
        for v in &mut acc {
            *v *= inverse;
        }
        x[j * rows + i0..j * rows + i0 + B].copy_from_slice(&acc);
    }
}

kernel! {
    fma;
    /// `out = X C` (rows×cols, column-major) for X (rows×6, column-major with leading
    /// dimension `rows`, in `x`) and C (6×cols, column-major, in `c`): a camera space's
    /// vectors lifted to the velocity space. Each entry sums its six terms in order, as one
    /// product and five fused multiply-adds.
    fn times_six_columns / times_six_columns_baseline(
        x: &[f64],
        rows: usize,
        c: &[f64],
        cols: usize,
        out: &mut [f64],
    ) {
        let (x0, x1, x2) = (&x[..rows], &x[rows..2 * rows], &x[2 * rows..3 * rows]);
        let (x3, x4, x5) = (&x[3 * rows..4 * rows], &x[4 * rows..5 * rows], &x[5 * rows..6 * rows]);
        for (o, cj) in out[..rows * cols].chunks_exact_mut(rows).zip(c.chunks_exact(6)) {
            for i in 0..rows {
                let t = x2[i].mul_add(cj[2], x1[i].mul_add(cj[1], x0[i] * cj[0]));
                o[i] = x5[i].mul_add(cj[5], x4[i].mul_add(cj[4], x3[i].mul_add(cj[3], t)));
            }
        }
    }
}

/// `out = XᵀY` (p×q, column-major) for X (rows×p, column-major with leading dimension `ld`,
/// in `x`) and Y (rows×q, leading dimension `ld`, in `y`). Each entry is a dot product over
/// the rows summed in four lanes (rows ≡ l mod 4 in lane l), the lanes added as
/// `(s₀ + s₂) + (s₁ + s₃)`, then the rows left over in order, each term a fused multiply-add;
/// four entries of a column of the result at a time, so that sixteen partial sums are
/// independent. The AVX2 + FMA build (explicit 256-bit fused multiply-adds) and the baseline
/// build (`mul_add`) run these same operations in the same order, so they agree bit for bit
/// (tested). faer's general product
/// spends more time setting up than computing at these sizes (a Gram matrix of 15 rows of
/// length 36: faer ≈ 0.87 µs).
pub(super) fn tr_product(
    x: &[f64],
    p: usize,
    y: &[f64],
    q: usize,
    rows: usize,
    ld: usize,
    out: &mut [f64],
) {
    let mut j = 0;
    while j + 2 <= q {
        let (y0, y1) = (
            &y[j * ld..j * ld + rows],
            &y[(j + 1) * ld..(j + 1) * ld + rows],
        );
        let (o0, o1) = out[j * p..(j + 2) * p].split_at_mut(p);
        dots2(x, ld, 0..p, [y0, y1], 1.0, [o0, o1]);
        j += 2;
    }
    if j < q {
        let yj = &y[j * ld..j * ld + rows];
        dots(x, ld, 0..p, yj, 1.0, &mut out[j * p..(j + 1) * p]);
    }
}

/// The lower triangle of `out = s·XᵀX` (p×p, column-major; computed as [`tr_product`] does)
/// for X (rows×p, leading dimension `ld`, in `x`). The strict upper triangle is left undefined
/// (some of its entries are written): the factorisations read the lower triangle only, and a
/// caller that needs the whole symmetric matrix calls [`mirror`].
pub(super) fn gram(x: &[f64], p: usize, rows: usize, ld: usize, s: f64, out: &mut [f64]) {
    // Columns j and j + 1 together over rows j… (entry (j, j + 1) of the upper triangle is
    // computed too, then overwritten by its mirror, the same number).
    let mut j = 0;
    while j + 2 <= p {
        let (x0, x1) = (
            &x[j * ld..j * ld + rows],
            &x[(j + 1) * ld..(j + 1) * ld + rows],
        );
        let (o0, o1) = out[j * p..(j + 2) * p].split_at_mut(p);
        dots2(x, ld, j..p, [x0, x1], s, [o0, o1]);
        j += 2;
    }
    if j < p {
        let xj = &x[j * ld..j * ld + rows];
        dots(x, ld, j..p, xj, s, &mut out[j * p..(j + 1) * p]);
    }
}

/// Copies the lower triangle of the p×p column-major `m` onto its strict upper triangle (the
/// whole symmetric matrix from the lower triangle [`gram`] fills).
pub(super) fn mirror(m: &mut [f64], p: usize) {
    for j in 0..p {
        for i in j + 1..p {
            m[j + i * p] = m[i + j * p];
        }
    }
}

/// `out[i] = s·(X_i · y)` for the columns `X_i = x[i·ld..i·ld + y.len()]`, i in `range`
/// (summed as [`tr_product`] documents), dispatched at run time to the AVX2 + FMA build.
fn dots(x: &[f64], ld: usize, range: std::ops::Range<usize>, y: &[f64], s: f64, out: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: the CPU supports AVX2 and FMA, checked just above.
            unsafe { dots_avx2(x, ld, range, y, s, out) };
            return;
        }
    }
    dots_baseline(x, ld, range, y, s, out);
}

/// [`dots`] for the baseline target: the AVX2 build's operations lane by lane.
fn dots_baseline(
    x: &[f64],
    ld: usize,
    range: std::ops::Range<usize>,
    y: &[f64],
    s: f64,
    out: &mut [f64],
) {
    let rows = y.len();
    let body = rows - rows % 4;
    for i in range {
        let c = &x[i * ld..i * ld + rows];
        let mut acc = [0.0; 4];
        for (a, b) in c[..body].chunks_exact(4).zip(y[..body].chunks_exact(4)) {
            for l in 0..4 {
                acc[l] = a[l].mul_add(b[l], acc[l]);
            }
        }
        let mut total = (acc[0] + acc[2]) + (acc[1] + acc[3]);
        for (a, b) in c[body..].iter().zip(&y[body..]) {
            total = a.mul_add(*b, total);
        }
        out[i] = s * total;
    }
}

/// [`dots`] for two vectors `y[0]`, `y[1]` (of the same length) into `out[0]`, `out[1]`: the
/// same sums, two columns of the result per pass over X (the AVX2 build shares each load of
/// X between both).
fn dots2(
    x: &[f64],
    ld: usize,
    range: std::ops::Range<usize>,
    y: [&[f64]; 2],
    s: f64,
    out: [&mut [f64]; 2],
) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: the CPU supports AVX2 and FMA, checked just above.
            unsafe { dots2_avx2(x, ld, range, y, s, out) };
            return;
        }
    }
    let [o0, o1] = out;
    dots_baseline(x, ld, range.clone(), y[0], s, o0);
    dots_baseline(x, ld, range, y[1], s, o1);
}

/// [`dots2`] with 256-bit vectors: four columns of X against both vectors per pass (eight
/// accumulators), the four sums of each vector reduced together in the order of
/// [`dots_baseline`] (`(s₀ + s₂) + (s₁ + s₃)`, then the leftover rows in order).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn dots2_avx2(
    x: &[f64],
    ld: usize,
    range: std::ops::Range<usize>,
    y: [&[f64]; 2],
    s: f64,
    out: [&mut [f64]; 2],
) {
    use std::arch::x86_64::{
        __m256d, _mm_add_pd, _mm_add_sd, _mm_cvtsd_f64, _mm_unpackhi_pd, _mm256_add_pd,
        _mm256_castpd256_pd128, _mm256_extractf128_pd, _mm256_fmadd_pd, _mm256_hadd_pd,
        _mm256_loadu_pd, _mm256_mul_pd, _mm256_permute2f128_pd, _mm256_permute4x64_pd,
        _mm256_set_pd, _mm256_set1_pd, _mm256_setzero_pd, _mm256_storeu_pd,
    };
    let rows = y[0].len();
    assert_eq!(y[1].len(), rows);
    let body = rows - rows % 4;
    let [o0, o1] = out;
    if range.is_empty() {
        return;
    }
    // Every column read lies inside x, every entry written inside out.
    assert!((range.end - 1) * ld + rows <= x.len());
    assert!(range.end <= o0.len() && range.end <= o1.len());
    let (xp, y0, y1) = (x.as_ptr(), y[0].as_ptr(), y[1].as_ptr());
    let sv = _mm256_set1_pd(s);
    // The totals of four accumulators (lanes: that column's four partial sums) as one vector,
    // the leftover rows added in order.
    let finish = |a: [__m256d; 4], c: [usize; 4], yp: *const f64| -> __m256d {
        // v = (a₀[0] + a₀[2], a₀[1] + a₀[3], a₁[0] + a₁[2], a₁[1] + a₁[3]), w the same for a₂, a₃;
        // hadd(v, w) = (t₀, t₂, t₁, t₃), permuted to (t₀, t₁, t₂, t₃).
        let v = _mm256_add_pd(
            _mm256_permute2f128_pd::<0x20>(a[0], a[1]),
            _mm256_permute2f128_pd::<0x31>(a[0], a[1]),
        );
        let w = _mm256_add_pd(
            _mm256_permute2f128_pd::<0x20>(a[2], a[3]),
            _mm256_permute2f128_pd::<0x31>(a[2], a[3]),
        );
        let mut total = _mm256_permute4x64_pd::<0b11_01_10_00>(_mm256_hadd_pd(v, w));
        for r in body..rows {
            // SAFETY: columns c < range.end at rows < `rows` (the assertion), y[r] for r < rows.
            unsafe {
                let xs = _mm256_set_pd(
                    *xp.add(c[3] + r),
                    *xp.add(c[2] + r),
                    *xp.add(c[1] + r),
                    *xp.add(c[0] + r),
                );
                total = _mm256_fmadd_pd(xs, _mm256_set1_pd(*yp.add(r)), total);
            }
        }
        _mm256_mul_pd(sv, total)
    };
    let mut i = range.start;
    while i + 4 <= range.end {
        let c = [i * ld, (i + 1) * ld, (i + 2) * ld, (i + 3) * ld];
        let mut a = [_mm256_setzero_pd(); 4];
        let mut b = [_mm256_setzero_pd(); 4];
        let mut r = 0;
        while r < body {
            // SAFETY: as above (r + 4 ≤ body ≤ rows).
            unsafe {
                let (u, v) = (_mm256_loadu_pd(y0.add(r)), _mm256_loadu_pd(y1.add(r)));
                for k in 0..4 {
                    let xk = _mm256_loadu_pd(xp.add(c[k] + r));
                    a[k] = _mm256_fmadd_pd(xk, u, a[k]);
                    b[k] = _mm256_fmadd_pd(xk, v, b[k]);
                }
            }
            r += 4;
        }
        let (t0, t1) = (finish(a, c, y0), finish(b, c, y1));
        // SAFETY: i + 4 ≤ range.end ≤ the lengths of o0 and o1.
        unsafe {
            _mm256_storeu_pd(o0.as_mut_ptr().add(i), t0);
            _mm256_storeu_pd(o1.as_mut_ptr().add(i), t1);
        }
        i += 4;
    }
    // The last columns (fewer than four) one at a time against both vectors, each total as
    // `dots_avx2` forms it: (s₀ + s₂) + (s₁ + s₃), then the leftover rows in order.
    let single = |acc: __m256d, c: usize, yp: *const f64| -> f64 {
        let (lo, hi) = (_mm256_castpd256_pd128(acc), _mm256_extractf128_pd::<1>(acc));
        let pair = _mm_add_pd(lo, hi);
        let mut total = _mm_cvtsd_f64(_mm_add_sd(pair, _mm_unpackhi_pd(pair, pair)));
        for r in body..rows {
            // SAFETY: as above (r < rows).
            total = unsafe { (*xp.add(c + r)).mul_add(*yp.add(r), total) };
        }
        total
    };
    while i < range.end {
        let c = i * ld;
        let (mut a, mut b) = (_mm256_setzero_pd(), _mm256_setzero_pd());
        let mut r = 0;
        while r < body {
            // SAFETY: as above (r + 4 ≤ body ≤ rows).
            unsafe {
                let xk = _mm256_loadu_pd(xp.add(c + r));
                a = _mm256_fmadd_pd(xk, _mm256_loadu_pd(y0.add(r)), a);
                b = _mm256_fmadd_pd(xk, _mm256_loadu_pd(y1.add(r)), b);
            }
            r += 4;
        }
        o0[i] = s * single(a, c, y0);
        o1[i] = s * single(b, c, y1);
        i += 1;
    }
}

/// [`dots`] with 256-bit vectors: four columns of X against y per pass (four accumulators).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn dots_avx2(
    x: &[f64],
    ld: usize,
    range: std::ops::Range<usize>,
    y: &[f64],
    s: f64,
    out: &mut [f64],
) {
    use std::arch::x86_64::{
        __m256d, _mm_add_pd, _mm_add_sd, _mm_cvtsd_f64, _mm_unpackhi_pd, _mm256_castpd256_pd128,
        _mm256_extractf128_pd, _mm256_fmadd_pd, _mm256_loadu_pd, _mm256_setzero_pd,
    };
    let rows = y.len();
    let body = rows - rows % 4;
    if range.is_empty() {
        return;
    }
    // Every column read lies inside x, every entry written inside out.
    assert!((range.end - 1) * ld + rows <= x.len() && range.end <= out.len());
    let (xp, yp) = (x.as_ptr(), y.as_ptr());
    // SAFETY (every block below): the reads are of columns i < range.end at rows < `rows`,
    // inside x by the assertion, and of y[..rows].
    let finish = |acc: __m256d, c: usize| -> f64 {
        let (lo, hi) = (_mm256_castpd256_pd128(acc), _mm256_extractf128_pd::<1>(acc));
        let pair = _mm_add_pd(lo, hi);
        // (s₀ + s₂) + (s₁ + s₃), then the leftover rows in order.
        let mut total = _mm_cvtsd_f64(_mm_add_sd(pair, _mm_unpackhi_pd(pair, pair)));
        for r in body..rows {
            // SAFETY: as above (r < rows).
            total = unsafe { (*xp.add(c + r)).mul_add(*yp.add(r), total) };
        }
        total
    };
    let mut i = range.start;
    while i + 4 <= range.end {
        let c = [i * ld, (i + 1) * ld, (i + 2) * ld, (i + 3) * ld];
        let (mut a0, mut a1, mut a2, mut a3) = (
            _mm256_setzero_pd(),
            _mm256_setzero_pd(),
            _mm256_setzero_pd(),
            _mm256_setzero_pd(),
        );
        let mut r = 0;
        while r < body {
            unsafe {
                let b = _mm256_loadu_pd(yp.add(r));
                a0 = _mm256_fmadd_pd(_mm256_loadu_pd(xp.add(c[0] + r)), b, a0);
                a1 = _mm256_fmadd_pd(_mm256_loadu_pd(xp.add(c[1] + r)), b, a1);
                a2 = _mm256_fmadd_pd(_mm256_loadu_pd(xp.add(c[2] + r)), b, a2);
                a3 = _mm256_fmadd_pd(_mm256_loadu_pd(xp.add(c[3] + r)), b, a3);
            }
            r += 4;
        }
        out[i] = s * finish(a0, c[0]);
        out[i + 1] = s * finish(a1, c[1]);
        out[i + 2] = s * finish(a2, c[2]);
        out[i + 3] = s * finish(a3, c[3]);
        i += 4;
    }
    while i < range.end {
        let c = i * ld;
        let mut acc = _mm256_setzero_pd();
        let mut r = 0;
        while r < body {
            unsafe {
                let b = _mm256_loadu_pd(yp.add(r));
                acc = _mm256_fmadd_pd(_mm256_loadu_pd(xp.add(c + r)), b, acc);
            }
            r += 4;
        }
        out[i] = s * finish(acc, c);
        i += 1;
    }
}

/// `y ← y − Σ_{k<count} s(k) A_k` for the columns `A_k = a[k·ld..k·ld + y.len()]`, four
/// columns per pass over `y` (one load and store of `y` per four columns); inlined into the
/// kernels that call it.
#[inline(always)]
fn axpy_columns(a: &[f64], ld: usize, count: usize, s: impl Fn(usize) -> f64, y: &mut [f64]) {
    let rows = y.len();
    let mut k = 0;
    while k + 4 <= count {
        let (s0, s1, s2, s3) = (s(k), s(k + 1), s(k + 2), s(k + 3));
        let c0 = &a[k * ld..k * ld + rows];
        let c1 = &a[(k + 1) * ld..(k + 1) * ld + rows];
        let c2 = &a[(k + 2) * ld..(k + 2) * ld + rows];
        let c3 = &a[(k + 3) * ld..(k + 3) * ld + rows];
        for i in 0..rows {
            y[i] -= four_terms([s0, s1, s2, s3], [c0[i], c1[i], c2[i], c3[i]]);
        }
        k += 4;
    }
    while k < count {
        let sk = s(k);
        for (t, c) in y.iter_mut().zip(&a[k * ld..k * ld + rows]) {
            *t = (-sk).mul_add(*c, *t);
        }
        k += 1;
    }
}

/// `s₀c₀ + s₁c₁ + s₂c₂ + s₃c₃` as one product and three fused multiply-adds, in the order of
/// k: the four terms of a column update in [`axpy_columns`], [`cholesky_column`] and
/// [`inverse_column`] (the kernels that call it are compiled with FMA).
#[inline(always)]
fn four_terms(s: [f64; 4], c: [f64; 4]) -> f64 {
    s[3].mul_add(c[3], s[2].mul_add(c[2], s[1].mul_add(c[1], s[0] * c[0])))
}

/// `x · y` with four independent accumulators (a single running sum is bound by the latency of
/// floating-point addition); inlined into the kernels that call it.
#[inline(always)]
pub(super) fn dot(x: &[f64], y: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (xc, yc) = (x.chunks_exact(4), y.chunks_exact(4));
    let tail: f64 = xc
        .remainder()
        .iter()
        .zip(yc.remainder())
        .map(|(a, b)| a * b)
        .sum();
    for (a, b) in xc.zip(yc) {
        for k in 0..4 {
            acc[k] += a[k] * b[k];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

#[cfg(test)]
mod tests {
    //! Each kernel against nalgebra's own factorisation and solves on random matrices.

    use super::*;
    use nalgebra::DMatrix;

    /// A deterministic random n×n symmetric positive definite matrix `BBᵀ + 0.1 I`.
    fn spd(n: usize, seed: u64) -> DMatrix<f64> {
        let mut state = seed;
        let b = DMatrix::from_fn(n, n, |_, _| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        });
        &b * b.transpose() + DMatrix::identity(n, n) * 0.1
    }

    #[test]
    fn cholesky_and_solves_match_nalgebra() {
        for (n, seed) in [(1, 1), (3, 2), (6, 3), (15, 4), (30, 5), (37, 6)] {
            let m = spd(n, seed);
            let expected = m.clone().cholesky().unwrap().l();
            let mut factor = m.as_slice().to_vec();
            cholesky(&mut factor, n).unwrap();
            let l = DMatrix::from_column_slice(n, n, &factor).lower_triangle();
            assert!((&l - &expected).amax() < 1e-12 * expected.amax(), "n = {n}");
            // The strict upper triangle is left as it was.
            for j in 0..n {
                for i in 0..j {
                    assert_eq!(factor[i + j * n], m[(i, j)]);
                }
            }
            let b: Vec<f64> = (0..n).map(|i| (i as f64 + 1.0).sin()).collect();
            let mut y = b.clone();
            solve_lower(&factor, n, &mut y);
            let y_expected = expected.solve_lower_triangular(&DMatrix::from_column_slice(n, 1, &b));
            let y_expected = y_expected.unwrap();
            let mut x = y.clone();
            solve_lower_transposed(&factor, n, &mut x);
            let x_expected = m
                .clone()
                .cholesky()
                .unwrap()
                .solve(&DMatrix::from_column_slice(n, 1, &b));
            for i in 0..n {
                assert!(
                    (y[i] - y_expected[i]).abs() < 1e-10 * y_expected.amax(),
                    "n = {n}"
                );
                assert!(
                    (x[i] - x_expected[i]).abs() < 1e-10 * x_expected.amax(),
                    "n = {n}"
                );
            }
            let inverse = expected.clone().try_inverse().unwrap();
            let mut scratch = vec![0.0; n * n];
            let norm2 = inverse_norm2(&factor, n, &mut scratch);
            let expected_norm2 = inverse.norm_squared();
            assert!(
                (norm2 - expected_norm2).abs() < 1e-10 * expected_norm2,
                "n = {n}"
            );
        }
    }

    #[test]
    fn the_avx2_and_baseline_builds_agree_bit_for_bit() {
        // On a CPU without AVX2 both calls run the baseline build and agree trivially.
        for (n, seed) in [(3, 21), (15, 22), (30, 23)] {
            let m = spd(n, seed);
            let (mut fast, mut slow) = (m.as_slice().to_vec(), m.as_slice().to_vec());
            cholesky(&mut fast, n).unwrap();
            cholesky_baseline(&mut slow, n).unwrap();
            assert_eq!(fast, slow, "cholesky, n = {n}");
            let b: Vec<f64> = (0..n).map(|i| (0.7 * i as f64).cos()).collect();
            let (mut x, mut y) = (b.clone(), b.clone());
            solve_lower(&fast, n, &mut x);
            solve_lower_baseline(&fast, n, &mut y);
            assert_eq!(x, y, "solve_lower, n = {n}");
            solve_lower_transposed(&fast, n, &mut x);
            solve_lower_transposed_baseline(&fast, n, &mut y);
            assert_eq!(x, y, "solve_lower_transposed, n = {n}");
            let (mut s1, mut s2) = (vec![0.0; n * n], vec![0.0; n * n]);
            let norms = (
                inverse_norm2(&fast, n, &mut s1),
                inverse_norm2_baseline(&fast, n, &mut s2),
            );
            assert_eq!(
                norms.0.to_bits(),
                norms.1.to_bits(),
                "inverse_norm2, n = {n}"
            );
            assert_eq!(s1, s2, "L⁻ᵀ, n = {n}");
            let (mut p1, mut p2) = (b.clone(), b.clone());
            add_product(m.as_slice(), n, &b, &mut p1);
            add_product_baseline(m.as_slice(), n, &b, &mut p2);
            assert_eq!(p1, p2, "add_product, n = {n}");
            subtract_product(m.as_slice(), n, &b, &mut p1);
            subtract_product_baseline(m.as_slice(), n, &b, &mut p2);
            assert_eq!(p1, p2, "subtract_product, n = {n}");
        }
    }

    #[test]
    fn transpose_and_residuals_match_their_definition_and_baseline_build() {
        for (m, n) in [
            (15, 36),
            (16, 36),
            (4, 37),
            (8, 8),
            (4, 7),
            (5, 3),
            (1, 9),
            (7, 38),
        ] {
            let jac: Vec<f64> = (0..m * n).map(|i| (0.37 * i as f64).sin()).collect();
            let (mut fast, mut slow) = (vec![0.0; n * m], vec![0.0; n * m]);
            transpose(&jac, m, n, &mut fast);
            transpose_baseline(&jac, m, n, &mut slow);
            assert_eq!(fast, slow, "transpose {m}×{n}");
            for r in 0..m {
                for c in 0..n {
                    assert_eq!(fast[r * n + c], jac[c * m + r], "transpose {m}×{n}");
                }
            }
            let qdot: Vec<f64> = (0..n).map(|i| (0.11 * i as f64).cos()).collect();
            let error: Vec<f64> = (0..m).map(|i| 0.1 * i as f64 - 0.3).collect();
            let active: Vec<usize> = (0..m).filter(|r| r % 3 != 1).collect();
            let (mut r1, mut r2) = (vec![0.0; m], vec![0.0; m]);
            let s1 = scales_and_residuals(&fast, n, &active, &qdot, 2.0, &error, &mut r1);
            let s2 = scales_and_residuals_baseline(&fast, n, &active, &qdot, 2.0, &error, &mut r2);
            assert_eq!(
                (s1.to_bits(), &r1),
                (s2.to_bits(), &r2),
                "residuals {m}×{n}"
            );
            let mut scale = 0.0_f64;
            for (k, &r) in active.iter().enumerate() {
                let row = &fast[r * n..(r + 1) * n];
                let jq: f64 = row.iter().zip(&qdot).map(|(a, b)| a * b).sum();
                scale = scale.max(row.iter().map(|x| x * x).sum());
                assert!((r1[k] - (-2.0 * error[r] - jq)).abs() < 1e-13);
            }
            assert!((s1 - scale).abs() < 1e-13 * scale.max(1.0));
        }
    }

    #[test]
    fn times_six_matches_nalgebra_and_its_baseline_build() {
        for (k, n) in [(2, 36), (16, 36), (5, 3), (1, 1)] {
            let l = DMatrix::from_fn(k, 6, |i, j| ((i * 6 + j) as f64 * 0.23).sin());
            let c = DMatrix::from_fn(6, n, |i, j| ((i + 7 * j) as f64 * 0.19).cos());
            let expected = &l * &c;
            // Inside a taller matrix, as a task's rows of a level.
            let (mut fast, mut slow) = (DMatrix::zeros(k + 3, n), DMatrix::zeros(k + 3, n));
            times_six(l.as_slice(), c.as_slice(), &mut fast.rows_mut(1, k));
            times_six_baseline(l.as_slice(), c.as_slice(), &mut slow.rows_mut(1, k));
            assert_eq!(fast, slow, "both builds, {k}×{n}");
            assert!((fast.rows(1, k) - &expected).amax() < 1e-14, "{k}×{n}");
            assert_eq!(fast.row(0).amax(), 0.0);
            assert_eq!(fast.rows(k + 1, 2).amax(), 0.0);
        }
    }

    #[test]
    fn times_six_columns_matches_nalgebra_and_its_baseline_build() {
        for (rows, cols) in [(36, 6), (36, 1), (37, 4), (3, 2)] {
            let x = DMatrix::from_fn(rows, 6, |i, j| ((i * 6 + j) as f64 * 0.31).sin());
            let c = DMatrix::from_fn(6, cols, |i, j| ((i + 5 * j) as f64 * 0.17).cos());
            let expected = &x * &c;
            let (mut fast, mut slow) = (vec![0.0; rows * cols], vec![1.0; rows * cols]);
            times_six_columns(x.as_slice(), rows, c.as_slice(), cols, &mut fast);
            times_six_columns_baseline(x.as_slice(), rows, c.as_slice(), cols, &mut slow);
            assert_eq!(bits(&fast), bits(&slow), "both builds, {rows}×{cols}");
            let got = DMatrix::from_column_slice(rows, cols, &fast);
            assert!((got - &expected).amax() < 1e-14, "{rows}×{cols}");
        }
    }

    #[test]
    fn block_products_and_right_solves_match_nalgebra_and_their_baseline_build() {
        // Row counts that exercise the blocks of 4 to 40 rows, the single rows left over, and
        // several blocks in one column (83 = 40 + 40 + 3).
        for (rows, r, q) in [
            (36, 15, 6),
            (36, 6, 15),
            (37, 4, 1),
            (3, 2, 3),
            (16, 1, 2),
            (21, 9, 9),
            (30, 7, 2),
            (45, 5, 3),
            (83, 3, 2),
        ] {
            let x = DMatrix::from_fn(rows, r, |i, j| ((i * 7 + j * 3) as f64 * 0.31).sin());
            // Upper-triangular T with garbage below the diagonal, which must not be read.
            let t = DMatrix::from_fn(r, r, |i, j| {
                if i <= j {
                    ((i + 5 * j) as f64 * 0.17).cos()
                } else {
                    f64::NAN
                }
            });
            let expected = &x * t.upper_triangle();
            let (mut fast, mut slow) = (vec![f64::NAN; rows * r], vec![0.0; rows * r]);
            times(
                x.as_slice(),
                rows,
                t.as_slice(),
                r,
                r,
                Product::Upper,
                &mut fast,
            );
            times_baseline(
                x.as_slice(),
                rows,
                t.as_slice(),
                r,
                r,
                Product::Upper,
                &mut slow,
            );
            assert_eq!(bits(&fast), bits(&slow), "X·T, both builds, {rows}×{r}");
            let got = DMatrix::from_column_slice(rows, r, &fast);
            assert!((got - &expected).amax() < 1e-14, "X·T, {rows}×{r}");

            let c = DMatrix::from_fn(r, q, |i, j| ((i * 3 + 2 * j) as f64 * 0.23).sin());
            let y = DMatrix::from_fn(rows, q, |i, j| ((i + j) as f64 * 0.11).cos());
            let expected = &y - &x * &c;
            let (mut fast, mut slow) = (y.as_slice().to_vec(), y.as_slice().to_vec());
            times(
                x.as_slice(),
                rows,
                c.as_slice(),
                r,
                q,
                Product::Subtract,
                &mut fast,
            );
            times_baseline(
                x.as_slice(),
                rows,
                c.as_slice(),
                r,
                q,
                Product::Subtract,
                &mut slow,
            );
            assert_eq!(
                bits(&fast),
                bits(&slow),
                "Y − X·C, both builds, {rows}×{r}·{q}"
            );
            let got = DMatrix::from_column_slice(rows, q, &fast);
            assert!((got - &expected).amax() < 1e-14, "Y − X·C, {rows}×{r}·{q}");

            // X L⁻ᵀ with NaNs in L's strict upper triangle (not read).
            let mut l = spd(r, 40 + r as u64).cholesky().unwrap().l();
            for j in 0..r {
                for i in 0..j {
                    l[(i, j)] = f64::NAN;
                }
            }
            let expected = &x * l.lower_triangle().transpose().try_inverse().unwrap();
            let (mut fast, mut slow) = (x.as_slice().to_vec(), x.as_slice().to_vec());
            solve_right_transposed(l.as_slice(), r, &mut fast, rows);
            solve_right_transposed_baseline(l.as_slice(), r, &mut slow, rows);
            assert_eq!(bits(&fast), bits(&slow), "X L⁻ᵀ, both builds, {rows}×{r}");
            let got = DMatrix::from_column_slice(rows, r, &fast);
            assert!(
                (got - &expected).amax() < 1e-11 * expected.amax(),
                "X L⁻ᵀ, {rows}×{r}"
            );
        }
    }

    /// The bits of a slice's entries.
    fn bits(x: &[f64]) -> Vec<u64> {
        x.iter().map(|v| v.to_bits()).collect()
    }

    #[test]
    fn the_small_paths_agree_with_the_general_loops_bit_for_bit() {
        // Every n of the fixed-size paths and a few past them: a positive definite matrix, then
        // one whose pivot c is zero or NaN (an error at column c), each with a strict upper
        // triangle of NaNs and infinities that must stay as it is.
        for n in 1..=20 {
            let spd = spd(n, 100 + n as u64);
            let mut cases = vec![(spd.as_slice().to_vec(), None)];
            for c in 0..n {
                for bad in [0.0, f64::NAN] {
                    let mut m = spd.as_slice().to_vec();
                    m[c + c * n] = bad;
                    cases.push((m, Some(c)));
                }
            }
            for (mut m, error) in cases {
                for j in 0..n {
                    for i in 0..j {
                        m[i + j * n] = [f64::NAN, f64::INFINITY, -0.0][(i + j) % 3];
                    }
                }
                let (mut fast, mut base, mut slow) = (m.clone(), m.clone(), m.clone());
                let result = cholesky(&mut fast, n);
                assert_eq!(result, cholesky_baseline(&mut base, n), "n = {n}");
                assert_eq!(result, cholesky_general(&mut slow, n), "n = {n}");
                assert_eq!(result.is_err(), error.is_some(), "n = {n}");
                assert_eq!(bits(&fast), bits(&slow), "cholesky, n = {n}, {error:?}");
                assert_eq!(bits(&base), bits(&slow), "cholesky, n = {n}, {error:?}");
                if let Some(c) = error {
                    // The error at column c: the columns after it as they were.
                    assert_eq!(bits(&fast[(c + 1) * n..]), bits(&m[(c + 1) * n..]));
                    continue;
                }
                // ‖L⁻¹‖²_F of the factor, then of factors with a zero, negative or NaN diagonal
                // entry; the scratch longer than n², its tail untouched.
                let mut factors = vec![fast.clone()];
                for (c, bad) in [(0, 0.0), (n / 2, -0.5), (n - 1, f64::NAN), (n / 3, 0.0)] {
                    let mut l = fast.clone();
                    l[c + c * n] = bad;
                    factors.push(l);
                }
                for l in factors {
                    let mut scratch = [vec![7.0; n * n + 3], vec![7.0; n * n + 3], vec![]];
                    scratch[2] = scratch[0].clone();
                    let norms = [
                        inverse_norm2(&l, n, &mut scratch[0]),
                        inverse_norm2_baseline(&l, n, &mut scratch[1]),
                        inverse_norm2_general(&l, n, &mut scratch[2]),
                    ];
                    for k in 0..2 {
                        assert_eq!(norms[k].to_bits(), norms[2].to_bits(), "‖L⁻¹‖², n = {n}");
                        assert_eq!(bits(&scratch[k]), bits(&scratch[2]), "L⁻ᵀ, n = {n}");
                    }
                    assert_eq!(scratch[0][n * n..], [7.0; 3]);
                }
            }
        }
    }

    #[test]
    fn not_positive_definite_is_an_error() {
        let mut m = spd(5, 9).as_slice().to_vec();
        m[2 + 2 * 5] = -1.0;
        assert_eq!(cholesky(&mut m, 5), Err(()));
        let mut m = spd(4, 10).as_slice().to_vec();
        m[0] = f64::NAN;
        assert_eq!(cholesky(&mut m, 4), Err(()));
    }

    #[test]
    fn right_solve_and_product_match_nalgebra() {
        let (rows, r) = (36, 15);
        let l = spd(r, 11).cholesky().unwrap().l();
        let x = DMatrix::from_fn(rows, r, |i, j| ((i * 7 + j * 3) as f64).cos());
        let expected = &x * l.transpose().try_inverse().unwrap();
        let mut got = x.as_slice().to_vec();
        solve_right_transposed(l.as_slice(), r, &mut got, rows);
        let got = DMatrix::from_column_slice(rows, r, &got);
        assert!((&got - &expected).amax() < 1e-10 * expected.amax());

        let a = DMatrix::from_fn(rows + 4, 7, |i, j| ((i + 2 * j) as f64).sin());
        let v: Vec<f64> = (0..7).map(|k| 0.3 * k as f64 - 1.0).collect();
        let (mut y, mut z) = (vec![1.0; rows], vec![1.0; rows]);
        subtract_product(a.as_slice(), rows + 4, &v, &mut y);
        add_product(a.as_slice(), rows + 4, &v, &mut z);
        for i in 0..rows {
            let product = (0..7).map(|k| a[(i, k)] * v[k]).sum::<f64>();
            assert!((y[i] - (1.0 - product)).abs() < 1e-13);
            assert!((z[i] - (1.0 + product)).abs() < 1e-13);
        }
    }

    #[test]
    fn products_match_nalgebra_and_their_baseline_build() {
        for (rows, p, q, ld) in [
            (36, 15, 15, 36),
            (36, 8, 3, 40),
            (15, 7, 1, 15),
            (3, 5, 2, 3),
            (24, 6, 6, 24),
            (23, 9, 5, 23),
            (36, 17, 8, 36),
            (1, 4, 3, 2),
        ] {
            let x = DMatrix::from_fn(ld, p, |i, j| ((i * 7 + j * 3) as f64 * 0.31).sin());
            let y = DMatrix::from_fn(ld, q, |i, j| ((i * 5 + j * 11) as f64 * 0.17).cos());
            let expected = x.rows(0, rows).transpose() * y.rows(0, rows);
            let mut got = vec![0.0; p * q];
            tr_product(x.as_slice(), p, y.as_slice(), q, rows, ld, &mut got);
            let got = DMatrix::from_column_slice(p, q, &got);
            assert!((&got - &expected).amax() < 1e-13, "{rows}×{p}ᵀ·{q}");
            let mut g = vec![0.0; p * p];
            gram(x.as_slice(), p, rows, ld, 1.0, &mut g);
            mirror(&mut g, p);
            let xr = x.rows(0, rows);
            let g_expected = xr.transpose() * xr;
            let g = DMatrix::from_column_slice(p, p, &g);
            assert!((&g - &g_expected).amax() < 1e-13, "gram {rows}×{p}");
            assert_eq!(g, g.transpose(), "gram {rows}×{p} is exactly symmetric");
            // Both builds, bit for bit (on a CPU without AVX2 both calls run the baseline).
            let (mut fast, mut slow) = (vec![0.0; p], vec![0.0; p]);
            let y0 = &y.as_slice()[..rows];
            dots(x.as_slice(), ld, 0..p, y0, 1.5, &mut fast);
            dots_baseline(x.as_slice(), ld, 0..p, y0, 1.5, &mut slow);
            assert_eq!(fast, slow, "dots, {rows}×{p}");
            // The two-column products and Gram matrix, bit for bit as one column at a time by
            // the baseline build.
            let mut slow = vec![0.0; p * q];
            for (j, o) in slow.chunks_exact_mut(p).enumerate() {
                dots_baseline(
                    x.as_slice(),
                    ld,
                    0..p,
                    &y.as_slice()[j * ld..j * ld + rows],
                    1.0,
                    o,
                );
            }
            assert_eq!(got.as_slice(), &slow[..], "tr_product, {rows}×{p}ᵀ·{q}");
            let mut slow = vec![0.0; p * p];
            for j in 0..p {
                let xj = &x.as_slice()[j * ld..j * ld + rows];
                dots_baseline(
                    x.as_slice(),
                    ld,
                    j..p,
                    xj,
                    1.0,
                    &mut slow[j * p..(j + 1) * p],
                );
            }
            for j in 0..p {
                for i in j..p {
                    assert_eq!(
                        g[(i, j)].to_bits(),
                        slow[i + j * p].to_bits(),
                        "gram {rows}×{p}"
                    );
                }
            }
        }
    }
}
