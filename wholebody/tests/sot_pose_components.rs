//! A frame-pose task restricted to some of its six rows (position x, y, z, rotation vector
//! x, y, z; world frame) is exactly those rows of the full task, and in a stack it constrains
//! only them: an orientation-only task converges while the position stays free.

use nalgebra::{DMatrix, DVector, Isometry3, Translation3, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vigil_wholebody::kinematics::{forward_kinematics, integrate};
use vigil_wholebody::model::JointKind;
use vigil_wholebody::sot::{FramePoseTask, Level, PoseComponents, Stack, Task};
use vigil_wholebody::{Data, Frame, Model};

const MODEL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../datasets/robots/hrp2c/hrp2c.model.json"
);

/// A random configuration: free-joint position in a 2 m box, a random unit quaternion, every
/// hinge uniformly within its limits.
fn random_q(model: &Model, rng: &mut ChaCha8Rng) -> DVector<f64> {
    let mut q = model.qpos0.clone();
    for joint in &model.joints {
        let a = joint.qpos_adr;
        if joint.kind == JointKind::Free {
            for k in 0..3 {
                q[a + k] = rng.random_range(-1.0..1.0);
            }
            let turn = random_turn(rng, std::f64::consts::PI);
            q.rows_mut(a + 3, 4)
                .copy_from_slice(&[turn.w, turn.i, turn.j, turn.k]);
        } else {
            let [lo, hi] = joint.range.expect("every hrp2c hinge is limited");
            q[a] = rng.random_range(lo..hi);
        }
    }
    q
}

/// A rotation by up to `angle` rad about a random axis.
fn random_turn(rng: &mut ChaCha8Rng, angle: f64) -> UnitQuaternion<f64> {
    let v: Vector3<f64> = Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0));
    UnitQuaternion::from_scaled_axis(v.normalize() * rng.random_range(0.0..angle))
}

/// The error and Jacobian of `task` at `data`.
fn evaluate(model: &Model, data: &Data, task: &mut FramePoseTask) -> (DVector<f64>, DMatrix<f64>) {
    let m = task.dim();
    let (mut e, mut jac) = (DVector::zeros(m), DMatrix::zeros(m, model.nv));
    task.error(model, data, e.rows_mut(0, m)).unwrap();
    task.jacobian(model, data, jac.rows_mut(0, m)).unwrap();
    (e, jac)
}

#[test]
fn a_selection_has_as_many_rows_as_it_keeps() {
    assert_eq!(PoseComponents::all().dim(), 6);
    assert_eq!(PoseComponents::position().dim(), 3);
    assert_eq!(PoseComponents::orientation().dim(), 3);
    assert_eq!(
        PoseComponents::axes([true; 3], [true; 3]),
        PoseComponents::all()
    );
    assert_eq!(
        PoseComponents::axes([false; 3], [true; 3]),
        PoseComponents::orientation()
    );
    let some = PoseComponents::axes([false, false, true], [true, false, true]);
    assert_eq!(some.dim(), 3);
    assert_eq!(
        (0..7).filter(|&row| some.contains(row)).collect::<Vec<_>>(),
        [2, 3, 5]
    );
}

