//! The quintic smooth-step s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ on [0, 1]: s(0) = 0, s(1) = 1, with zero first
//! and second derivatives at both ends.

/// Value, first and second derivative (with respect to τ) of the quintic smooth-step at `tau`,
/// clamped to [0, 1] (constant outside).
pub fn smoothstep(tau: f64) -> [f64; 3] {
    if tau <= 0.0 {
        return [0.0, 0.0, 0.0];
    }
    if tau >= 1.0 {
        return [1.0, 0.0, 0.0];
    }
    let t2 = tau * tau;
    let t3 = t2 * tau;
    let value = t3 * (10.0 - 15.0 * tau + 6.0 * t2);
    let first = 30.0 * t2 * (1.0 - tau) * (1.0 - tau);
    let second = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau);
    [value, first, second]
}
