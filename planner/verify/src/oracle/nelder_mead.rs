//! Nelder–Mead simplex minimisation in two dimensions, with restarts.

/// Minimises `f` from `start` with an initial simplex of size `step`, restarting from the best
/// vertex with a fresh simplex until a restart no longer improves the value by more than
/// 1e-15 (relative). Returns the best point and its value.
pub(crate) fn minimise(
    f: &impl Fn([f64; 2]) -> f64,
    start: [f64; 2],
    step: f64,
) -> ([f64; 2], f64) {
    let mut best = (start, f(start));
    let mut step = step;
    for _ in 0..8 {
        let next = simplex_run(f, best.0, step);
        let improved = best.1 - next.1 > 1e-15 * best.1.abs().max(1e-300);
        if next.1 < best.1 {
            best = next;
        }
        if !improved {
            break;
        }
        step *= 0.5;
    }
    best
}

/// One Nelder–Mead run (reflection 1, expansion 2, contraction ½, shrink ½) until the values of
/// the simplex agree to 1e-16 (relative) or its size falls below 1e-15 (relative to the
/// point), or after 4000 iterations.
fn simplex_run(f: &impl Fn([f64; 2]) -> f64, start: [f64; 2], step: f64) -> ([f64; 2], f64) {
    let mut points = [
        start,
        [start[0] + step, start[1]],
        [start[0], start[1] + step],
    ];
    let mut values = points.map(f);
    for _ in 0..4000 {
        let mut order = [0, 1, 2];
        order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
        points = order.map(|i| points[i]);
        values = order.map(|i| values[i]);
        let spread = values[2] - values[0];
        let size = (0..2)
            .map(|d| {
                (points[1][d] - points[0][d])
                    .abs()
                    .max((points[2][d] - points[0][d]).abs())
            })
            .fold(0.0, f64::max);
        let magnitude = points[0][0].abs().max(points[0][1].abs()).max(1e-300);
        if (spread.is_finite() && spread <= 1e-16 * values[0].abs()) || size <= 1e-15 * magnitude {
            break;
        }
        let centroid = [
            0.5 * (points[0][0] + points[1][0]),
            0.5 * (points[0][1] + points[1][1]),
        ];
        let along = |t: f64| {
            [
                centroid[0] + t * (points[2][0] - centroid[0]),
                centroid[1] + t * (points[2][1] - centroid[1]),
            ]
        };
        let reflected = along(-1.0);
        let f_reflected = f(reflected);
        if f_reflected < values[0] {
            let expanded = along(-2.0);
            let f_expanded = f(expanded);
            if f_expanded < f_reflected {
                points[2] = expanded;
                values[2] = f_expanded;
            } else {
                points[2] = reflected;
                values[2] = f_reflected;
            }
        } else if f_reflected < values[1] {
            points[2] = reflected;
            values[2] = f_reflected;
        } else {
            let (contracted, f_contracted) = if f_reflected < values[2] {
                let p = along(-0.5);
                (p, f(p))
            } else {
                let p = along(0.5);
                (p, f(p))
            };
            if f_contracted < values[2].min(f_reflected) {
                points[2] = contracted;
                values[2] = f_contracted;
            } else {
                for i in 1..3 {
                    points[i] = [
                        0.5 * (points[0][0] + points[i][0]),
                        0.5 * (points[0][1] + points[i][1]),
                    ];
                    values[i] = f(points[i]);
                }
            }
        }
    }
    let best = (0..3)
        .min_by(|&a, &b| values[a].total_cmp(&values[b]))
        .unwrap_or(0);
    (points[best], values[best])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_minimum_of_the_rosenbrock_valley() {
        let rosenbrock = |p: [f64; 2]| (1.0 - p[0]).powi(2) + 100.0 * (p[1] - p[0] * p[0]).powi(2);
        let (p, value) = minimise(&rosenbrock, [-1.2, 1.0], 0.1);
        assert!(value < 1e-20, "{value}");
        assert!(
            (p[0] - 1.0).abs() < 1e-9 && (p[1] - 1.0).abs() < 1e-9,
            "{p:?}"
        );
    }

    #[test]
    fn finds_a_minimum_on_a_kink() {
        let kink = |p: [f64; 2]| (p[0] - 0.3).abs() + 2.0 * (p[1] + 0.2).abs() + 1.0;
        let (_, value) = minimise(&kink, [2.0, 2.0], 0.5);
        assert!((value - 1.0).abs() < 1e-12, "{value}");
    }
}
