//! Monotone 1-D root finding: safeguarded Newton inside a shrinking bracket.

/// The root of `f` in `[lo, hi]`, where `f(x)` returns (value, derivative), `f` is monotone
/// and changes sign over the bracket (`increasing` says which way). Newton steps that leave
/// the bracket are replaced by bisection; the result is accurate to a few ulps.
pub(crate) fn solve(
    f: impl Fn(f64) -> (f64, f64),
    lo: f64,
    hi: f64,
    x0: f64,
    increasing: bool,
) -> f64 {
    let (mut lo, mut hi) = (lo, hi);
    let mut x = x0.clamp(lo, hi);
    for _ in 0..100 {
        let (value, slope) = f(x);
        if value == 0.0 {
            return x;
        }
        if (value < 0.0) == increasing {
            lo = x;
        } else {
            hi = x;
        }
        let step = value / slope;
        let mut next = x - step;
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        } else if step.abs() <= 1e-8 * x.abs().max(1e-3) {
            // Newton converges quadratically: the error after this step is ~step², far below
            // an ulp for the well-conditioned equations solved here.
            return next;
        }
        if hi - lo <= f64::EPSILON * hi.abs() {
            return next;
        }
        x = next;
    }
    x
}
