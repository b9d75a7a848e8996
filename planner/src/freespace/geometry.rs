//! Plane predicates on points `[x, y]` (metres): segment intersection with touching counted,
//! distances, and point-in-region by the even-odd rule.

/// A point of the plane, world frame, metres.
pub type P = [f64; 2];

pub(crate) fn sub(a: P, b: P) -> P {
    [a[0] - b[0], a[1] - b[1]]
}

pub(crate) fn cross(a: P, b: P) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

pub(crate) fn dot(a: P, b: P) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

pub(crate) fn dist(a: P, b: P) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Orientation of `c` relative to the directed line `a` → `b`: +1 left, −1 right, 0 on it.
fn orient(a: P, b: P, c: P) -> i8 {
    let v = cross(sub(b, a), sub(c, a));
    if v > 0.0 {
        1
    } else if v < 0.0 {
        -1
    } else {
        0
    }
}

fn on_segment(a: P, b: P, c: P) -> bool {
    c[0] >= a[0].min(b[0])
        && c[0] <= a[0].max(b[0])
        && c[1] >= a[1].min(b[1])
        && c[1] <= a[1].max(b[1])
}

/// Whether the closed segments `a`–`b` and `c`–`d` share a point (touching counts).
pub(crate) fn segments_meet(a: P, b: P, c: P, d: P) -> bool {
    let (o1, o2) = (orient(a, b, c), orient(a, b, d));
    let (o3, o4) = (orient(c, d, a), orient(c, d, b));
    if o1 != o2 && o3 != o4 && o1 * o2 <= 0 && o3 * o4 <= 0 {
        return true;
    }
    (o1 == 0 && on_segment(a, b, c))
        || (o2 == 0 && on_segment(a, b, d))
        || (o3 == 0 && on_segment(c, d, a))
        || (o4 == 0 && on_segment(c, d, b))
}

/// The vector from `p` to the nearest point of the closed segment `a`–`b`.
fn to_segment(p: P, a: P, b: P) -> P {
    let u = sub(b, a);
    let len2 = dot(u, u);
    let t = if len2 > 0.0 {
        (dot(sub(p, a), u) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    [a[0] + t * u[0] - p[0], a[1] + t * u[1] - p[1]]
}

/// Distance from `p` to the closed segment `a`–`b`.
pub(crate) fn point_segment_distance(p: P, a: P, b: P) -> f64 {
    let v = to_segment(p, a, b);
    v[0].hypot(v[1])
}

/// The nearest of candidate offset vectors, compared by squared length; its length is taken
/// once, with `hypot`, as [`point_segment_distance`] does.
#[derive(Clone, Copy)]
pub(crate) struct Nearest {
    v: P,
    d2: f64,
}

impl Nearest {
    pub(crate) fn new() -> Nearest {
        Nearest {
            v: [f64::INFINITY, 0.0],
            d2: f64::INFINITY,
        }
    }

    /// Offers the offset from `p` to the segment `a`–`b`.
    pub(crate) fn offer(&mut self, p: P, a: P, b: P) {
        let v = to_segment(p, a, b);
        let d2 = dot(v, v);
        if d2 < self.d2 {
            self.v = v;
            self.d2 = d2;
        }
    }

    /// The squared distance so far (an upper bound of the final one).
    pub(crate) fn d2(&self) -> f64 {
        self.d2
    }

    pub(crate) fn distance(&self) -> f64 {
        if self.d2 == f64::INFINITY {
            f64::INFINITY
        } else {
            self.v[0].hypot(self.v[1])
        }
    }
}

/// Distance between the closed segments `a`–`b` and `c`–`d` (0 when they meet); the
/// reference that `FreeSpace::segment_clearance` is tested against.
#[cfg(test)]
pub(crate) fn segment_segment_distance(a: P, b: P, c: P, d: P) -> f64 {
    if segments_meet(a, b, c, d) {
        return 0.0;
    }
    let mut n = Nearest::new();
    n.offer(a, c, d);
    n.offer(b, c, d);
    n.offer(c, a, b);
    n.offer(d, a, b);
    n.distance()
}

/// Even-odd point-in-region test over boundary segments (rings of a multipolygon with holes).
pub(crate) fn inside(p: P, edges: &[[P; 2]]) -> bool {
    let mut odd = false;
    for [a, b] in edges {
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if x > p[0] {
                odd = !odd;
            }
        }
    }
    odd
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn touching_and_crossing_segments_meet_parallel_ones_do_not() {
        assert!(segments_meet(
            [0.0, 0.0],
            [2.0, 2.0],
            [0.0, 2.0],
            [2.0, 0.0]
        ));
        assert!(segments_meet(
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 0.0],
            [1.0, 5.0]
        ));
        assert!(segments_meet(
            [0.0, 0.0],
            [2.0, 0.0],
            [1.0, 0.0],
            [3.0, 0.0]
        ));
        assert!(!segments_meet(
            [0.0, 0.0],
            [1.0, 0.0],
            [0.0, 1.0],
            [1.0, 1.0]
        ));
        assert!(!segments_meet(
            [0.0, 0.0],
            [1.0, 0.0],
            [1.5, -1.0],
            [1.5, 1.0]
        ));
        assert_eq!(
            segment_segment_distance([0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 3.0]),
            1.0
        );
    }

    #[test]
    fn even_odd_rule_sees_holes() {
        let ring = |x0: f64, y0: f64, s: f64| {
            let v = [[x0, y0], [x0 + s, y0], [x0 + s, y0 + s], [x0, y0 + s]];
            (0..4).map(|i| [v[i], v[(i + 1) % 4]]).collect::<Vec<_>>()
        };
        let mut edges = ring(0.0, 0.0, 4.0);
        edges.extend(ring(1.0, 1.0, 1.0));
        assert!(inside([0.5, 0.5], &edges));
        assert!(!inside([1.5, 1.5], &edges));
        assert!(!inside([5.0, 1.5], &edges));
    }
}
