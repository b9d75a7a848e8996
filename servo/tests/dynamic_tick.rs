//! `GazeWalk::step_sensed`, the dynamic mode's control tick, without a simulator: with the
//! stabiliser off and no deflection compensation it gives `step()`'s references to the bit;
//! the servos' reference and the stiffness are checked.

mod walking_common;

use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use vigil_servo::controller::{GazeController, GazeParams, GazeWalk, Schedule, ScheduleSample};
use vigil_wholebody::Model;
use vigil_wholebody::walk::{GRAVITY, Sensed};

fn walk(model: &Model) -> GazeWalk {
    let stepper = walking_common::stepper(model);
    let samples = (0..100)
        .map(|i| ScheduleSample {
            x: 0.01 * i as f64,
            y: 0.0,
            theta: 0.0,
            landmark: 0,
        })
        .collect();
    let schedule = Schedule::new(samples, 1).unwrap();
    let map = vec![Isometry3::translation(3.0, 0.0, 1.0)];
    let controller = GazeController::new(map, GazeParams::default()).unwrap();
    GazeWalk::new(stepper, schedule, controller).unwrap()
}

/// What ideal sensors read on the reference model standing on both feet (each carries half
/// the weight under its sole centre).
fn readings(model: &Model, q: &[f64]) -> Sensed {
    let r = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[3], q[4], q[5], q[6]));
    let up = r.inverse() * Vector3::new(0.0, 0.0, GRAVITY);
    let half = 0.5 * model.mass() * GRAVITY;
    Sensed {
        joint_pos: q[7..].to_vec(),
        joint_vel: vec![0.0; model.nv - 6],
        gyro: [0.0; 3],
        accel: [up.x, up.y, up.z],
        ft_left: [0.0, 0.0, -half, 0.0, 0.0, 0.0],
        ft_right: [0.0, 0.0, -half, 0.0, 0.0, 0.0],
    }
}

#[test]
fn without_the_stabiliser_a_sensed_tick_is_a_kinematic_tick() {
    let model = Model::from_json_file(walking_common::MODEL).unwrap();
    let (mut a, mut b) = (walk(&model), walk(&model));
    for _ in 0..200 {
        let sensed = readings(&model, b.stepper().q().as_slice());
        let ga = a.step().unwrap();
        let gb = b.step_sensed(&sensed, false).unwrap();
        assert_eq!(ga, gb);
        assert_eq!(a.stepper().q().as_slice(), b.stepper().q().as_slice());
        assert_eq!(b.servo_reference(), b.stepper().q().as_slice());
    }
    let (e, s) = b.estimate().unwrap();
    assert_eq!(e.contacts, [true, true]);
    assert!(s.dcm_error.iter().all(|x| x.is_finite()));
}

#[test]
fn the_deflection_compensation_leads_the_servos_and_checks_its_stiffness() {
    let model = Model::from_json_file(walking_common::MODEL).unwrap();
    let mut w = walk(&model);
    assert!(w.set_servo_stiffness(Some(vec![1500.0; 3]), 0.5).is_err());
    assert!(
        w.set_servo_stiffness(Some(vec![1500.0; model.nv]), f64::NAN)
            .is_err()
    );
    w.set_servo_stiffness(Some(vec![1500.0; model.nv]), 0.5)
        .unwrap();
    for _ in 0..100 {
        let sensed = readings(&model, w.stepper().q().as_slice());
        w.step_sensed(&sensed, true).unwrap();
    }
    // Standing on bent knees: the knees' references lead by the weight's static torque / k
    // (knee flexion is positive, the weight flexes them: the reference is straighter).
    let knee = model.joints[model.joint_id("right_knee").unwrap()].qpos_adr;
    let lead = w.servo_reference()[knee] - w.stepper().q()[knee];
    println!("right knee lead {:.3}°", lead.to_degrees());
    assert!(
        lead < -0.1f64.to_radians() && lead > -5f64.to_radians(),
        "{lead}"
    );
}