#[test]
fn selected_rows_are_exactly_the_rows_of_the_full_task_at_random_configurations() {
    let model = Model::from_json_file(MODEL).unwrap();
    let mut data = Data::new(&model);
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let frames = [
        Frame::Site(model.site_id("left_foot").unwrap()),
        Frame::Body(model.body_id("chest").unwrap()),
        Frame::Body(model.root_body),
    ];
    let selections = [
        (PoseComponents::position(), vec![0, 1, 2]),
        (PoseComponents::orientation(), vec![3, 4, 5]),
        (
            PoseComponents::axes([true, false, true], [false, true, false]),
            vec![0, 2, 4],
        ),
    ];
    for trial in 0..20 {
        let q = random_q(&model, &mut rng);
        forward_kinematics(&model, &mut data, q.as_slice()).unwrap();
        for &frame in &frames {
            let shift = Translation3::new(
                rng.random_range(-0.5..0.5),
                rng.random_range(-0.5..0.5),
                rng.random_range(-0.5..0.5),
            );
            let target = Isometry3::from_parts(shift, random_turn(&mut rng, 2.0));
            let mut full = FramePoseTask::new(&model, "full", frame, target);
            let (e_full, jac_full) = evaluate(&model, &data, &mut full);
            assert_eq!(e_full.len(), 6);
            for (components, rows) in &selections {
                let mut part =
                    FramePoseTask::with_components(&model, "part", frame, target, *components);
                let (e, jac) = evaluate(&model, &data, &mut part);
                assert_eq!(e.len(), rows.len());
                for (k, &row) in rows.iter().enumerate() {
                    assert_eq!(e[k], e_full[row], "trial {trial}, {frame:?}, row {row}");
                    assert_eq!(
                        jac.row(k),
                        jac_full.row(row),
                        "trial {trial}, {frame:?}, row {row}"
                    );
                }
            }
        }
    }
}

/// Runs `stack` from `q` for `steps` steps of `dt` seconds; returns the final configuration.
fn run(model: &Model, stack: &mut Stack, mut q: DVector<f64>, steps: usize) -> DVector<f64> {
    let (dt, mut data) = (0.01, Data::new(model));
    let (mut qdot, mut next) = (DVector::zeros(model.nv), q.clone());
    for _ in 0..steps {
        forward_kinematics(model, &mut data, q.as_slice()).unwrap();
        stack.solve(model, &data, &mut qdot).unwrap();
        integrate(
            model,
            q.as_slice(),
            qdot.as_slice(),
            dt,
            next.as_mut_slice(),
        )
        .unwrap();
        std::mem::swap(&mut q, &mut next);
    }
    q
}

#[test]
fn an_orientation_only_task_converges_from_a_random_offset_and_leaves_the_position_free() {
    let model = Model::from_json_file(MODEL).unwrap();
    let mut data = Data::new(&model);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let chest = Frame::Body(model.body_id("chest").unwrap());
    for trial in 0..3 {
        let q = model.keyframe("home").unwrap().clone();
        forward_kinematics(&model, &mut data, q.as_slice()).unwrap();
        let start = data.frame_pose(chest);
        let turned = Isometry3::from_parts(
            start.translation,
            random_turn(&mut rng, 0.5) * start.rotation,
        );
        let moved = Translation3::new(
            rng.random_range(-0.1..0.1),
            rng.random_range(-0.1..0.1),
            rng.random_range(-0.1..0.1),
        ) * start;
        // Level 0 turns the chest, level 1 moves it: both are reachable only if level 0
        // constrains no position row.
        let attitude = FramePoseTask::with_components(
            &model,
            "chest attitude",
            chest,
            turned,
            PoseComponents::orientation(),
        );
        let position = FramePoseTask::with_components(
            &model,
            "chest position",
            chest,
            moved,
            PoseComponents::position(),
        );
        let levels = vec![
            Level::new(vec![Box::new(attitude)], 10.0, 1e-3),
            Level::new(vec![Box::new(position)], 10.0, 1e-3),
        ];
        let mut stack = Stack::new(&model, levels).unwrap();
        let q = run(&model, &mut stack, q, 300);
        forward_kinematics(&model, &mut data, q.as_slice()).unwrap();
        let pose = data.frame_pose(chest);
        let turn_error = (pose.rotation * turned.rotation.inverse()).angle();
        let position_error = (pose.translation.vector - moved.translation.vector).norm();
        println!(
            "trial {trial}: after 3 s, chest turn error {turn_error:e} rad, position error {position_error:e} m"
        );
        assert!(turn_error < 1e-6, "trial {trial}: {turn_error:e} rad");
        assert!(position_error < 1e-6, "trial {trial}: {position_error:e} m");
    }
}
