//! Properties over random walks and gaits (step period 0.5–1 s, 10–40 % double support, linear
//! or smooth ZMP transfer): whenever the footprints are valid, the cart-table ZMP tracks the
//! reference within 2 cm (the worst case, about 1.6 cm, is the fastest gait with the shortest
//! double support) and stays at least 5 cm inside the support polygon, and the CoM ends between
//! the last two feet.

mod pattern_common;

use pattern_common::{WIDTH, oracle_margin};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use vigil_wholebody::pattern::{
    Foot, PatternGenerator, PatternParams, Timing, ZmpTransfer, validate_footsteps, walk_footsteps,
};

fn gait() -> impl Strategy<Value = (f64, f64, bool)> {
    (0.5f64..1.0, 0.1f64..0.4, any::<bool>())
}

fn strides() -> impl Strategy<Value = Vec<[f64; 2]>> {
    prop::collection::vec(
        (-0.15f64..0.25, -0.3f64..0.3).prop_map(|(a, t)| [a, t]),
        2..8,
    )
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 32,
        rng_seed: RngSeed::Fixed(4),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn random_valid_walks_are_tracked_inside_the_support_polygon(
        (period, ratio, smooth) in gait(),
        mut strides in strides(),
        first_left in any::<bool>(),
        start in (-2.0f64..2.0, -2.0f64..2.0, -3.0f64..3.0),
    ) {
        strides.push([0.0, 0.0]);
        let first = if first_left { Foot::Left } else { Foot::Right };
        let steps = walk_footsteps([start.0, start.1, start.2], WIDTH, first, &strides);
        let params = PatternParams {
            timing: Timing { step_period: period, double_support_ratio: ratio, ..Timing::default() },
            zmp_transfer: if smooth { ZmpTransfer::Smooth } else { ZmpTransfer::Linear },
            ..PatternParams::default()
        };
        prop_assume!(validate_footsteps(&steps, &params.sole, &params.reach).is_ok());
        let pattern = PatternGenerator::new(params).unwrap().generate(&steps).unwrap();
        let error = pattern.max_tracking_error();
        prop_assert!(error < 0.02, "tracking error {error} m");
        let margin = (0..pattern.len())
            .map(|k| oracle_margin(&pattern, k, &params.sole))
            .fold(f64::INFINITY, f64::min);
        prop_assert!(margin > 0.05, "support margin {margin} m");
        let n = steps.len();
        let last = pattern.len() - 1;
        let com = pattern.com[last];
        let (mx, my) = (0.5 * (steps[n - 1].x + steps[n - 2].x), 0.5 * (steps[n - 1].y + steps[n - 2].y));
        prop_assert!((com[0] - mx).hypot(com[1] - my) < 0.01);
    }
}
