//! The four-level step of issue 4 (feet + CoM / 10-D gaze / joint limits / posture) against
//! the reference path (every level by eigendecomposition) and eq. (7) solved with nalgebra's
//! SVD, and strict priority between all its levels.
//!
//! Both solver paths factor the Gram matrix `J̃J̃ᵀ`, whose rounding (≈ ε·σ²_max) limits the
//! relative accuracy of a direction with singular value `ρ·σ_max` to about `ε/ρ²`; the SVD works
//! on J̃ itself. Hence tolerances of a few `ε/ρ²` between the paths and against the SVD.

mod sot_common;

use nalgebra::{DMatrix, DMatrixViewMut, DVector, DVectorViewMut, UnitQuaternion};
use sot_common::{MODEL, eq7_svd, feed_gaze, four_levels, project, scene};
use vigil_wholebody::kinematics::forward_kinematics;
use vigil_wholebody::model::JointKind;
use vigil_wholebody::sot::{GazeTask, Level, PostureTask, SolveMode, SotError, Stack, Task};
use vigil_wholebody::{Data, Model};

/// A small deterministic generator (xorshift).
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
/// the pelvis turned a little.
fn perturbed_home(model: &Model, noise: &mut Noise, spread: f64) -> DVector<f64> {
    let mut q = model.keyframe("home").unwrap().clone();
    for joint in &model.joints {
        let a = joint.qpos_adr;
        if joint.kind == JointKind::Free {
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

/// Solves the four-level stack at 20 random configurations (joint-limit buffer of 0.3 rad so
/// that some limit rows are active), calling `check` with the stack and its velocity.
fn at_random_configurations(mut check: impl FnMut(&Model, &Data, &mut Stack, &DVector<f64>)) {
    let model = Model::from_json_file(MODEL).unwrap();
    let mut data = Data::new(&model);
    let home = model.keyframe("home").unwrap().clone();
    forward_kinematics(&model, &mut data, home.as_slice()).unwrap();
    let camera = model.camera_id("head_camera").unwrap();
    let points = scene(&model, &data);
    let mut noise = Noise(0x51ab);
    let mut qdot = DVector::zeros(model.nv);
    for _ in 0..20 {
        let q = perturbed_home(&model, &mut noise, 0.4);
        forward_kinematics(&model, &mut data, q.as_slice()).unwrap();
        let desired = project(&data, camera, &points).map(|s| s + noise.uniform(-0.05, 0.05));
        let mut stack = four_levels(&model, &data, 0.3);
        feed_gaze(&mut stack, &data, &points, &desired);
        stack.solve(&model, &data, &mut qdot).unwrap();
        check(&model, &data, &mut stack, &qdot);
    }
}

/// `qdot` of `stack` solved again along the reference path.
fn reference(model: &Model, data: &Data, stack: &mut Stack) -> DVector<f64> {
    let mut qdot = DVector::zeros(model.nv);
    stack.set_mode(SolveMode::Reference);
    stack.solve(model, data, &mut qdot).unwrap();
    stack.set_mode(SolveMode::Fast);
    qdot
}

#[test]
fn the_four_level_step_matches_the_reference_path_and_the_svd() {
    let (mut to_reference, mut to_svd, mut limit_rows) = (0.0_f64, 0.0_f64, 0);
    at_random_configurations(|model, data, stack, qdot| {
        let expected = eq7_svd(stack, model.nv);
        to_svd = to_svd.max((qdot - &expected).amax() / expected.amax());
        let slow = reference(model, data, stack);
        to_reference = to_reference.max((qdot - &slow).amax() / slow.amax());
        let limits = stack.jacobian(2);
        limit_rows += (0..limits.nrows())
            .filter(|&r| limits.row(r).amax() > 0.0)
            .count();
    });
    println!(
        "four levels: largest relative difference {to_reference:e} to the reference path, \
         {to_svd:e} to the SVD; {limit_rows} active joint-limit rows"
    );
    // The gaze level's smallest kept singular value is ≈ 2.4e-4 σ_max here: ε/ρ² ≈ 2e-9 for
    // each path.
    assert!(
        to_reference < 5e-8,
        "to the reference path: {to_reference:e}"
    );
    assert!(to_svd < 2e-8, "to the SVD: {to_svd:e}");
    assert!(limit_rows > 20, "only {limit_rows} active joint-limit rows");
}

#[test]
fn each_level_keeps_the_velocities_of_the_levels_above_it() {
    let mut worst = 0.0_f64;
    at_random_configurations(|model, data, full, qdot| {
        // The same stack without the levels between `top` and the last one: levels 0..=top
        // must see the same J q̇ (the last level is solved without a projector, so it stays
        // last in both). The gaze level is replayed through its camera too, so that both
        // stacks solve it in the camera's velocity space.
        let gaze = full.task_mut::<GazeTask>(1, 0).unwrap();
        let through = Some((gaze.interaction().clone(), gaze.camera()));
        assert_eq!(full.camera_space(1), Some(through.as_ref().unwrap().1));
        for top in 0..2 {
            let levels: Vec<Level> = (0..=top)
                .chain([3])
                .map(|i| {
                    let level = &full.levels()[i];
                    let rows = Replay {
                        jac: full.jacobian(i).clone(),
                        error: full.error(i).clone(),
                        camera: if i == 1 { through.clone() } else { None },
                    };
                    Level::new(vec![Box::new(rows)], level.gain, level.damping)
                })
                .collect();
            let mut truncated = Stack::new(model, levels).unwrap();
            let mut partial = DVector::zeros(model.nv);
            truncated.solve(model, data, &mut partial).unwrap();
            for i in 0..=top {
                let jac = &full.jacobian(i);
                let scale = (jac * &partial).amax().max(1e-3);
                worst = worst.max((jac * qdot - jac * &partial).amax() / scale);
            }
        }
    });
    println!("largest change of a level's J q̇ from the levels below it: {worst:e} (relative)");
    assert!(worst < 1e-10, "{worst:e}");
}

/// A task replaying fixed rows (a recorded level of another stack).
struct Replay {
    jac: DMatrix<f64>,
    error: DVector<f64>,
    /// The interaction matrix and camera of a replayed gaze level (`jac` = L·J_c).
    camera: Option<(DMatrix<f64>, usize)>,
}

impl Task for Replay {
    fn name(&self) -> &str {
        "replay"
    }

    fn dim(&self) -> usize {
        self.error.len()
    }

    fn error(
        &mut self,
        _: &Model,
        _: &Data,
        mut e: DVectorViewMut<'_, f64>,
    ) -> Result<(), SotError> {
        e.copy_from(&self.error);
        Ok(())
    }

    fn jacobian(
        &mut self,
        _: &Model,
        _: &Data,
        mut jac: DMatrixViewMut<'_, f64>,
    ) -> Result<(), SotError> {
        jac.copy_from(&self.jac);
        Ok(())
    }

    fn camera_interaction(
        &self,
        _: &Model,
        _: &Data,
        mut interaction: DMatrixViewMut<'_, f64>,
    ) -> Option<usize> {
        let (l, camera) = self.camera.as_ref()?;
        interaction.copy_from(l);
        Some(*camera)
    }
}

#[test]
fn levels_with_a_singular_value_near_the_rank_threshold_match_the_svd() {
    // Two rows e₀ and e₀ + ε e₁: singular values ≈ √2 and ε/√2, i.e. a ratio ε/2 against the
    // threshold 1e-6. Below it the second direction is dropped, above it is kept; in between
    // the pivoted Cholesky cannot certify its rank and the stack uses the eigendecomposition.
    let model = Model::from_json_file(MODEL).unwrap();
    let mut data = Data::new(&model);
    let home = model.keyframe("home").unwrap().clone();
    forward_kinematics(&model, &mut data, home.as_slice()).unwrap();
    let (d0, d1) = (model.joints[13].dof_adr, model.joints[14].dof_adr);
    for epsilon in [0.5e-6, 1.9e-6, 2.1e-6, 3e-6, 1e-3] {
        let mut jac = DMatrix::zeros(2, model.nv);
        jac[(0, d0)] = 1.0;
        jac[(1, d0)] = 1.0;
        jac[(1, d1)] = epsilon;
        let rows = Replay {
            jac,
            error: DVector::from_vec(vec![0.1, -0.2]),
            camera: None,
        };
        let levels = vec![
            Level::new(vec![Box::new(rows)], 1.0, 1e-4),
            Level::new(
                vec![Box::new(PostureTask::new(&model, home.clone()))],
                1.0,
                1e-2,
            ),
        ];
        let mut stack = Stack::new(&model, levels).unwrap();
        let mut qdot = DVector::zeros(model.nv);
        stack.solve(&model, &data, &mut qdot).unwrap();
        let expected = eq7_svd(&stack, model.nv);
        let to_svd = (&qdot - &expected).amax() / expected.amax();
        let slow = reference(&model, &data, &mut stack);
        let to_reference = (&qdot - &slow).amax() / slow.amax();
        println!(
            "ε = {epsilon:e}: relative difference {to_reference:e} to the reference path, \
             {to_svd:e} to the SVD"
        );
        let ratio = epsilon / 2.0;
        let bound = 1e-9_f64.max(1e-16 / (ratio * ratio));
        assert!(to_svd < bound, "ε = {epsilon:e}: {to_svd:e} to the SVD");
        assert!(
            to_reference < 2.0 * bound,
            "ε = {epsilon:e}: {to_reference:e} to the reference path"
        );
    }
}
