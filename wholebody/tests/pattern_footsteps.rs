//! Footprint lists: valid walks pass, and each kind of bad list is rejected with an error that
//! names the footprint and the reason.

mod pattern_common;

use pattern_common::{generator, named_walks};
use vigil_wholebody::pattern::{
    Foot, Footstep, PatternError, ReachLimits, SoleRectangle, footsteps_from_json,
    validate_footsteps,
};

fn check(steps: &[Footstep]) -> Result<(), PatternError> {
    validate_footsteps(steps, &SoleRectangle::default(), &ReachLimits::default())
}

fn stance() -> Vec<Footstep> {
    vec![
        Footstep::new(Foot::Left, 0.0, 0.095, 0.0),
        Footstep::new(Foot::Right, 0.0, -0.095, 0.0),
    ]
}

fn with_step(step: Footstep) -> Vec<Footstep> {
    let mut steps = stance();
    steps.push(step);
    steps
}

#[test]
fn the_sample_walks_are_valid() {
    for (name, steps) in named_walks() {
        assert_eq!(check(&steps), Ok(()), "{name}");
    }
}

#[test]
fn a_list_without_a_step_is_rejected() {
    let error = check(&stance()).unwrap_err();
    assert_eq!(error, PatternError::TooFewFootprints { count: 2 });
    assert!(error.to_string().contains("at least 3"), "{error}");
}

#[test]
fn non_finite_values_name_the_footprint_and_field() {
    let error = check(&with_step(Footstep::new(Foot::Left, 0.2, f64::NAN, 0.0))).unwrap_err();
    assert!(matches!(
        error,
        PatternError::NonFinite {
            index: 2,
            field: "y",
            ..
        }
    ));
    assert!(
        error.to_string().starts_with("footprint 2: field `y`"),
        "{error}"
    );
    let error = check(&with_step(Footstep::new(
        Foot::Left,
        0.2,
        0.1,
        f64::INFINITY,
    )))
    .unwrap_err();
    assert!(matches!(
        error,
        PatternError::NonFinite {
            index: 2,
            field: "theta",
            ..
        }
    ));
}

#[test]
fn feet_that_do_not_alternate_are_rejected() {
    let error = check(&with_step(Footstep::new(Foot::Right, 0.2, -0.095, 0.0))).unwrap_err();
    assert_eq!(
        error,
        PatternError::NotAlternating {
            index: 2,
            previous: 1,
            foot: "right"
        }
    );
    assert!(error.to_string().contains("do not alternate"), "{error}");
}

#[test]
fn overlapping_soles_are_rejected_with_their_penetration() {
    // 0.12 m from the right sole's centre: the 0.14 m wide soles overlap by 2 cm.
    let error = check(&with_step(Footstep::new(Foot::Left, 0.05, 0.025, 0.0))).unwrap_err();
    match error {
        PatternError::Overlapping {
            index: 2,
            previous: 1,
            depth,
            ..
        } => assert!((depth - 0.02).abs() < 1e-12, "{depth}"),
        other => panic!("{other}"),
    }
    // A rotated sole whose corner clips the stance sole.
    let error = check(&with_step(Footstep::new(Foot::Left, 0.1, 0.05, 0.5))).unwrap_err();
    assert!(
        matches!(error, PatternError::Overlapping { index: 2, .. }),
        "{error}"
    );
    assert!(
        error
            .to_string()
            .contains("overlaps the sole of footprint 1"),
        "{error}"
    );
}

#[test]
fn steps_beyond_reach_name_the_quantity() {
    let cases = [
        (Footstep::new(Foot::Left, 0.35, 0.095, 0.0), "step length"),
        (Footstep::new(Foot::Left, -0.35, 0.095, 0.0), "step length"),
        (Footstep::new(Foot::Left, 0.0, 0.40, 0.0), "step width"),
        (Footstep::new(Foot::Left, 0.0, 0.15, 0.7), "turn"),
        (Footstep::new(Foot::Left, 0.28, -0.25, 0.0), "crossing"),
    ];
    for (step, quantity) in cases {
        let error = check(&with_step(step)).unwrap_err();
        match &error {
            PatternError::BeyondReach {
                index: 2,
                previous: 1,
                quantity: q,
                ..
            } => assert_eq!(*q, quantity, "{error}"),
            other => panic!("{step:?}: {other}"),
        }
        assert!(error.to_string().contains(quantity), "{error}");
    }
}

#[test]
fn reach_is_measured_in_the_stance_foot_frame() {
    // 0.25 m forward along a stance foot turned by 90°: a valid step in world +y.
    let steps = vec![
        Footstep::new(Foot::Right, 0.095, 0.0, std::f64::consts::FRAC_PI_2),
        Footstep::new(Foot::Left, -0.095, 0.0, std::f64::consts::FRAC_PI_2),
        Footstep::new(Foot::Right, 0.095, 0.25, std::f64::consts::FRAC_PI_2),
    ];
    assert_eq!(check(&steps), Ok(()));
}

#[test]
fn the_generator_refuses_invalid_footprints() {
    let error = generator()
        .generate(&with_step(Footstep::new(Foot::Right, 0.2, -0.095, 0.0)))
        .unwrap_err();
    assert!(matches!(
        error,
        PatternError::NotAlternating { index: 2, .. }
    ));
}

#[test]
fn footprints_are_read_from_json_and_plan_fields_are_ignored() {
    let text = r#"{"cost": 3.0, "footprints": [
        {"foot": "left", "x": 0.0, "y": 0.095, "theta": 0.0},
        {"foot": "right", "x": 0.0, "y": -0.095, "theta": 0.0},
        {"foot": "left", "x": 0.2, "y": 0.095, "theta": 0.1}]}"#;
    let steps = footsteps_from_json(text).unwrap();
    assert_eq!(steps.len(), 3);
    assert_eq!(steps[2], Footstep::new(Foot::Left, 0.2, 0.095, 0.1));
    let error =
        footsteps_from_json(r#"{"footprints": [{"foot": "middle", "x": 0, "y": 0, "theta": 0}]}"#)
            .unwrap_err();
    assert!(error.to_string().contains("middle"), "{error}");
}
