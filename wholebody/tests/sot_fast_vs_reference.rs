//! The fast path against the reference path on random stacks whose levels are rank-deficient
//! and have zero rows — the shapes a visual task sized for more features than it sees gives
//! (`docs/sot.md`, "A rank-deficient level right below a full-rank one"): q̇ agrees within a
//! few ε·κ², κ the largest condition number of the case's projected levels.

use nalgebra::{DMatrix, DMatrixViewMut, DVector, DVectorViewMut};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vigil_wholebody::kinematics::forward_kinematics;
use vigil_wholebody::sot::{JointLimitTask, Level, PostureTask, SolveMode, SotError, Stack, Task};
use vigil_wholebody::{Data, Model};

const MODEL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../datasets/robots/hrp2c/hrp2c.model.json"
);

/// A task replaying fixed rows.
struct Replay {
    jac: DMatrix<f64>,
    error: DVector<f64>,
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
}

/// m rows of rank r (a product of m×r and r×n Gaussian-like factors) of which `zero` randomly
/// chosen rows are zeroed afterwards (so the rank may drop below r).
fn rows(rng: &mut ChaCha8Rng, m: usize, r: usize, zero: usize, n: usize) -> DMatrix<f64> {
    let b = DMatrix::from_fn(m, r, |_, _| rng.random_range(-1.0..1.0));
    let c = DMatrix::from_fn(r, n, |_, _| rng.random_range(-1.0..1.0));
    let mut jac = b * c;
    let mut zeroed = 0;
    while zeroed < zero {
        let i = rng.random_range(0..m);
        if jac.row(i).amax() > 0.0 {
            jac.row_mut(i).fill(0.0);
            zeroed += 1;
        }
    }
    jac
}

fn replay(rng: &mut ChaCha8Rng, jac: DMatrix<f64>, gain: f64, damping: f64) -> Level {
    let error = DVector::from_fn(jac.nrows(), |_, _| rng.random_range(-0.3..0.3));
    Level::new(vec![Box::new(Replay { jac, error })], gain, damping)
}

/// The largest squared condition number `(σ_max/σ_min)²` of the levels' projected Jacobians
/// `J_i P_{i−1}` (the singular values the stack keeps: above 1e-6 σ_max; a level in the span
/// of the levels above skipped as the stack skips it), by nalgebra's SVD of the Jacobians
/// the reference path solved, with the projectors built here from the right singular vectors.
/// Both paths go through each level's Gram matrix `J̃J̃ᵀ`, of condition κ², so they may
/// differ by a few ε·κ².
fn conditioning(model: &Model, data: &Data, stack: &mut Stack) -> f64 {
    let n = model.nv;
    stack.set_mode(SolveMode::Reference);
    stack.solve(model, data, &mut DVector::zeros(n)).unwrap();
    let mut p = DMatrix::<f64>::identity(n, n);
    let mut worst = 1.0_f64;
    for level in 0..stack.levels().len() {
        let jac = stack.jacobian(level);
        let largest_row = jac.row_iter().map(|r| r.norm()).fold(0.0, f64::max);
        let svd = (&jac * &p).svd(false, true);
        let top = svd.singular_values.max();
        if top <= 1e-8 * largest_row {
            continue;
        }
        let v_t = svd.v_t.unwrap();
        for (k, &s) in svd.singular_values.iter().enumerate() {
            if s > 1e-6 * top {
                worst = worst.max((top / s).powi(2));
                let v = v_t.row(k).transpose();
                p -= &v * v.transpose();
            }
        }
    }
    worst
}

fn relative(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    (a - b).amax() / b.amax().max(1e-12)
}

