//! The stepping whole-body API against the batch walk it replaced: `track` is a loop over
//! [`Stepper`], and its numbers are the ones the batch code gave before the refactor, to the
//! last bit (digests of every f64 recorded from the pre-refactor `track` at commit 70da295).

use vigil_wholebody::Model;
use vigil_wholebody::pattern::{Foot, Footstep, PatternGenerator};
use vigil_wholebody::walk::{TrackingParams, WholeBodyMotion, pattern_params_for, track};

const MODEL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../datasets/robots/hrp2c/hrp2c.model.json"
);

/// Footprints of `steps` forward steps of `length` metres, turning by `turn` per step (as in
/// `walk_tracking.rs`).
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

/// FNV-1a over the bits of every number of the motion (q, feet, CoM, errors, violations,
/// joint-limit report, speeds, settling steps), in a fixed order.
fn digest(m: &WholeBodyMotion) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |x: u64| {
        for b in x.to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    let mut f = |x: f64, eat: &mut dyn FnMut(u64)| eat(x.to_bits());
    for &x in m.t.iter().chain(&m.q) {
        f(x, &mut eat);
    }
    for p in m.left_foot.iter().chain(&m.right_foot) {
        for &x in p {
            f(x, &mut eat);
        }
    }
    for c in &m.com {
        for &x in c {
            f(x, &mut eat);
        }
    }
    for &x in m
        .foot_position_error
        .iter()
        .chain(&m.foot_rotation_error)
        .chain(&m.com_error)
    {
        f(x, &mut eat);
    }
    for v in &m.violations {
        eat(v.sample as u64);
        f(v.time, &mut eat);
        f(v.position, &mut eat);
        f(v.rotation, &mut eat);
        for b in v.task.bytes() {
            eat(b as u64);
        }
    }
    let j = &m.joint_limits;
    f(j.min_clearance, &mut eat);
    eat(j.sample as u64);
    eat(j.clamped_samples as u64);
    f(j.max_excess, &mut eat);
    for b in j.joint.bytes() {
        eat(b as u64);
    }
    f(m.max_joint_speed, &mut eat);
    eat(m.speed_limited_samples as u64);
    eat(m.settle_iterations as u64);
    h
}

/// The batch walks of the digests: (name, footprints, planar CoM, widened reach, digest of the
/// pre-refactor `track`).
fn cases() -> Vec<(&'static str, Vec<Footstep>, bool, bool, u64)> {
    vec![
        (
            "ten steps turning",
            forward_walk(10, 0.2, 0.05),
            false,
            false,
            0xe1c5_43c1_3800_54f5,
        ),
        (
            "four steps, planar CoM",
            forward_walk(4, 0.15, -0.1),
            true,
            false,
            0xc93b_6163_bcfa_50c0,
        ),
        (
            "two 0.7 m steps (misses)",
            forward_walk(2, 0.7, 0.0),
            false,
            true,
            0xceda_8809_9b0c_7f66,
        ),
    ]
}

fn batch(model: &Model, steps: &[Footstep], planar: bool, wide: bool) -> WholeBodyMotion {
    let mut params = pattern_params_for(model).unwrap();
    if wide {
        params.reach.max_step_length = 1.0;
    }
    let pattern = PatternGenerator::new(params)
        .unwrap()
        .generate(steps)
        .unwrap();
    let tracking = TrackingParams {
        planar_com: planar,
        ..TrackingParams::default()
    };
    track(model, &pattern, &tracking).unwrap()
}

#[test]
fn the_batch_walk_gives_the_numbers_it_gave_before_the_stepper() {
    let model = Model::from_json_file(MODEL).unwrap();
    for (name, steps, planar, wide, expected) in cases() {
        let m = batch(&model, &steps, planar, wide);
        let got = digest(&m);
        println!(
            "{name}: {got:#018x} ({} samples, {} misses, q[last][0] {:e})",
            m.len(),
            m.violations.len(),
            m.configuration(m.len() - 1)[0]
        );
        assert_eq!(
            got, expected,
            "{name}: digest {got:#x}, expected {expected:#x}"
        );
    }
}
