//! Step timing and generator parameters: phases tile the walk, durations are whole samples, the
//! support codes follow the phases, and bad parameters are named.

mod pattern_common;

use pattern_common::{generator, straight_walk};
use vigil_wholebody::pattern::{
    PatternError, PatternGenerator, PatternParams, PhaseKind, Support, Timing,
};

#[test]
fn phases_tile_the_walk_with_durations_in_whole_samples() {
    let timing = Timing::default();
    let phases = timing.schedule(22, 0.005).unwrap();
    assert_eq!(phases.len(), 1 + 20 + 19 + 1);
    assert_eq!(phases[0].start, 0);
    for pair in phases.windows(2) {
        assert_eq!(pair[0].end(), pair[1].start);
    }
    for phase in &phases {
        let expected = match phase.kind {
            PhaseKind::InitialDouble => 480,
            PhaseKind::Single { .. } => 128,
            PhaseKind::Double { .. } => 32,
            PhaseKind::FinalDouble => 320,
        };
        assert_eq!(phase.len, expected, "{phase:?}");
    }
    assert_eq!(phases.last().unwrap().end(), 480 + 20 * 128 + 19 * 32 + 320);
}

#[test]
fn support_codes_follow_the_phases() {
    let steps = straight_walk();
    let pattern = generator().generate(&steps).unwrap();
    for phase in &pattern.phases {
        let expected = match phase.kind {
            PhaseKind::Single { step } => match steps[step - 1].foot {
                vigil_wholebody::pattern::Foot::Left => Support::Left,
                vigil_wholebody::pattern::Foot::Right => Support::Right,
            },
            _ => Support::Double,
        };
        for k in phase.start..phase.end() {
            assert_eq!(pattern.support[k], expected);
        }
    }
    assert_eq!(Support::Double.code(), 0);
    assert_eq!(Support::Left.code(), 1);
    assert_eq!(Support::Right.code(), 2);
    let times = &pattern.t;
    assert!(
        times
            .windows(2)
            .all(|w| (w[1] - w[0] - 0.005).abs() < 1e-12)
    );
}

#[test]
fn the_com_starts_at_rest_between_the_feet() {
    let steps = straight_walk();
    let pattern = generator().generate(&steps).unwrap();
    let mid = [
        0.5 * (steps[0].x + steps[1].x),
        0.5 * (steps[0].y + steps[1].y),
    ];
    // The ZMP stays still for the whole preview window at t = 0 (1.6 s), so the CoM is exactly
    // at rest until the transfer enters the window, and barely moves in the next 0.1 s.
    for k in 0..20 {
        let offset = (pattern.com[k][0] - mid[0]).hypot(pattern.com[k][1] - mid[1]);
        let bound = if k < 2 { 1e-12 } else { 1e-6 };
        assert!(offset < bound, "sample {k}: {offset} m");
        assert_eq!(pattern.com[k][2], 0.80);
    }
    assert_eq!(pattern.com_velocity[0], [0.0; 3]);
    assert_eq!(pattern.com_acceleration[0], [0.0; 3]);
}

fn parameter_error(params: PatternParams) -> (&'static str, String) {
    match PatternGenerator::new(params).unwrap_err() {
        error @ PatternError::Parameter { name, .. } => (name, error.to_string()),
        other => panic!("{other}"),
    }
}

#[test]
fn bad_parameters_are_named() {
    let defaults = PatternParams::default();
    let cases = [
        (
            PatternParams {
                timing: Timing {
                    double_support_ratio: 1.2,
                    ..defaults.timing
                },
                ..defaults
            },
            "double_support_ratio",
        ),
        (
            PatternParams {
                timing: Timing {
                    step_period: f64::NAN,
                    ..defaults.timing
                },
                ..defaults
            },
            "step_period",
        ),
        (
            PatternParams {
                step_height: -0.01,
                ..defaults
            },
            "step_height",
        ),
        (
            PatternParams {
                sole: vigil_wholebody::pattern::SoleRectangle {
                    length: 0.0,
                    width: 0.14,
                },
                ..defaults
            },
            "sole.length",
        ),
    ];
    for (params, expected) in cases {
        let (name, message) = parameter_error(params);
        assert_eq!(name, expected);
        assert!(message.contains(expected), "{message}");
    }
}

#[test]
fn a_double_support_shorter_than_half_a_sample_is_rejected() {
    let timing = Timing {
        double_support_ratio: 0.002,
        ..Timing::default()
    };
    let error = timing.schedule(5, 0.005).unwrap_err();
    assert!(
        matches!(
            error,
            PatternError::Parameter {
                name: "double_support_ratio",
                ..
            }
        ),
        "{error}"
    );
}
