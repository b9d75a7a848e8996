//! Forming `e = s − s*` and the interaction matrix `L̂` of a point set: shared by the law and
//! by the stack's visual task.

use super::options::InteractionChoice;
use crate::ServoError;
use crate::feature::{DepthChoice, ImagePoint};
use nalgebra::DMatrix;

/// Checks `current` and `desired` (same count, 1 to `l.nrows() / 2` points, every field finite,
/// depths > 0) and writes `e` (`(x − x*, y − y*)` per point) into `error[..2n]` and `L̂` into the
/// first 2n rows of `l` (the other rows are zeroed). Returns 2n.
pub fn form(
    interaction: InteractionChoice,
    depth: DepthChoice,
    current: &[ImagePoint],
    desired: &[ImagePoint],
    l: &mut DMatrix<f64>,
    error: &mut [f64],
) -> Result<usize, ServoError> {
    let n = current.len();
    let max = l.nrows() / 2;
    if n == 0 || n != desired.len() || n > max {
        return Err(ServoError::Count {
            what: "features",
            reason: format!(
                "{n} current and {} desired points; they must match, 1 to {max}",
                desired.len()
            ),
        });
    }
    for (i, p) in current.iter().enumerate() {
        p.check(|| format!("current point {i}"))?;
    }
    for (i, p) in desired.iter().enumerate() {
        p.check(|| format!("desired point {i}"))?;
    }
    if let DepthChoice::Constant(z) = depth
        && !(z.is_finite() && z > 0.0)
    {
        return Err(ServoError::Option {
            option: "depth",
            reason: format!("constant depth {z} m is not finite and > 0"),
        });
    }
    let mean_z = current.iter().map(|p| p.z).sum::<f64>() / n as f64;
    // L̂ column by column in `l`'s column-major storage: the rows of the n points, then zeros.
    let rows = l.nrows();
    let storage = l.as_mut_slice();
    for column in storage.chunks_exact_mut(rows) {
        column[2 * n..].fill(0.0);
    }
    error[2 * n..].fill(0.0);
    for (i, (s, d)) in current.iter().zip(desired).enumerate() {
        error[2 * i] = s.x - d.x;
        error[2 * i + 1] = s.y - d.y;
        let z = match depth {
            DepthChoice::Current => s.z,
            DepthChoice::Desired => d.z,
            DepthChoice::Constant(z) => z,
            DepthChoice::Mean => mean_z,
        };
        let m = match interaction {
            InteractionChoice::Current => ImagePoint { z, ..*s }.interaction(),
            InteractionChoice::Desired => d.interaction(),
            InteractionChoice::Mean => {
                let (lc, ld) = (ImagePoint { z, ..*s }.interaction(), d.interaction());
                std::array::from_fn(|r| std::array::from_fn(|c| 0.5 * (lc[r][c] + ld[r][c])))
            }
        };
        for (c, column) in storage.chunks_exact_mut(rows).enumerate() {
            column[2 * i] = m[0][c];
            column[2 * i + 1] = m[1][c];
        }
    }
    Ok(2 * n)
}
