//! The discrete algebraic Riccati equation (DARE) of a single-input system,
//! P = AᵀPA − AᵀPB (r + BᵀPB)⁻¹ BᵀPA + Q, solved by the structure-preserving doubling algorithm
//! (Chu, Fan & Lin 2005) refined by Newton's method (Hewer 1971), with its residual and
//! convergence checks.

use nalgebra::{Matrix4, SMatrix, SVector, Vector4};

use super::error::PatternError;

/// The stabilising solution of a DARE and how it was obtained.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DareSolution {
    /// The symmetric solution P.
    pub p: Matrix4<f64>,
    /// Newton iterations performed after the doubling seed.
    pub iterations: usize,
    /// Relative residual ‖DARE(P)‖_F / ‖P‖_F.
    pub residual: f64,
}

/// Relative residual ‖AᵀPA − P − AᵀPB (r + BᵀPB)⁻¹ BᵀPA + Q‖_F / ‖P‖_F of a candidate `p`.
pub fn dare_residual(
    a: &Matrix4<f64>,
    b: &Vector4<f64>,
    q: &Matrix4<f64>,
    r: f64,
    p: &Matrix4<f64>,
) -> f64 {
    let pa = p * a;
    let bpa = b.transpose() * pa;
    let s = r + (b.transpose() * p * b)[0];
    let lhs = a.transpose() * pa - p - bpa.transpose() * bpa / s + q;
    lhs.norm() / p.norm()
}

const MAX_DOUBLING: usize = 64;
const MAX_NEWTON: usize = 32;
const TOLERANCE: f64 = 1e-14;

/// Solves the DARE for (`a`, `b`, `q`, `r`) with `r > 0`, `q` symmetric positive semi-definite,
/// (A, B) stabilisable and (A, Q) detectable.
///
/// The doubling iteration converges fast but loses accuracy when A has eigenvalues on the unit
/// circle (the cart-table's augmented A has a quadruple eigenvalue 1), so its result only seeds
/// Newton's method (Hewer 1971: each step solves the Stein equation of the current closed loop),
/// which converges quadratically to the stabilising solution until the change stops shrinking
/// (the round-off floor). Fails if either iteration does not converge, a closed loop is
/// unstable, or the final residual is not below 1e-12.
pub fn solve_dare(
    a: &Matrix4<f64>,
    b: &Vector4<f64>,
    q: &Matrix4<f64>,
    r: f64,
) -> Result<DareSolution, PatternError> {
    let seed = doubling(a, b, q, r)?;
    let mut p = seed;
    let mut previous = f64::INFINITY;
    for newton in 1..=MAX_NEWTON {
        let next = newton_step(a, b, q, r, &p).ok_or(PatternError::Riccati {
            reason: "Newton step with an unstable or singular closed loop",
            iterations: newton,
            residual: dare_residual(a, b, q, r, &p),
        })?;
        let change = (next - p).norm() / next.norm();
        p = next;
        // converged, or at the round-off floor: quadratic convergence has stopped shrinking the
        // change (the Stein solve's rounding), so the residual decides
        if change < TOLERANCE || (newton > 2 && change >= previous) {
            let residual = dare_residual(a, b, q, r, &p);
            return if residual < 1e-12 {
                Ok(DareSolution {
                    p,
                    iterations: newton,
                    residual,
                })
            } else {
                Err(PatternError::Riccati {
                    reason: "converged to an inaccurate solution",
                    iterations: newton,
                    residual,
                })
            };
        }
        previous = change;
    }
    Err(PatternError::Riccati {
        reason: "no convergence of Newton's method",
        iterations: MAX_NEWTON,
        residual: dare_residual(a, b, q, r, &p),
    })
}

/// The structure-preserving doubling algorithm (Chu, Fan & Lin 2005): H_k → P.
fn doubling(
    a: &Matrix4<f64>,
    b: &Vector4<f64>,
    q: &Matrix4<f64>,
    r: f64,
) -> Result<Matrix4<f64>, PatternError> {
    let identity = Matrix4::<f64>::identity();
    let mut ak = *a;
    let mut gk = b * b.transpose() / r;
    let mut hk = *q;
    for iteration in 1..=MAX_DOUBLING {
        let w_inv = (identity + gk * hk)
            .try_inverse()
            .ok_or(PatternError::Riccati {
                reason: "singular doubling step",
                iterations: iteration,
                residual: f64::NAN,
            })?;
        let a_next = ak * w_inv * ak;
        let g_next = gk + ak * w_inv * gk * ak.transpose();
        let h_next = hk + ak.transpose() * hk * w_inv * ak;
        let change = (h_next - hk).norm() / h_next.norm();
        ak = a_next;
        gk = 0.5 * (g_next + g_next.transpose());
        hk = 0.5 * (h_next + h_next.transpose());
        if change < TOLERANCE {
            return Ok(hk);
        }
    }
    Err(PatternError::Riccati {
        reason: "no convergence of the doubling iteration",
        iterations: MAX_DOUBLING,
        residual: dare_residual(a, b, q, r, &hk),
    })
}

/// One Newton–Hewer step: with K = (r + BᵀPB)⁻¹BᵀPA and A_c = A − BK, the solution X of the
/// Stein equation X = A_cᵀ X A_c + Q + r KᵀK (vectorised with a Kronecker product). `None` if
/// the closed loop is not stable (the Stein equation then has no positive solution).
fn newton_step(
    a: &Matrix4<f64>,
    b: &Vector4<f64>,
    q: &Matrix4<f64>,
    r: f64,
    p: &Matrix4<f64>,
) -> Option<Matrix4<f64>> {
    let k = b.transpose() * p * a / (r + (b.transpose() * p * b)[0]);
    let closed = a - b * k;
    if spectral_radius(&closed) >= 1.0 {
        return None;
    }
    let ct = closed.transpose();
    let system = SMatrix::<f64, 16, 16>::identity() - ct.kronecker(&ct);
    let rhs = q + k.transpose() * k * r;
    let solution = system
        .lu()
        .solve(&SVector::<f64, 16>::from_column_slice(rhs.as_slice()))?;
    let x = Matrix4::from_column_slice(solution.as_slice());
    Some(0.5 * (x + x.transpose()))
}

/// The largest eigenvalue modulus of `m`.
pub fn spectral_radius(m: &Matrix4<f64>) -> f64 {
    m.complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}
