//! Support polygons and signed distances: known cases and agreement with a brute-force hull.

mod pattern_common;

use pattern_common::hull_signed_distance;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vigil_wholebody::pattern::{Foot, Footstep, SoleRectangle, signed_distance, support_polygon};

#[test]
fn distances_to_a_single_sole_are_exact() {
    let sole = SoleRectangle::default();
    let polygon = support_polygon(&[Footstep::new(Foot::Left, 1.0, 2.0, 0.0)], &sole);
    assert_eq!(polygon.len(), 4);
    let cases = [
        ([1.0, 2.0], 0.07),
        ([1.1, 2.0], 0.02),
        ([1.0, 2.1], -0.03),
        ([1.12 + 0.03, 2.07 + 0.04], -0.05),
    ];
    for (point, expected) in cases {
        let d = signed_distance(&polygon, point);
        assert!((d - expected).abs() < 1e-12, "{point:?}: {d} vs {expected}");
    }
}

#[test]
fn double_support_hull_matches_the_brute_force_hull_at_random_points() {
    let sole = SoleRectangle::default();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..200 {
        let a = Footstep::new(
            Foot::Left,
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-3.0..3.0),
        );
        let b = Footstep::new(
            Foot::Right,
            a.x + rng.random_range(-0.4..0.4),
            a.y + rng.random_range(-0.4..0.4),
            rng.random_range(-3.0..3.0),
        );
        let polygon = support_polygon(&[a, b], &sole);
        let corners: Vec<[f64; 2]> = [a, b].iter().flat_map(|f| f.corners(&sole)).collect();
        for _ in 0..20 {
            let p = [
                a.x + rng.random_range(-0.6..0.6),
                a.y + rng.random_range(-0.6..0.6),
            ];
            let (fast, slow) = (
                signed_distance(&polygon, p),
                hull_signed_distance(&corners, p),
            );
            assert!((fast - slow).abs() < 1e-12, "{p:?}: {fast} vs {slow}");
        }
    }
}
