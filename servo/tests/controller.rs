//! The gaze controller's parts against what they must do, each checked against an independent
//! computation: the schedule against a brute-force nearest sample, the prediction against the
//! true projection of a static landmark seen from a moving camera, hold/release against their
//! timers, and the continuity term against its closed form.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use vigil_servo::controller::{
    GazeCommand, GazeController, GazeParams, Schedule, ScheduleSample, Sighting,
};
use vigil_servo::predict::PoseSource;

fn pose(t: [f64; 3], w: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(t[0], t[1], t[2]),
        UnitQuaternion::from_scaled_axis(Vector3::new(w[0], w[1], w[2])),
    )
}

/// The centre of a landmark at `w_m_o` seen from `w_m_c`, normalised (the independent truth).
fn seen(w_m_o: &Isometry3<f64>, w_m_c: &Isometry3<f64>) -> [f64; 2] {
    let p = w_m_c.inverse_transform_point(&Point3::from(w_m_o.translation.vector));
    [p.x / p.z, p.y / p.z]
}

fn sighting(w_m_o: &Isometry3<f64>, w_m_c: &Isometry3<f64>) -> Sighting {
    Sighting::new(seen(w_m_o, w_m_c), Some(w_m_c.inverse() * w_m_o))
}

fn error(frame: &vigil_servo::controller::GazeFrame) -> [f64; 2] {
    match frame.command {
        GazeCommand::Centering { error, .. } => error,
        other => panic!("expected centering, got {other:?}"),
    }
}

