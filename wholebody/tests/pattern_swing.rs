//! Swing-foot trajectories: smooth lift-off and touch-down, apex at the step height, the stance
//! foot still, and orientations consistent with the yaw.

mod pattern_common;

use pattern_common::{generator, named_walks, walk_with_in_place_turn};
use vigil_wholebody::pattern::{Foot, Footstep, PhaseKind, Swing, wrap_angle};

fn swing() -> Swing {
    Swing {
        from: Footstep::new(Foot::Left, 0.0, 0.095, 0.0),
        to: Footstep::new(Foot::Left, 0.4, 0.15, 0.3),
        duration: 0.64,
        height: 0.05,
    }
}

#[test]
fn velocity_and_acceleration_vanish_at_lift_off_and_touch_down() {
    let swing = swing();
    for time in [0.0, swing.duration] {
        let state = swing.at(time);
        for value in state.velocity.iter().chain(&state.acceleration) {
            assert!(value.abs() < 1e-12, "at {time} s: {state:?}");
        }
        assert!(state.yaw_rate.abs() < 1e-12 && state.yaw_acceleration.abs() < 1e-12);
        assert!(state.position[2].abs() < 1e-12);
    }
    let end = swing.at(swing.duration);
    assert!((end.position[0] - 0.4).abs() < 1e-12 && (end.position[1] - 0.15).abs() < 1e-12);
    assert!((end.yaw - 0.3).abs() < 1e-12);
}

#[test]
fn velocities_and_accelerations_are_the_derivatives_of_the_positions() {
    let swing = swing();
    let h = 1e-6;
    for i in 1..40 {
        let t = swing.duration * i as f64 / 40.0;
        let (before, now, after) = (swing.at(t - h), swing.at(t), swing.at(t + h));
        for axis in 0..3 {
            let velocity = (after.position[axis] - before.position[axis]) / (2.0 * h);
            let acceleration = (after.velocity[axis] - before.velocity[axis]) / (2.0 * h);
            assert!(
                (velocity - now.velocity[axis]).abs() < 1e-6,
                "t {t}, axis {axis}"
            );
            assert!(
                (acceleration - now.acceleration[axis]).abs() < 1e-5,
                "t {t}, axis {axis}"
            );
        }
        let yaw_rate = (after.yaw - before.yaw) / (2.0 * h);
        assert!((yaw_rate - now.yaw_rate).abs() < 1e-6);
    }
}

#[test]
fn the_swing_apex_is_the_step_height_at_mid_swing() {
    let swing = swing();
    let apex = swing.at(0.5 * swing.duration).position[2];
    assert!((apex - 0.05).abs() < 1e-12);
    for i in 0..=100 {
        let z = swing.at(swing.duration * i as f64 / 100.0).position[2];
        assert!((0.0..=0.05 + 1e-12).contains(&z));
    }
}

#[test]
fn generated_feet_touch_down_at_rest_and_the_stance_foot_never_moves() {
    for (name, steps) in named_walks() {
        let pattern = generator().generate(&steps).unwrap();
        let period = pattern.sample_period;
        for phase in &pattern.phases {
            let PhaseKind::Single { step } = phase.kind else {
                continue;
            };
            let feet = |k: usize| match steps[step].foot {
                Foot::Left => (&pattern.left_foot[k], &pattern.right_foot[k]),
                Foot::Right => (&pattern.right_foot[k], &pattern.left_foot[k]),
            };
            // Touch-down is the first sample after the phase: the swing foot arrives at rest
            // (finite difference of the last two swing samples, O(T²) for a curve whose
            // velocity and acceleration vanish there).
            let (last, _) = feet(phase.end() - 1);
            let (landed, _) = feet(phase.end());
            for axis in 0..3 {
                let speed = (landed.position[axis] - last.position[axis]) / period;
                assert!(
                    speed.abs() < 1e-3,
                    "{name}, step {step}: axis {axis} speed {speed}"
                );
                assert_eq!(landed.velocity[axis], 0.0);
            }
            assert!((landed.position[0] - steps[step].x).abs() < 1e-12);
            assert!((landed.position[1] - steps[step].y).abs() < 1e-12);
            let stance = feet(phase.start).1.position;
            for k in phase.start..phase.end() {
                assert_eq!(feet(k).1.position, stance, "{name}: stance foot moved");
            }
        }
    }
}

#[test]
fn foot_quaternions_are_unit_yaw_rotations() {
    let pattern = generator().generate(&walk_with_in_place_turn()).unwrap();
    for state in pattern.left_foot.iter().chain(&pattern.right_foot) {
        let [w, x, y, z] = state.quaternion;
        assert!(((w * w + x * x + y * y + z * z) - 1.0).abs() < 1e-12);
        assert!(x == 0.0 && y == 0.0);
        assert!(wrap_angle(2.0 * z.atan2(w) - state.yaw).abs() < 1e-12);
    }
}

#[test]
fn yaw_turns_the_short_way_across_the_angle_wrap() {
    let swing = Swing {
        from: Footstep::new(Foot::Right, 0.0, 0.0, 3.0),
        to: Footstep::new(Foot::Right, 0.0, 0.0, -3.0),
        duration: 0.6,
        height: 0.05,
    };
    let middle = swing.at(0.3).yaw;
    assert!(
        (wrap_angle(middle) - std::f64::consts::PI).abs() < 1e-9,
        "{middle}"
    );
}
