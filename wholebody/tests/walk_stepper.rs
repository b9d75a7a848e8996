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

/// FNV-1a over 64-bit words.
struct Fnv(u64);

impl Fnv {
    fn word(&mut self, x: u64) {
        for b in x.to_le_bytes() {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    fn all<'a>(&mut self, xs: impl IntoIterator<Item = &'a f64>) {
        for x in xs {
            self.word(x.to_bits());
        }
    }

    fn text(&mut self, s: &str) {
        for b in s.bytes() {
            self.word(b as u64);
        }
    }
}

/// FNV-1a over the bits of every number of the motion (q, feet, CoM, errors, violations,
/// joint-limit report, speeds, settling steps), in a fixed order.
fn digest(m: &WholeBodyMotion) -> u64 {
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    h.all(m.t.iter().chain(&m.q));
    h.all(m.left_foot.iter().chain(&m.right_foot).flatten());
    h.all(m.com.iter().flatten());
    h.all(
        m.foot_position_error
            .iter()
            .chain(&m.foot_rotation_error)
            .chain(&m.com_error),
    );
    for v in &m.violations {
        h.word(v.sample as u64);
        h.all([v.time, v.position, v.rotation].iter());
        h.text(v.task);
    }
    let j = &m.joint_limits;
    h.all([j.min_clearance].iter());
    h.word(j.sample as u64);
    h.word(j.clamped_samples as u64);
    h.all([j.max_excess].iter());
    h.text(&j.joint);
    h.all([m.max_joint_speed].iter());
    h.word(m.speed_limited_samples as u64);
    h.word(m.settle_iterations as u64);
    h.0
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
