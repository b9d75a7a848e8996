//! The cart-table ZMP of the generated pattern tracks the reference ZMP and stays inside the
//! support polygon, for straight, turning, backward and in-place-turn walks.

mod pattern_common;

use pattern_common::{generator, named_walks, oracle_margin, straight_walk};
use vigil_wholebody::pattern::{PhaseKind, Support};

#[test]
fn cart_table_zmp_tracks_the_reference_over_a_20_step_walk() {
    let pattern = generator().generate(&straight_walk()).unwrap();
    let worst = pattern.max_tracking_error();
    println!(
        "20-step straight walk: max |ZMP - ZMP_ref| = {:.2} mm",
        worst * 1e3
    );
    assert!(worst < 0.005, "max tracking error {worst} m");
}

#[test]
fn tracking_error_is_small_in_the_middle_of_single_support() {
    for (name, steps) in named_walks() {
        let pattern = generator().generate(&steps).unwrap();
        let mut worst: f64 = 0.0;
        for phase in &pattern.phases {
            if let PhaseKind::Single { .. } = phase.kind {
                let middle = phase.start + phase.len / 4..phase.end() - phase.len / 4;
                for k in middle {
                    let (p, r) = (pattern.zmp[k], pattern.zmp_reference[k]);
                    worst = worst.max((p[0] - r[0]).hypot(p[1] - r[1]));
                }
            }
        }
        println!(
            "{name}: max error over the middle half of single support = {:.2} mm",
            worst * 1e3
        );
        assert!(worst < 0.002, "{name}: {worst} m");
    }
}

#[test]
fn cart_table_zmp_stays_inside_the_support_polygon() {
    let sole = generator().params().sole;
    for (name, steps) in named_walks() {
        let pattern = generator().generate(&steps).unwrap();
        let (mut single, mut double) = (f64::INFINITY, f64::INFINITY);
        for k in 0..pattern.len() {
            let margin = oracle_margin(&pattern, k, &sole);
            let library = pattern.support_margin(k, &sole);
            assert!(
                (margin - library).abs() < 1e-12,
                "{name}, sample {k}: {margin} vs {library}"
            );
            match pattern.support[k] {
                Support::Double => double = double.min(margin),
                _ => single = single.min(margin),
            }
        }
        println!(
            "{name}: worst margin {:.1} mm in single support, {:.1} mm in double support",
            single * 1e3,
            double * 1e3
        );
        assert!(
            single > 0.01 && double > 0.01,
            "{name}: {single} / {double}"
        );
    }
}

#[test]
fn every_walk_ends_standing_between_the_last_two_footprints() {
    for (name, steps) in named_walks() {
        let pattern = generator().generate(&steps).unwrap();
        let n = steps.len();
        let mid = [
            0.5 * (steps[n - 1].x + steps[n - 2].x),
            0.5 * (steps[n - 1].y + steps[n - 2].y),
        ];
        let last = pattern.len() - 1;
        let com = pattern.com[last];
        let speed = pattern.com_velocity[last][0].hypot(pattern.com_velocity[last][1]);
        assert!(
            (com[0] - mid[0]).hypot(com[1] - mid[1]) < 0.01,
            "{name}: {com:?} vs {mid:?}"
        );
        assert!(speed < 0.02, "{name}: final CoM speed {speed} m/s");
        assert_eq!(pattern.support[last], Support::Double);
    }
}
