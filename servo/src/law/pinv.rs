//! `L⁺e` for an m×6 matrix without allocating: Householder QR of L in place, then the SVD of the
//! 6×6 triangular factor (stack-allocated).

use nalgebra::{Matrix6, Vector6};

/// Relative threshold on singular values, as ViSP's `vpServo` (`σ ≤ 1e-6 σ_max` counts as 0).
pub const SINGULAR_THRESHOLD: f64 = 1e-6;

/// Returns `L⁺ e` for `l` (m×6, column-major, overwritten by its QR factorisation) and `e`
/// (length m, overwritten by `Qᵀe`). `L = Q [R; 0]`, so `L⁺ = [R⁺ 0] Qᵀ`, and `R⁺` comes from
/// the SVD of R with the singular values below `SINGULAR_THRESHOLD · σ_max` dropped.
pub fn pinv_apply(l: &mut [f64], e: &mut [f64]) -> Vector6<f64> {
    let m = e.len();
    debug_assert_eq!(l.len(), 6 * m);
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
        let vv: f64 = col[k..].iter().map(|x| x * x).sum();
        let reflect = |y: &mut [f64]| {
            let dot: f64 = col[k..].iter().zip(&y[k..]).map(|(a, b)| a * b).sum();
            let f = 2.0 * dot / vv;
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
    let mut r = Matrix6::zeros();
    let mut y = Vector6::zeros();
    for i in 0..steps {
        for j in i..6 {
            r[(i, j)] = l[j * m + i];
        }
        y[i] = e[i];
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
        assert!(worst < 1e-11, "{worst:e}");
    }
}
