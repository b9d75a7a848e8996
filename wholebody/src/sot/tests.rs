//! The stack of tasks as a specification: strict priority, convergence, bad levels.

use super::{
    ComTask, FramePoseTask, GazeTask, JointLimitTask, Level, PostureTask, SolveMode, SotError,
    Stack, Task,
};
use crate::kinematics::{com, forward_kinematics, integrate};
use crate::model::{Data, Frame, JointKind, Model};
use nalgebra::{DMatrix, DVector, Isometry3, Translation3, UnitQuaternion, Vector3};

const MODEL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../datasets/robots/hrp2c/hrp2c.model.json"
);

/// A small deterministic generator (xorshift) so the unit tests need no dev-dependency.
struct Noise(u64);

impl Noise {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// The home pose with every hinge moved by up to ±`spread` rad (kept inside its limits) and
/// the pelvis shifted and turned a little.
fn perturbed_home(model: &Model, noise: &mut Noise, spread: f64) -> DVector<f64> {
    let mut q = model.keyframe("home").unwrap().clone();
    for joint in &model.joints {
        let a = joint.qpos_adr;
        if joint.kind == JointKind::Free {
            for k in 0..3 {
                q[a + k] += noise.uniform(-0.05, 0.05);
            }
            let turn = UnitQuaternion::from_euler_angles(
                noise.uniform(-0.1, 0.1),
                noise.uniform(-0.1, 0.1),
                noise.uniform(-0.5, 0.5),
            );
            q.rows_mut(a + 3, 4)
                .copy_from_slice(&[turn.w, turn.i, turn.j, turn.k]);
        } else {
            let [lo, hi] = joint.range.unwrap();
            q[a] = (q[a] + noise.uniform(-spread, spread)).clamp(lo, hi);
        }
    }
    q
}

fn site(model: &Model, name: &str) -> Frame {
    Frame::Site(model.site_id(name).unwrap())
}

fn feet_and_com(model: &Model, data: &Data, offset: &mut impl FnMut() -> f64) -> Level {
    let mut tasks: Vec<Box<dyn Task>> = Vec::new();
    for foot in ["left_foot", "right_foot"] {
        let frame = site(model, foot);
        let pose = data.frame_pose(frame);
        let target = Isometry3::from_parts(
            Translation3::from(
                pose.translation.vector + Vector3::new(offset(), offset(), offset()),
            ),
            UnitQuaternion::from_scaled_axis(Vector3::new(offset(), offset(), offset()))
                * pose.rotation,
        );
        tasks.push(Box::new(FramePoseTask::new(model, foot, frame, target)));
    }
    let target = com(model, data) + Vector3::new(offset(), offset(), offset());
    tasks.push(Box::new(ComTask::new(model, target, false)));
    Level::new(tasks, 10.0, 1e-3)
}

fn gaze_level(model: &Model, data: &Data) -> Level {
    let frame = Frame::Camera(model.camera_id("head_camera").unwrap());
    let pose = data.frame_pose(frame);
    let target = Isometry3::from_parts(
        Translation3::from(pose.translation.vector + Vector3::new(0.02, 0.03, -0.02)),
        UnitQuaternion::from_euler_angles(0.0, 0.1, 0.2) * pose.rotation,
    );
    Level::new(
        vec![Box::new(FramePoseTask::new(model, "gaze", frame, target))],
        5.0,
        1e-2,
    )
}

fn posture_level(model: &Model) -> Level {
    let home = model.keyframe("home").unwrap().clone();
    Level::new(vec![Box::new(PostureTask::new(model, home))], 1.0, 1e-2)
}

#[test]
fn lower_levels_never_change_the_velocity_of_higher_ones() {
    let model = Model::from_json_file(MODEL).unwrap();
    let mut data = Data::new(&model);
    let mut noise = Noise(0x5eed);
    let (mut worst, mut smallest_change) = (0.0_f64, f64::INFINITY);
    for _ in 0..20 {
        let q = perturbed_home(&model, &mut noise, 0.3);
        forward_kinematics(&model, &mut data, q.as_slice()).unwrap();
        let offsets: Vec<f64> = (0..15).map(|_| noise.uniform(-0.02, 0.02)).collect();
        let top = || {
            let mut next = offsets.iter().copied();
            feet_and_com(&model, &data, &mut || next.next().unwrap())
        };
        let mut alone = Stack::new(&model, vec![top()]).unwrap();
        let mut full = Stack::new(
            &model,
            vec![top(), gaze_level(&model, &data), posture_level(&model)],
        )
        .unwrap();
        let (mut qdot_alone, mut qdot_full) = (DVector::zeros(model.nv), DVector::zeros(model.nv));
        alone.solve(&model, &data, &mut qdot_alone).unwrap();
        full.solve(&model, &data, &mut qdot_full).unwrap();
        let j1 = alone.jacobian(0);
        worst = worst.max((&j1 * &qdot_full - &j1 * &qdot_alone).amax());
        smallest_change = smallest_change.min((&qdot_full - &qdot_alone).amax());
    }
    println!("largest change of J1 q̇ when levels 2 and 3 are added: {worst:e}");
    assert!(
        worst < 1e-10,
        "J1 q̇ changed by {worst:e} when levels 2 and 3 were added"
    );
    assert!(
        smallest_change > 1e-3,
        "levels 2 and 3 did not act ({smallest_change:e})"
    );
}

#[test]
fn an_undamped_top_level_is_achieved_exactly() {
    let model = Model::from_json_file(MODEL).unwrap();
    let mut data = Data::new(&model);
    let mut noise = Noise(7);
    let q = perturbed_home(&model, &mut noise, 0.3);
    forward_kinematics(&model, &mut data, q.as_slice()).unwrap();
    let mut level = feet_and_com(&model, &data, &mut || noise.uniform(-0.02, 0.02));
    level.damping = 0.0;
    let gain = level.gain;
    let mut stack = Stack::new(&model, vec![level, posture_level(&model)]).unwrap();
    let mut qdot = DVector::zeros(model.nv);
    stack.solve(&model, &data, &mut qdot).unwrap();
    let achieved = stack.jacobian(0) * &qdot;
    let wanted = stack.error(0) * -gain;
    assert!((achieved - wanted).amax() < 1e-9);
}

/// One explicit step `q ← integrate(q, q̇, dt)`, through the spare buffer `next`.
fn advance(
    model: &Model,
    q: &mut DVector<f64>,
    next: &mut DVector<f64>,
    qdot: &DVector<f64>,
    dt: f64,
) {
    integrate(
        model,
        q.as_slice(),
        qdot.as_slice(),
        dt,
        next.as_mut_slice(),
    )
    .unwrap();
    std::mem::swap(q, next);
}

#[test]
fn feet_and_com_converge_from_random_offsets_while_the_gaze_improves() {
    let model = Model::from_json_file(MODEL).unwrap();
    let mut data = Data::new(&model);
    let mut noise = Noise(11);
    let dt = 0.005;
    for trial in 0..3 {
        let mut q = perturbed_home(&model, &mut noise, 0.2);
        forward_kinematics(&model, &mut data, q.as_slice()).unwrap();
        let top = feet_and_com(&model, &data, &mut || noise.uniform(-0.02, 0.02));
        let gaze = gaze_level(&model, &data);
        let mut stack = Stack::new(&model, vec![top, gaze, posture_level(&model)]).unwrap();
        let mut qdot = DVector::zeros(model.nv);
        let mut next = q.clone();
        stack.solve(&model, &data, &mut qdot).unwrap();
        let gaze_start = stack.error(1).amax();
        for _ in 0..400 {
            forward_kinematics(&model, &mut data, q.as_slice()).unwrap();
            stack.solve(&model, &data, &mut qdot).unwrap();
            advance(&model, &mut q, &mut next, &qdot, dt);
        }
        forward_kinematics(&model, &mut data, q.as_slice()).unwrap();
        stack.solve(&model, &data, &mut qdot).unwrap();
        let top_error = stack.error(0).amax();
        let gaze_error = stack.error(1).amax();
        println!(
            "trial {trial}: after 2 s, feet/CoM error {top_error:e}, gaze error {gaze_error:e}"
        );
        assert!(
            top_error < 1e-6,
            "trial {trial}: feet/CoM error {top_error:e} after 2 s"
        );
        // The gaze level is only as achievable as level 0 lets it be: it must improve a lot,
        // not necessarily vanish.
        assert!(
            gaze_error < 0.02 * gaze_start,
            "trial {trial}: gaze error {gaze_error:e} after 2 s (from {gaze_start:e})"
        );
    }
}

#[test]
fn task_targets_can_be_moved_through_the_stack() {
    let model = Model::from_json_file(MODEL).unwrap();
    let data = Data::new(&model);
    let mut stack = Stack::new(&model, vec![gaze_level(&model, &data)]).unwrap();
    assert!(stack.task_mut::<ComTask>(0, 0).is_none());
    let gaze = stack.task_mut::<FramePoseTask>(0, 0).unwrap();
    gaze.target = Isometry3::identity();
    assert!(stack.task_mut::<FramePoseTask>(1, 0).is_none());
}

#[test]
fn empty_levels_and_bad_gains_are_rejected() {
    let model = Model::from_json_file(MODEL).unwrap();
    let err = Stack::new(&model, vec![Level::new(Vec::new(), 1.0, 0.0)])
        .err()
        .unwrap();
    assert_eq!(err.to_string(), "level 0: has no task rows");
    let bad = Level::new(
        vec![Box::new(ComTask::new(&model, Vector3::zeros(), true))],
        f64::NAN,
        0.0,
    );
    let err = Stack::new(&model, vec![posture_level(&model), bad])
        .err()
        .unwrap();
    assert!(matches!(err, SotError::Level { level: 1, .. }), "{err}");
}

#[test]
fn joint_limits_above_a_posture_beyond_them_keep_every_joint_in_range() {
    let model = Model::from_json_file(MODEL).unwrap();
    let mut data = Data::new(&model);
    let mut q = model.keyframe("home").unwrap().clone();
    // A posture 0.3 rad beyond every upper limit.
    let mut beyond = q.clone();
    for joint in model.joints.iter().filter(|j| j.kind != JointKind::Free) {
        beyond[joint.qpos_adr] = joint.range.unwrap()[1] + 0.3;
    }
    let margin = 0.05;
    let limits = Level::new(
        vec![Box::new(JointLimitTask::new(&model, margin))],
        20.0,
        0.0,
    );
    let posture = Level::new(vec![Box::new(PostureTask::new(&model, beyond))], 2.0, 1e-2);
    let mut stack = Stack::new(&model, vec![limits, posture]).unwrap();
    let (mut qdot, mut next) = (DVector::zeros(model.nv), q.clone());
    let mut worst = f64::NEG_INFINITY;
    for _ in 0..600 {
        forward_kinematics(&model, &mut data, q.as_slice()).unwrap();
        stack.solve(&model, &data, &mut qdot).unwrap();
        advance(&model, &mut q, &mut next, &qdot, 0.005);
        for joint in model.joints.iter().filter(|j| j.kind != JointKind::Free) {
            worst = worst.max(q[joint.qpos_adr] - joint.range.unwrap()[1]);
        }
    }
    println!("joint limits vs a posture 0.3 rad beyond: worst q − upper limit {worst:e} rad");
    assert!(
        worst < 0.0,
        "a joint exceeded its upper limit by {worst:e} rad"
    );
    // The posture pulled every joint to the edge of its margin, which it approaches without
    // crossing.
    for joint in model.joints.iter().filter(|j| j.kind != JointKind::Free) {
        let [lo, hi] = joint.range.unwrap();
        let depth = q[joint.qpos_adr] - (hi - margin.min(0.5 * (hi - lo)));
        assert!(
            depth <= 1e-12 && depth > -0.01,
            "{}: {depth:e} from the margin's edge",
            joint.name
        );
    }
}

/// The bounds are one-sided: a joint held at its bound follows a lower level that pulls it
/// away at once (an equality task in a buffer zone pinned it on the buffer's edge), and the
/// velocity has no jump when a bound takes over or lets go.
#[test]
fn joint_limits_let_go_of_a_joint_pulled_away_and_keep_the_velocity_continuous() {
    let model = Model::from_json_file(MODEL).unwrap();
    let mut data = Data::new(&model);
    let home = model.keyframe("home").unwrap().clone();
    let mut beyond = home.clone();
    for joint in model.joints.iter().filter(|j| j.kind != JointKind::Free) {
        beyond[joint.qpos_adr] = joint.range.unwrap()[1] + 0.3;
    }
    let limits = Level::new(vec![Box::new(JointLimitTask::new(&model, 0.05))], 20.0, 0.0);
    let posture = Level::new(vec![Box::new(PostureTask::new(&model, beyond))], 2.0, 1e-2);
    let mut stack = Stack::new(&model, vec![limits, posture]).unwrap();
    let (mut q, mut next) = (home.clone(), home.clone());
    let (mut qdot, mut previous) = (DVector::zeros(model.nv), DVector::zeros(model.nv));
    let (ticks, dt) = (1200, 0.005);
    let (mut largest_jump, mut fastest) = (0.0_f64, 0.0_f64);
    let mut active_before_release = 0;
    for k in 0..ticks {
        if k == ticks / 2 {
            // The posture's target goes back home: every joint must leave its bound.
            active_before_release = stack
                .task_mut::<JointLimitTask>(0, 0)
                .unwrap()
                .active_rows();
            stack
                .task_mut::<PostureTask>(1, 0)
                .unwrap()
                .target
                .copy_from(&home);
        }
        forward_kinematics(&model, &mut data, q.as_slice()).unwrap();
        stack.solve(&model, &data, &mut qdot).unwrap();
        if k > 0 && k != ticks / 2 {
            largest_jump = largest_jump.max((&qdot - &previous).amax());
        }
        fastest = fastest.max(qdot.amax());
        previous.copy_from(&qdot);
        advance(&model, &mut q, &mut next, &qdot, dt);
    }
    let joints = || model.joints.iter().filter(|j| j.kind != JointKind::Free);
    let worst_return = joints()
        .map(|j| (q[j.qpos_adr] - home[j.qpos_adr]).abs())
        .fold(0.0_f64, f64::max);
    let travel = joints()
        .map(|j| (j.range.unwrap()[1] - 0.05 - home[j.qpos_adr]).abs())
        .fold(0.0_f64, f64::max);
    println!(
        "{active_before_release} bounds active before the release; largest velocity change per \
         tick {largest_jump:e} rad/s (fastest joint {fastest:e} rad/s); farthest joint from home after the release {worst_return:e} rad"
    );
    assert!(active_before_release > 20, "{active_before_release}");
    // Back home at the posture's rate (2/s for 3 s: e⁻⁶ of the travel left), not held at the
    // bound's edge.
    assert!(
        worst_return < 2.0 * (-6.0_f64).exp() * travel,
        "{worst_return:e} rad from home after a travel of {travel} rad"
    );
    // Under a bound the velocity decays by λ·dt = 10 % per tick; a bound switching on without
    // continuity replaces the joint's whole velocity at once.
    assert!(
        largest_jump < 0.15 * fastest,
        "{largest_jump:e} rad/s in one tick (fastest {fastest:e} rad/s)"
    );
}

/// Eq. (7) written out densely with nalgebra (an independent oracle: explicit inverse of
/// `J̃J̃ᵀ + k²I`, nalgebra's SVD pseudo-inverse for the projector, no active-row packing).
fn eq7_dense(levels: &[(DMatrix<f64>, DVector<f64>, f64, f64)], n: usize) -> DVector<f64> {
    let mut qdot = DVector::zeros(n);
    let mut projector = DMatrix::identity(n, n);
    for (jac, error, gain, damping) in levels {
        let projected = jac * &projector;
        let m = jac.nrows();
        let gram = &projected * projected.transpose() + DMatrix::identity(m, m) * damping.powi(2);
        let residual = -error * *gain - jac * &qdot;
        // P·J̃ᵀ = J̃ᵀ exactly; multiplying by P keeps rounding out of the higher levels.
        qdot += &projector * projected.transpose() * gram.try_inverse().unwrap() * residual;
        let pinv = projected.clone().pseudo_inverse(1e-9).unwrap();
        projector -= pinv * projected;
    }
    qdot
}

#[test]
fn solve_matches_eq7_written_out_densely() {
    let model = Model::from_json_file(MODEL).unwrap();
    let mut data = Data::new(&model);
    let mut noise = Noise(0xd3e5);
    let (mut worst, mut to_reference) = (0.0_f64, 0.0_f64);
    for _ in 0..20 {
        let q = perturbed_home(&model, &mut noise, 0.3);
        forward_kinematics(&model, &mut data, q.as_slice()).unwrap();
        let top = feet_and_com(&model, &data, &mut || noise.uniform(-0.02, 0.02));
        let levels = vec![top, gaze_level(&model, &data), posture_level(&model)];
        let mut stack = Stack::new(&model, levels).unwrap();
        let mut qdot = DVector::zeros(model.nv);
        stack.solve(&model, &data, &mut qdot).unwrap();
        let dense: Vec<_> = stack
            .levels()
            .iter()
            .enumerate()
            .map(|(i, level)| {
                let (jac, error) = (stack.jacobian(i).clone(), stack.error(i).clone());
                (jac, error, level.gain, level.damping)
            })
            .collect();
        let expected = eq7_dense(&dense, model.nv);
        worst = worst.max((&qdot - &expected).amax() / expected.amax());
        let mut slow = DVector::zeros(model.nv);
        stack.set_mode(SolveMode::Reference);
        stack.solve(&model, &data, &mut slow).unwrap();
        to_reference = to_reference.max((&qdot - &slow).amax() / slow.amax());
    }
    println!(
        "solve vs dense eq. (7): largest relative difference {worst:e}; \
         vs the reference path {to_reference:e}"
    );
    assert!(worst < 1e-9, "relative difference {worst:e}");
    assert!(
        to_reference < 1e-10,
        "to the reference path: {to_reference:e}"
    );
}

#[test]
fn selection_tasks_report_the_rows_their_jacobian_writes() {
    let model = Model::from_json_file(MODEL).unwrap();
    let mut data = Data::new(&model);
    let mut noise = Noise(0x5e1ec7);
    let home = model.keyframe("home").unwrap().clone();
    // Near the limits (spread 1 rad, clamped into range) so that many joint-limit rows are active.
    let mut tasks: Vec<Box<dyn Task>> = vec![
        Box::new(PostureTask::new(&model, home)),
        Box::new(JointLimitTask::new(&model, 0.2)),
    ];
    let mut active = 0;
    for _ in 0..50 {
        let q = perturbed_home(&model, &mut noise, 1.0);
        forward_kinematics(&model, &mut data, q.as_slice()).unwrap();
        // A velocity that violates many bounds activates their rows.
        let qdot = DVector::from_fn(model.nv, |_, _| noise.uniform(-20.0, 20.0));
        for task in &mut tasks {
            task.reset_bounds();
            task.enforce_bounds(&model, &data, &qdot, 20.0);
        }
        for task in &mut tasks {
            let m = task.dim();
            let mut columns = vec![Some(usize::MAX); m];
            assert!(task.selection(&model, &data, &mut columns));
            let mut jac = DMatrix::from_element(m, model.nv, f64::NAN);
            task.jacobian(&model, &data, jac.rows_mut(0, m)).unwrap();
            let mut expected = DMatrix::zeros(m, model.nv);
            for (r, c) in columns.iter().enumerate() {
                if let Some(j) = *c {
                    expected[(r, j)] = 1.0;
                    active += 1;
                }
            }
            assert_eq!(jac, expected, "task {}", task.name());
        }
    }
    println!("{active} selected rows checked");
    // Dense tasks do not claim to be selections.
    let frame = site(&model, "left_foot");
    let pose = FramePoseTask::new(&model, "foot", frame, *data.frame_pose(frame));
    assert!(!pose.selection(&model, &data, &mut [None; 6]));
}

#[test]
fn every_form_of_a_damped_selection_as_last_level_matches_the_reference_path() {
    let model = Model::from_json_file(MODEL).unwrap();
    let mut data = Data::new(&model);
    let mut noise = Noise(0xda3bed);
    let home = model.keyframe("home").unwrap().clone();
    // A posture (30 distinct coordinates, 6 left: the block-inverse path), the same posture
    // twice (a coordinate selected twice: factored directly) and joint limits alone (fewer
    // selected than left: factored directly).
    let lasts: [fn(&Model, &DVector<f64>) -> Level; 3] = [
        |model, home| {
            Level::new(
                vec![Box::new(PostureTask::new(model, home.clone()))],
                1.0,
                1e-2,
            )
        },
        |model, home| {
            Level::new(
                vec![
                    Box::new(PostureTask::new(model, home.clone())),
                    Box::new(PostureTask::new(model, home.clone() * 0.5)),
                ],
                1.0,
                1e-2,
            )
        },
        |model, _| Level::new(vec![Box::new(JointLimitTask::new(model, 0.3))], 1.0, 1e-2),
    ];
    for (which, last) in lasts.iter().enumerate() {
        let mut worst = 0.0_f64;
        for _ in 0..20 {
            let q = perturbed_home(&model, &mut noise, 0.6);
            forward_kinematics(&model, &mut data, q.as_slice()).unwrap();
            let mut offset = || noise.uniform(-0.02, 0.02);
            let top = feet_and_com(&model, &data, &mut offset);
            let mut fast = Stack::new(
                &model,
                vec![top, gaze_level(&model, &data), last(&model, &home)],
            )
            .unwrap();
            let (mut q_fast, mut q_reference) =
                (DVector::zeros(model.nv), DVector::zeros(model.nv));
            fast.solve(&model, &data, &mut q_fast).unwrap();
            fast.set_mode(SolveMode::Reference);
            fast.solve(&model, &data, &mut q_reference).unwrap();
            worst = worst.max((&q_fast - &q_reference).amax() / q_reference.amax());
        }
        println!("last level {which}: largest relative difference to the reference {worst:e}");
        assert!(worst < 1e-9, "last level {which}: {worst:e}");
    }
}

/// Eq. (7) by nalgebra's SVD of each projected Jacobian, with the stack's rank decisions
/// written out (singular values below 1e-6 σ_max dropped; a level whose projected rows are
/// all below 1e-8 of its rows skipped): the oracle of rank-deficient and undamped levels,
/// whose Gram matrix [`eq7_dense`] cannot invert.
fn eq7_svd(levels: &[(DMatrix<f64>, DVector<f64>, f64, f64)], n: usize) -> DVector<f64> {
    let mut qdot = DVector::zeros(n);
    let mut projector = DMatrix::identity(n, n);
    for (jac, error, gain, damping) in levels {
        let projected = jac * &projector;
        let residual = -error * *gain - jac * &qdot;
        let svd = projected.clone().svd(true, true);
        let (u, v_t) = (svd.u.unwrap(), svd.v_t.unwrap());
        let largest = svd.singular_values.max();
        let rows = (0..jac.nrows())
            .map(|r| jac.row(r).norm())
            .fold(0.0, f64::max);
        if largest <= 1e-8 * rows {
            continue;
        }
        let mut step = DVector::zeros(n);
        for (j, &s) in svd.singular_values.iter().enumerate() {
            if s > 1e-6 * largest {
                let v = v_t.row(j).transpose();
                step += &v * (s / (s * s + damping * damping) * u.column(j).dot(&residual));
                projector -= &v * v.transpose();
            }
        }
        qdot += step;
    }
    qdot
}

/// A gaze task on the head camera with a random k×6 interaction matrix and error (the camera
/// space does not depend on what the features are), its last `inactive` rows zero.
fn random_gaze(model: &Model, noise: &mut Noise, k: usize, inactive: usize) -> Box<dyn Task> {
    let camera = model.camera_id("head_camera").unwrap();
    let mut task = GazeTask::new(model, "gaze", camera, k).unwrap();
    let l = DMatrix::from_fn(k, 6, |r, _| {
        if r < k - inactive {
            noise.uniform(-2.0, 2.0)
        } else {
            0.0
        }
    });
    let e: Vec<f64> = (0..k)
        .map(|r| {
            if r < k - inactive {
                noise.uniform(-0.1, 0.1)
            } else {
                0.0
            }
        })
        .collect();
    task.set_features(l.as_view(), &e).unwrap();
    Box::new(task)
}

#[test]
fn levels_on_one_camera_are_solved_in_its_velocity_space_with_the_same_result() {
    let model = Model::from_json_file(MODEL).unwrap();
    let mut data = Data::new(&model);
    let camera = model.camera_id("head_camera").unwrap();
    let mut noise = Noise(0x6a3e);
    let (mut to_svd, mut to_svd_between, mut to_reference) = (0.0_f64, 0.0_f64, 0.0_f64);
    for round in 0..40 {
        let q = perturbed_home(&model, &mut noise, 0.3);
        forward_kinematics(&model, &mut data, q.as_slice()).unwrap();
        let top = feet_and_com(&model, &data, &mut || noise.uniform(-0.02, 0.02));
        let hand = || {
            let frame = site(&model, "left_hand");
            let target = Isometry3::from_parts(
                Translation3::new(0.01, 0.0, -0.01),
                UnitQuaternion::identity(),
            ) * data.frame_pose(frame);
            Level::new(
                vec![Box::new(FramePoseTask::new(&model, "hand", frame, target))],
                2.0,
                1e-2,
            )
        };
        // Which levels must be solved in the camera space: a centering (2 rows) and a visual
        // task (16 rows, 8 active) right below it; the same below a hand level, undamped; a
        // hand level between them (the space rebuilt below it lacks the two velocities the
        // centering took: not certified, the general path); a visual task of 80 rows; a
        // camera whose pose a level above fixes entirely (the general path).
        let (levels, expected): (Vec<Level>, Vec<bool>) = match round % 5 {
            0 => (
                vec![
                    top,
                    Level::new(vec![random_gaze(&model, &mut noise, 2, 0)], 2.0, 1e-2),
                    Level::new(vec![random_gaze(&model, &mut noise, 16, 8)], 2.0, 1e-2),
                    posture_level(&model),
                ],
                vec![false, true, true, false],
            ),
            1 => (
                vec![
                    top,
                    hand(),
                    Level::new(vec![random_gaze(&model, &mut noise, 2, 0)], 2.0, 0.0),
                    Level::new(vec![random_gaze(&model, &mut noise, 8, 0)], 2.0, 0.0),
                    posture_level(&model),
                ],
                vec![false, false, true, true, false],
            ),
            2 => (
                vec![
                    top,
                    Level::new(vec![random_gaze(&model, &mut noise, 2, 0)], 2.0, 1e-2),
                    hand(),
                    Level::new(vec![random_gaze(&model, &mut noise, 8, 0)], 2.0, 1e-2),
                    posture_level(&model),
                ],
                vec![false, true, false, false, false],
            ),
            3 => (
                vec![
                    top,
                    Level::new(vec![random_gaze(&model, &mut noise, 80, 0)], 2.0, 1e-2),
                    posture_level(&model),
                ],
                vec![false, true, false],
            ),
            _ => (
                vec![
                    top,
                    gaze_level(&model, &data),
                    Level::new(vec![random_gaze(&model, &mut noise, 8, 0)], 2.0, 1e-2),
                    posture_level(&model),
                ],
                vec![false, false, false, false],
            ),
        };
        let mut stack = Stack::new(&model, levels).unwrap();
        let mut qdot = DVector::zeros(model.nv);
        stack.solve(&model, &data, &mut qdot).unwrap();
        for (i, &through) in expected.iter().enumerate() {
            let want = through.then_some(camera);
            assert_eq!(stack.camera_space(i), want, "round {round}, level {i}");
        }
        let dense: Vec<_> = stack
            .levels()
            .iter()
            .enumerate()
            .map(|(i, level)| {
                let (jac, error) = (stack.jacobian(i).clone(), stack.error(i).clone());
                (jac, error, level.gain, level.damping)
            })
            .collect();
        let expected = eq7_svd(&dense, model.nv);
        let difference = (&qdot - &expected).amax() / expected.amax();
        if round % 5 == 2 {
            to_svd_between = to_svd_between.max(difference);
        } else {
            to_svd = to_svd.max(difference);
        }
        let mut slow = DVector::zeros(model.nv);
        stack.set_mode(SolveMode::Reference);
        stack.solve(&model, &data, &mut slow).unwrap();
        assert!((0..dense.len()).all(|i| stack.camera_space(i).is_none()));
        to_reference = to_reference.max((&qdot - &slow).amax() / slow.amax());
    }
    println!(
        "camera-space levels: largest relative difference {to_svd:e} to eq. (7) by SVD \
         ({to_svd_between:e} with a hand level between the gaze levels), {to_reference:e} to \
         the reference path"
    );
    // A visual level below the centering and the hand (general path) can be
    // ill-conditioned (ε/ρ², as in tests/sot_reference.rs): both stack paths are ≈ 2e-9 from
    // the SVD there and within 1e-11 of each other. Elsewhere the worst level has a condition
    // number κ ≈ 370 (the camera fixed by the level above, round 9): the stack's Gram-matrix
    // factorisations and the SVD differ by a few ε·κ² there (ε·κ² ≈ 3e-11; measured 1.0e-10
    // after the forward kinematics' rounding changed, 6.0e-11 before), while the two stack
    // paths agree to 7.5e-12 (the last bound).
    assert!(to_svd < 1e-9, "to eq. (7) by SVD: {to_svd:e}");
    assert!(
        to_svd_between < 1e-8,
        "to eq. (7) by SVD: {to_svd_between:e}"
    );
    assert!(
        to_reference < 1e-10,
        "to the reference path: {to_reference:e}"
    );
}

#[test]
fn a_camera_level_with_a_singular_value_near_the_threshold_matches_the_svd() {
    // Two rows l and l + ε·m: below the centering-like level's second singular value crossing
    // the 1e-6 threshold the pivoted Cholesky drops it, above it keeps it, in between it
    // cannot certify and the eigendecomposition runs (its basis has a zero column, which the
    // camera space must not count as a direction taken). A visual level below it takes what
    // is left.
    let model = Model::from_json_file(MODEL).unwrap();
    let mut data = Data::new(&model);
    let camera = model.camera_id("head_camera").unwrap();
    let mut noise = Noise(0x2b7c);
    let q = perturbed_home(&model, &mut noise, 0.2);
    forward_kinematics(&model, &mut data, q.as_slice()).unwrap();
    let l: Vec<f64> = (0..6).map(|_| noise.uniform(-1.0, 1.0)).collect();
    let m: Vec<f64> = (0..6).map(|_| noise.uniform(-1.0, 1.0)).collect();
    let (mut worst, mut kept) = (0.0_f64, Vec::new());
    for step in 0..60 {
        let epsilon = 1e-7 * 10f64.powf(step as f64 / 20.0);
        let mut task = GazeTask::new(&model, "pair", camera, 2).unwrap();
        let pair = DMatrix::from_fn(2, 6, |r, c| {
            l[c] + if r == 1 { epsilon * m[c] } else { 0.0 }
        });
        task.set_features(pair.as_view(), &[0.05, -0.02]).unwrap();
        let top = feet_and_com(&model, &data, &mut || 0.0);
        let levels = vec![
            top,
            Level::new(vec![Box::new(task)], 2.0, 1e-3),
            Level::new(vec![random_gaze(&model, &mut Noise(7), 8, 0)], 2.0, 1e-2),
            posture_level(&model),
        ];
        let mut stack = Stack::new(&model, levels).unwrap();
        let mut qdot = DVector::zeros(model.nv);
        stack.solve(&model, &data, &mut qdot).unwrap();
        assert_eq!(stack.camera_space(1), Some(camera), "ε = {epsilon:e}");
        let dense: Vec<_> = stack
            .levels()
            .iter()
            .enumerate()
            .map(|(i, level)| {
                let (jac, error) = (stack.jacobian(i).clone(), stack.error(i).clone());
                (jac, error, level.gain, level.damping)
            })
            .collect();
        let svd = dense[1].0.clone().svd(false, false).singular_values;
        kept.push(svd[1] / svd[0]);
        let expected = eq7_svd(&dense, model.nv);
        worst = worst.max((&qdot - &expected).amax() / expected.amax());
    }
    println!(
        "pair level, σ₂/σ₁ from {:.1e} to {:.1e}: largest relative difference {worst:e} to \
         eq. (7) by SVD",
        kept[0],
        kept[kept.len() - 1]
    );
    assert!(kept[0] < 1e-6 && kept[kept.len() - 1] > 1e-6, "{kept:?}");
    assert!(worst < 1e-6, "{worst:e}");
}
