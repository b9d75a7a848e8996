//! Whole-body walking as a specification: the feet and the CoM follow the pattern within
//! tolerance, the joints stay within their limits over a 10 s walk, and misses are reported.

use vigil_wholebody::Model;
use vigil_wholebody::pattern::{Foot, Footstep, PatternGenerator};
use vigil_wholebody::walk::{TrackingParams, WalkError, pattern_params_for, track};

const MODEL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../datasets/robots/hrp2c/hrp2c.model.json"
);

/// Footprints of `steps` forward steps of `length` metres from a stance at (x0, 0), feet
/// 0.19 m apart, turning by `turn` radians per step.
fn forward_walk(steps: usize, length: f64, turn: f64) -> Vec<Footstep> {
    let mut out = vec![
        Footstep::new(Foot::Left, 0.0, 0.095, 0.0),
        Footstep::new(Foot::Right, 0.0, -0.095, 0.0),
    ];
    let (mut x, mut y, mut heading) = (0.0, 0.0, 0.0_f64);
    for i in 0..steps {
        heading += turn;
        x += length * heading.cos();
        y += length * heading.sin();
        let foot = if i % 2 == 0 { Foot::Left } else { Foot::Right };
        let side = foot.side() * 0.095;
        out.push(Footstep::new(
            foot,
            x - side * heading.sin(),
            y + side * heading.cos(),
            heading,
        ));
    }
    out
}

#[test]
fn a_ten_second_walk_tracks_the_feet_and_com_and_respects_every_joint_limit() {
    let model = Model::from_json_file(MODEL).unwrap();
    let params = pattern_params_for(&model).unwrap();
    let generator = PatternGenerator::new(params).unwrap();
    let pattern = generator.generate(&forward_walk(10, 0.2, 0.05)).unwrap();
    let duration = pattern.t[pattern.len() - 1];
    assert!(duration >= 10.0, "walk of {duration} s");
    let motion = track(&model, &pattern, &TrackingParams::default()).unwrap();
    println!(
        "{} samples: feet {:.3e} m / {:.3e} rad, CoM {:.3e} m, {} misses, min joint clearance {:.4} rad ({} at sample {})",
        motion.len(),
        motion.max_foot_position_error(),
        motion.max_foot_rotation_error(),
        motion.max_com_error(),
        motion.violations.len(),
        motion.joint_limits.min_clearance,
        motion.joint_limits.joint,
        motion.joint_limits.sample
    );
    println!("max joint speed {:.3} rad/s", motion.max_joint_speed);
    // The pelvis stays upright (its attitude level ranks below only the feet, CoM and limits).
    let tilt = (0..motion.len())
        .map(|k| {
            let q = motion.configuration(k);
            let (x, y) = (q[4], q[5]);
            (1.0 - 2.0 * (x * x + y * y)).clamp(-1.0, 1.0).acos()
        })
        .fold(0.0, f64::max);
    println!("largest pelvis tilt {:.3} deg", tilt.to_degrees());
    assert!(tilt < 2f64.to_radians());
    assert_eq!(motion.speed_limited_samples, 0);
    assert_eq!(motion.len(), pattern.len());
    assert_eq!(motion.q.len(), pattern.len() * model.nq);
    assert!(
        motion.violations.is_empty(),
        "{:?}",
        &motion.violations[..motion.violations.len().min(5)]
    );
    assert!(motion.max_foot_position_error() < 1e-3);
    assert!(motion.max_foot_rotation_error() < 0.01);
    assert!(motion.max_com_error() < 1e-3);
    assert!(motion.joint_limits.respected(), "{:?}", motion.joint_limits);
    // The robot really walked: the last pose is where the pattern ends.
    let end = motion.left_foot[motion.len() - 1];
    let goal = pattern.left_foot[pattern.len() - 1].position;
    assert!((end[0] - goal[0]).abs() < 1e-3 && goal[0] > 1.5);
}

#[test]
fn a_step_the_legs_cannot_follow_is_reported_with_its_error() {
    let model = Model::from_json_file(MODEL).unwrap();
    let mut params = pattern_params_for(&model).unwrap();
    // A CoM 0.2 m above the half-sitting height: the legs would have to stretch beyond the knee limit.
    params.preview.com_height += 0.2;
    let generator = PatternGenerator::new(params).unwrap();
    let pattern = generator.generate(&forward_walk(2, 0.2, 0.0)).unwrap();
    let tracking = TrackingParams {
        settle_iterations: 0,
        ..TrackingParams::default()
    };
    match track(&model, &pattern, &tracking) {
        Err(WalkError::InitialStance { com, .. }) => assert!(com > 0.1, "CoM error {com}"),
        other => panic!("expected an unreachable initial stance, got {other:?}"),
    }
    let tracking = TrackingParams {
        settle_iterations: 1,
        ..TrackingParams::default()
    };
    assert!(matches!(
        track(&model, &pattern, &tracking),
        Err(WalkError::InitialStance { .. })
    ));
}

#[test]
fn a_step_beyond_the_legs_reach_is_reported_sample_by_sample_with_its_error() {
    let model = Model::from_json_file(MODEL).unwrap();
    let mut params = pattern_params_for(&model).unwrap();
    // The pattern's own reach check is widened so that a 0.7 m step reaches the tracker: at the
    // half-sitting CoM height the legs span at most ≈ 0.5 m.
    params.reach.max_step_length = 1.0;
    let generator = PatternGenerator::new(params).unwrap();
    let pattern = generator.generate(&forward_walk(2, 0.7, 0.0)).unwrap();
    let tracking = TrackingParams::default();
    let motion = track(&model, &pattern, &tracking).unwrap();
    let worst = motion
        .violations
        .iter()
        .map(|v| v.position)
        .fold(0.0, f64::max);
    println!(
        "{} misses, worst {worst:.4} m; joints {:?}; speed {:.2} rad/s ({} samples limited)",
        motion.violations.len(),
        motion.joint_limits,
        motion.max_joint_speed,
        motion.speed_limited_samples
    );
    assert!(worst > 0.01, "worst miss {worst}");
    for v in &motion.violations {
        assert!(
            v.position > tracking.position_tolerance || v.rotation > tracking.rotation_tolerance
        );
        let recorded = match v.task {
            "com" => motion.com_error[v.sample],
            _ => motion.foot_position_error[v.sample],
        };
        assert!(v.position <= recorded + 1e-15, "{v:?} vs {recorded}");
    }
    // Whatever the stack asks for, the recorded configurations stay within the limits.
    assert!(
        motion.joint_limits.min_clearance >= 0.0,
        "{:?}",
        motion.joint_limits
    );
}

#[test]
fn tracking_parameters_are_checked() {
    let model = Model::from_json_file(MODEL).unwrap();
    let generator = PatternGenerator::new(pattern_params_for(&model).unwrap()).unwrap();
    let pattern = generator.generate(&forward_walk(2, 0.1, 0.0)).unwrap();
    let bad = TrackingParams {
        position_tolerance: f64::NAN,
        ..TrackingParams::default()
    };
    let message = track(&model, &pattern, &bad).unwrap_err().to_string();
    assert!(message.contains("position_tolerance"), "{message}");
}
