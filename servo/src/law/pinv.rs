//! `L⁺e` for an m×6 matrix without allocating: Householder QR of L in place, then, when the 6×6
//! triangular factor R is certified well-conditioned, a triangular solve; otherwise the SVD of
//! R (stack-allocated).

use nalgebra::{Matrix6, Vector6};

/// Relative threshold on singular values, as ViSP's `vpServo` (`σ ≤ 1e-6 σ_max` counts as 0).
pub const SINGULAR_THRESHOLD: f64 = 1e-6;

/// Returns `L⁺ e` for `l` (m×6, column-major, overwritten by its QR factorisation) and `e`
/// (length m, overwritten by `Qᵀe`). `L = Q [R; 0]`, so `L⁺ = [R⁺ 0] Qᵀ`, and `R⁺` comes from
/// the SVD of R with the singular values below `SINGULAR_THRESHOLD · σ_max` dropped.
pub fn pinv_apply(l: &mut [f64], e: &mut [f64]) -> Vector6<f64> {
    let m = e.len();
    debug_assert_eq!(l.len(), 6 * m);
    // The usual sizes (4 and 8 points) with m a constant: the same operations as for any other
    // m (the same numbers bit for bit), with the loops' trip counts known to the compiler.
    match m {
        8 => householder(l, e, 8),
        16 => householder(l, e, 16),
        _ => householder(l, e, m),
    }
    solve_triangular(l, e, m)
}

/// Householder QR of `l` (m×6, column-major) in place, with `e ← Qᵀe`; R in the upper
/// triangle, each reflector's α on the diagonal. Inlined so that a constant `m` specialises
/// it.
#[inline(always)]
fn householder(l: &mut [f64], e: &mut [f64], m: usize) {
    let (l, e) = (&mut l[..6 * m], &mut e[..m]);
    let steps = m.min(6);
    for k in 0..steps {
        let (head, tail) = l.split_at_mut((k + 1) * m);
        let col = &mut head[k * m..];
        let norm = col[k..].iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm == 0.0 {
            continue;
        }
        // v = x − α e₁ with α = −sign(x₀)‖x‖ (no cancellation), stored in col[k..].
        let alpha = if col[k] > 0.0 { -norm } else { norm };
        col[k] -= alpha;
        // ‖v‖² = ‖x‖² − 2αx₀ + α² = −2α·v₀ (α² = ‖x‖²), so H y = y − v (vᵀy) · 2/‖v‖²
        // with 2/‖v‖² = −1/(α v₀): one division per reflector, off the dot products' path.
        let scale = -1.0 / (alpha * col[k]);
        let reflect = |y: &mut [f64]| {
            let dot: f64 = col[k..].iter().zip(&y[k..]).map(|(a, b)| a * b).sum();
            let f = dot * scale;
            for (yi, vi) in y[k..].iter_mut().zip(&col[k..]) {
                *yi -= f * vi;
            }
        };
        for j in 0..5 - k {
            reflect(&mut tail[j * m..(j + 1) * m]);
        }
        reflect(e);
        col[k] = alpha;
    }
}

/// `R⁺(Qᵀe)` from the factorisation [`householder`] left in `l` and `e`.
fn solve_triangular(l: &[f64], e: &[f64], m: usize) -> Vector6<f64> {
    let steps = m.min(6);
    let mut r = Matrix6::zeros();
    let mut y = Vector6::zeros();
    for i in 0..steps {
        for j in i..6 {
            r[(i, j)] = l[j * m + i];
        }
        y[i] = e[i];
    }
    if steps == 6
        && let Some(x) = certified_solve(&r, &y)
    {
        return x;
    }
    let svd = r.svd(true, true);
    let (u, vt) = (svd.u.unwrap(), svd.v_t.unwrap());
    let smax = svd.singular_values.max();
    let mut x = Vector6::zeros();
    for (i, &s) in svd.singular_values.iter().enumerate() {
        if s > SINGULAR_THRESHOLD * smax {
            let c = u.column(i).dot(&y) / s;
            x += vt.row(i).transpose() * c;
        }
    }
    x
}

/// `R⁻¹y` for the upper-triangular R when no singular value of R can fall below the threshold:
/// `σ_min ≥ 1/‖R⁻¹‖_F` and `σ_max ≤ ‖R‖_F`, so `1/(‖R⁻¹‖_F ‖R‖_F) > SINGULAR_THRESHOLD` proves
/// that the SVD path would keep all six and compute the same `R⁻¹y` (to rounding). `None`
/// otherwise (the caller takes the SVD).
fn certified_solve(r: &Matrix6<f64>, y: &Vector6<f64>) -> Option<Vector6<f64>> {
    // X = R⁻¹ column by column (upper triangular), by back substitution.
    let mut inv = Matrix6::zeros();
    for j in 0..6 {
        for i in (0..=j).rev() {
            let rhs = if i == j { 1.0 } else { 0.0 };
            let s: f64 = (i + 1..=j).map(|k| r[(i, k)] * inv[(k, j)]).sum();
            let d = r[(i, i)];
            if d == 0.0 || !d.is_finite() {
                return None;
            }
            inv[(i, j)] = (rhs - s) / d;
        }
    }
    let (ni, nr) = (inv.norm(), r.norm());
    if !(ni.is_finite() && ni * nr * SINGULAR_THRESHOLD < 1.0) {
        return None;
    }
    let mut x = Vector6::zeros();
    for i in (0..6).rev() {
        let s: f64 = (i + 1..6).map(|k| r[(i, k)] * x[k]).sum();
        x[i] = (y[i] - s) / r[(i, i)];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Against nalgebra's SVD pseudo-inverse, for tall, square, wide and rank-deficient L.
    #[test]
    fn matches_the_svd_pseudo_inverse() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut worst = 0.0_f64;
        for m in [2, 4, 6, 8, 10, 14] {
            for trial in 0..50 {
                let mut a = DMatrix::<f64>::from_fn(m, 6, |_, _| rng.random_range(-1.0..1.0));
                if trial % 5 == 0 && m > 2 {
                    // Rank-deficient: the last column a combination of the first two.
                    let c = a.column(0) * 0.3 - a.column(1) * 0.7;
                    a.set_column(5, &c);
                }
                let e = nalgebra::DVector::<f64>::from_fn(m, |_, _| rng.random_range(-1.0..1.0));
                let want = a.clone().pseudo_inverse(1e-9).unwrap() * &e;
                let (mut l, mut ee) = (a.as_slice().to_vec(), e.as_slice().to_vec());
                let got = pinv_apply(&mut l, &mut ee);
                let d = (got - want.fixed_rows::<6>(0)).amax() / want.amax().max(1.0);
                worst = worst.max(d);
            }
        }
        println!("pinv_apply vs nalgebra SVD pseudo-inverse: {worst:e}");
        // Both branches were taken: full-rank sets by the triangular solve, the others by the SVD.
        assert!(worst < 1e-11, "{worst:e}");
    }
}
