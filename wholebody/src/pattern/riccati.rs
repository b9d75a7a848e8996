//! The discrete algebraic Riccati equation (DARE) of a single-input system,
//! P = AᵀPA − AᵀPB (r + BᵀPB)⁻¹ BᵀPA + Q, solved by the structure-preserving doubling algorithm
//! (Chu, Fan & Lin 2005), with its residual and convergence checks.

use nalgebra::{Matrix4, Vector4};

use super::error::PatternError;

/// The stabilising solution of a DARE and how it was obtained.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DareSolution {
    /// The symmetric solution P.
    pub p: Matrix4<f64>,
    /// Doubling iterations performed.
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

const MAX_ITERATIONS: usize = 64;
const TOLERANCE: f64 = 1e-14;

/// Solves the DARE for (`a`, `b`, `q`, `r`) with `r > 0`, `q` symmetric positive semi-definite,
/// (A, B) stabilisable and (A, Q) detectable. Fails if the doubling iteration does not converge
/// or the solution's residual is not below 1e-9.
pub fn solve_dare(
    a: &Matrix4<f64>,
    b: &Vector4<f64>,
    q: &Matrix4<f64>,
    r: f64,
) -> Result<DareSolution, PatternError> {
    let identity = Matrix4::<f64>::identity();
    let mut ak = *a;
    let mut gk = b * b.transpose() / r;
    let mut hk = *q;
    for iteration in 1..=MAX_ITERATIONS {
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
            let residual = dare_residual(a, b, q, r, &hk);
            return if residual < 1e-9 {
                Ok(DareSolution {
                    p: hk,
                    iterations: iteration,
                    residual,
                })
            } else {
                Err(PatternError::Riccati {
                    reason: "converged to an inaccurate solution",
                    iterations: iteration,
                    residual,
                })
            };
        }
    }
    Err(PatternError::Riccati {
        reason: "no convergence",
        iterations: MAX_ITERATIONS,
        residual: dare_residual(a, b, q, r, &hk),
    })
}