#[test]
fn random_stacks_with_rank_deficient_and_zero_row_levels_solve_the_same_on_both_paths() {
    let model = Model::from_json_file(MODEL).unwrap();
    let mut data = Data::new(&model);
    let home = model.keyframe("home").unwrap().clone();
    forward_kinematics(&model, &mut data, home.as_slice()).unwrap();
    let n = model.nv;
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let (mut worst, mut worst_ratio, mut cases) = (0.0_f64, 0.0_f64, 0);
    for case in 0..400 {
        // A full-rank top level (feet + CoM-like: 15 rows, or a random 6..18), then one to
        // three rank-deficient levels with zero rows (a gaze task: 16 rows, 8 active, rank 6),
        // then joint limits and posture as the structured lower levels.
        let top = if case % 2 == 0 {
            15
        } else {
            rng.random_range(6..18)
        };
        let jac = rows(&mut rng, top, top, 0, n);
        let mut levels_rows = vec![jac.clone()];
        let mut levels = vec![replay(&mut rng, jac, 10.0, 1e-3)];
        for _ in 0..rng.random_range(1..4) {
            let m = rng.random_range(2..17);
            let zero = rng.random_range(0..m);
            let r = rng.random_range(1..=(m - zero).clamp(1, 6));
            let damping = [0.0, 1e-3, 1e-2][rng.random_range(0..3)];
            let jac = rows(&mut rng, m, r, zero, n);
            levels_rows.push(jac.clone());
            levels.push(replay(&mut rng, jac, 2.0, damping));
        }
        if case % 3 == 0 {
            // A level in the span of the levels above (as a centering task below the visual
            // task it averages): random combinations of their rows, some zero.
            let stacked = DMatrix::from_rows(
                &levels_rows
                    .iter()
                    .flat_map(|j| j.row_iter().map(|r| r.into_owned()).collect::<Vec<_>>())
                    .collect::<Vec<_>>(),
            );
            let m = rng.random_range(1..5);
            let mix = DMatrix::from_fn(m, stacked.nrows(), |_, _| rng.random_range(-1.0..1.0));
            let mut jac = mix * stacked;
            if m > 1 {
                jac.row_mut(0).fill(0.0);
            }
            levels.push(replay(&mut rng, jac, 2.0, 1e-3));
        }
        if case % 4 == 0 {
            // The servo's layout: 16 rows, the first 8 active, rank 6, right below the top.
            let mut jac = rows(&mut rng, 8, 6, 0, n);
            jac = jac.insert_rows(8, 8, 0.0);
            levels.insert(1, replay(&mut rng, jac, 2.0, 1e-3));
        }
        levels.push(Level::new(
            vec![Box::new(JointLimitTask::new(&model, 0.05))],
            20.0,
            1e-3,
        ));
        levels.push(Level::new(
            vec![Box::new(PostureTask::new(&model, home.clone()))],
            1.0,
            1e-2,
        ));
        let mut stack = Stack::new(&model, levels).unwrap();
        let kappa2 = conditioning(&model, &data, &mut stack);
        let bound = 4.0 * f64::EPSILON * (1e4 + kappa2);
        let (mut fast, mut slow) = (DVector::zeros(n), DVector::zeros(n));
        // Twice on the fast path: the second solve starts from the state the first left
        // (a level found deficient goes straight to the pivoted factorisation).
        for _ in 0..2 {
            stack.set_mode(SolveMode::Fast);
            stack.solve(&model, &data, &mut fast).unwrap();
            stack.set_mode(SolveMode::Reference);
            stack.solve(&model, &data, &mut slow).unwrap();
            let d = relative(&fast, &slow);
            assert!(
                d < bound,
                "case {case}: fast vs reference {d:e}, bound {bound:e} (κ² {kappa2:e}; |q̇| {:e} vs {:e})",
                fast.amax(),
                slow.amax()
            );
            worst = worst.max(d);
            worst_ratio = worst_ratio.max(d / bound);
        }
        cases += 1;
    }
    println!(
        "{cases} random stacks: largest relative q̇ difference fast vs reference {worst:e}, \
         largest fraction of its bound {worst_ratio:.2}"
    );
}