#[test]
fn the_schedule_moves_forward_and_tells_an_in_place_turn_by_its_heading() {
    // A path out along x, an in-place turn at x = 1 (landmark 0 → 1 halfway through the turn),
    // and back along x: the way back passes the way out, which only the forward cursor and the
    // heading tell apart.
    let mut samples = Vec::new();
    for i in 0..=100 {
        samples.push(ScheduleSample {
            x: i as f64 * 0.01,
            y: 0.0,
            theta: 0.0,
            landmark: 0,
        });
    }
    for i in 1..=50 {
        let theta = std::f64::consts::PI * i as f64 / 50.0;
        samples.push(ScheduleSample {
            x: 1.0,
            y: 0.0,
            theta,
            landmark: usize::from(i > 25),
        });
    }
    for i in 1..=100 {
        samples.push(ScheduleSample {
            x: 1.0 - i as f64 * 0.01,
            y: 0.0,
            theta: std::f64::consts::PI,
            landmark: 2,
        });
    }
    let mut schedule = Schedule::new(samples.clone(), 3).unwrap();
    // The brute force: the nearest sample in (x, y, θ) within the window from the cursor.
    let brute = |cursor: usize, x: f64, y: f64, h: f64| {
        let hi = samples.len().min(cursor + Schedule::WINDOW);
        (cursor..hi)
            .min_by(|&a, &b| {
                let c = |s: &ScheduleSample| {
                    let d = (s.theta - h + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                        - std::f64::consts::PI;
                    (s.x - x).hypot(s.y - y) + Schedule::HEADING_WEIGHT * d.abs()
                };
                c(&samples[a]).total_cmp(&c(&samples[b]))
            })
            .unwrap()
    };
    let mut expect = Vec::new();
    let mut got = Vec::new();
    let mut cursor = 0;
    for k in 0..=300 {
        // the robot runs the path with a 1 cm offset and a small heading error (never halfway
        // between two samples of the turn, where rounding would pick)
        let (x, y, h) = if k <= 100 {
            (k as f64 * 0.01, 0.01, 0.02)
        } else if k <= 200 {
            (
                1.0,
                0.01,
                std::f64::consts::PI * (k - 100) as f64 / 100.0 + 0.004,
            )
        } else {
            (1.0 - (k - 200) as f64 * 0.01, 0.01, -3.1)
        };
        cursor = brute(cursor, x, y, h);
        expect.push(samples[cursor].landmark);
        got.push(schedule.at(x, y, h));
        assert_eq!(schedule.cursor(), cursor, "step {k}");
    }
    assert_eq!(got, expect);
    assert_eq!(got[50], 0);
    assert_eq!(got[140], 0, "early in the turn: still landmark 0");
    assert_eq!(got[170], 1, "late in the turn: landmark 1");
    assert_eq!(got[250], 2, "on the way back, not the way out");
    assert!(Schedule::new(vec![], 1).is_err());
    assert!(Schedule::new(vec![samples[0]], 0).is_err());
}

#[test]
fn a_lost_landmark_is_predicted_where_it_is_then_held_then_released() {
    let w_m_o = pose([3.0, 0.4, 1.2], [0.0, 0.0, 0.0]);
    let params = GazeParams::default();
    let mut c = GazeController::new(vec![w_m_o, pose([0.0, 3.0, 1.0], [0.0; 3])], params).unwrap();
    // A camera looking along world x (optical z), moving and turning while the landmark is lost.
    let looking = UnitQuaternion::from_euler_angles(
        -std::f64::consts::FRAC_PI_2,
        0.0,
        -std::f64::consts::FRAC_PI_2,
    );
    let camera = |t: f64| {
        Isometry3::from_parts(
            Translation3::new(0.3 * t, 0.05 * t, 1.2),
            UnitQuaternion::from_euler_angles(0.0, 0.0, 0.1 * t) * looking,
        )
    };
    let f = c
        .frame(0.0, 0, &camera(0.0), Some(&sighting(&w_m_o, &camera(0.0))))
        .unwrap();
    assert_eq!(f.source, PoseSource::Measured);
    let truth0 = seen(&w_m_o, &camera(0.0));
    assert!((f.feature.unwrap()[0] - truth0[0]).abs() < 1e-12);
    assert!((f.depth.unwrap() - (camera(0.0).inverse() * w_m_o).translation.z).abs() < 1e-12);
    // Lost from t = 0: predicted (and right) until PREDICT, held until... no: HOLD counts from
    // the last sighting, so past PREDICT (3 s > HOLD) it is released at once.
    for k in 1..=90 {
        let t = k as f64 / 30.0;
        let f = c.frame(t, 0, &camera(t), None).unwrap();
        assert_eq!(f.source, PoseSource::Predicted, "t = {t}");
        let truth = seen(&w_m_o, &camera(t));
        let got = f.feature.unwrap();
        assert!(
            (got[0] - truth[0]).abs() < 1e-9 && (got[1] - truth[1]).abs() < 1e-9,
            "t = {t}: {got:?} vs {truth:?}"
        );
    }
    let f = c.frame(3.05, 0, &camera(3.05), None).unwrap();
    assert_eq!(f.command, GazeCommand::Release);
    // With PREDICT below HOLD: past PREDICT the last features are held, then released.
    let params = GazeParams {
        predict: 0.2,
        hold: 0.5,
        ..GazeParams::default()
    };
    let mut c = GazeController::new(vec![w_m_o], params).unwrap();
    c.frame(0.0, 0, &camera(0.0), Some(&sighting(&w_m_o, &camera(0.0))))
        .unwrap();
    assert_eq!(
        c.frame(0.1, 0, &camera(0.1), None).unwrap().source,
        PoseSource::Predicted
    );
    assert_eq!(
        c.frame(0.3, 0, &camera(0.3), None).unwrap().command,
        GazeCommand::Hold
    );
    assert_eq!(
        c.frame(0.6, 0, &camera(0.6), None).unwrap().command,
        GazeCommand::Release
    );
    // A prediction behind the camera releases at once.
    let mut c = GazeController::new(vec![w_m_o], GazeParams::default()).unwrap();
    c.frame(0.0, 0, &camera(0.0), Some(&sighting(&w_m_o, &camera(0.0))))
        .unwrap();
    let behind = Isometry3::from_parts(Translation3::new(4.0, 0.4, 1.2), looking);
    assert_eq!(
        c.frame(0.1, 0, &behind, None).unwrap().command,
        GazeCommand::Release
    );
}

#[test]
fn after_a_switch_the_new_landmark_is_predicted_from_its_map_pose_and_the_error_stays_continuous() {
    let a = pose([3.0, 0.2, 1.2], [0.0; 3]);
    let b = pose([2.5, -1.5, 1.0], [0.0; 3]);
    let looking = UnitQuaternion::from_euler_angles(
        -std::f64::consts::FRAC_PI_2,
        0.0,
        -std::f64::consts::FRAC_PI_2,
    );
    let camera = Isometry3::from_parts(Translation3::new(0.0, 0.0, 1.2), looking);
    let mu = 4.0;
    let mut c = GazeController::new(
        vec![a, b],
        GazeParams {
            mu,
            ..GazeParams::default()
        },
    )
    .unwrap();
    let before = error(
        &c.frame(1.0, 0, &camera, Some(&sighting(&a, &camera)))
            .unwrap(),
    );
    // B guides from t = 1.1, not yet seen: predicted from its map pose, the jump taken out.
    let f = c.frame(1.1, 1, &camera, None).unwrap();
    assert_eq!(f.source, PoseSource::Predicted);
    let truth_b = seen(&b, &camera);
    let fb = f.feature.unwrap();
    assert!((fb[0] - truth_b[0]).abs() < 1e-12 && (fb[1] - truth_b[1]).abs() < 1e-12);
    let at_switch = error(&f);
    assert!((at_switch[0] - before[0]).abs() < 1e-12 && (at_switch[1] - before[1]).abs() < 1e-12);
    // Then e − exp(−μ (t − t_s)) (e(t_s) − e_fed(t_s⁻)), B seen and still.
    let jump = [truth_b[0] - before[0], truth_b[1] - before[1]];
    for k in 1..=30 {
        let t = 1.1 + k as f64 / 30.0;
        let fed = error(
            &c.frame(t, 1, &camera, Some(&sighting(&b, &camera)))
                .unwrap(),
        );
        let w = (-mu * (t - 1.1)).exp();
        for i in 0..2 {
            assert!(
                (fed[i] - (truth_b[i] - w * jump[i])).abs() < 1e-12,
                "t = {t}"
            );
        }
    }
    // Without continuity the error fed is the feature itself at once.
    let mut c = GazeController::new(
        vec![a, b],
        GazeParams {
            continuity: false,
            ..GazeParams::default()
        },
    )
    .unwrap();
    c.frame(1.0, 0, &camera, Some(&sighting(&a, &camera)))
        .unwrap();
    let fed = error(&c.frame(1.1, 1, &camera, None).unwrap());
    assert!((fed[0] - truth_b[0]).abs() < 1e-12);
    // Bad input is refused, naming what.
    let e = c.frame(1.2, 2, &camera, None).unwrap_err().to_string();
    assert!(e.contains("guiding landmark"), "{e}");
    let nan = Sighting::new([f64::NAN, 0.0], None);
    let e = c
        .frame(1.2, 0, &camera, Some(&nan))
        .unwrap_err()
        .to_string();
    assert!(e.contains("sighting centre"), "{e}");
    assert!(GazeController::new(vec![], GazeParams::default()).is_err());
    assert!(
        GazeController::new(
            vec![a],
            GazeParams {
                hold: f64::NAN,
                ..GazeParams::default()
            }
        )
        .is_err()
    );
}
