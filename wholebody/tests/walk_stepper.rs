//! The stepping whole-body API against the batch walk it replaced: `track` is a loop over
//! `Stepper`, and its numbers are the ones the batch code gave before the refactor, to the
//! last bit (digests of every f64 recorded from the pre-refactor `track` at commit 70da295,
//! re-recorded when the solve's small products changed their rounding, see `cases`);
//! stepping by hand gives the same samples; bad gaze calls are errors naming the field.

use nalgebra::DMatrix;
use vigil_wholebody::Model;
use vigil_wholebody::pattern::{Foot, Footstep, PatternGenerator};
use vigil_wholebody::walk::{
    GazeSlot, Stepper, TrackingParams, WalkError, WholeBodyMotion, pattern_params_for, track,
};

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
    // Recorded for the model's `walk` keyframe (the arms in), which the stepper starts from and
    // holds, with the sole plates welded under the ankle F/T sensors; the history of these numbers is in git. The 0.7 m walk over-reaches and does not
    // track (752 misses): its digest moves under any change of rounding.
    vec![
        (
            "ten steps turning",
            forward_walk(10, 0.2, 0.05),
            false,
            false,
            0xde64_d7a9_8c06_1815,
        ),
        (
            "four steps, planar CoM",
            forward_walk(4, 0.15, -0.1),
            true,
            false,
            0x0b20_9ac0_1606_b1c6,
        ),
        (
            "two 0.7 m steps (misses)",
            forward_walk(2, 0.7, 0.0),
            false,
            true,
            0x1529_e5d4_a0d3_6ace,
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
    let mut wrong = Vec::new();
    for (name, steps, planar, wide, expected) in cases() {
        let m = batch(&model, &steps, planar, wide);
        let got = digest(&m);
        println!(
            "{name}: {got:#018x} ({} samples, {} misses, q[last][0] {:e})",
            m.len(),
            m.violations.len(),
            m.configuration(m.len() - 1)[0]
        );
        if got != expected {
            wrong.push(format!("{name}: digest {got:#x}, expected {expected:#x}"));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("; "));
}

#[test]
fn stepping_by_hand_is_the_batch_walk_and_an_unfed_gaze_slot_walks_within_tolerance() {
    let model = Model::from_json_file(MODEL).unwrap();
    let steps = forward_walk(4, 0.15, -0.1);
    let params = pattern_params_for(&model).unwrap();
    let pattern = PatternGenerator::new(params)
        .unwrap()
        .generate(&steps)
        .unwrap();
    let batch = track(&model, &pattern, &TrackingParams::default()).unwrap();
    let mut stepper = Stepper::new(
        model.clone(),
        pattern.clone(),
        TrackingParams::default(),
        None,
    )
    .unwrap();
    assert!(!stepper.has_gaze());
    assert_eq!(stepper.dt(), pattern.sample_period);
    assert_eq!(stepper.settle_iterations(), batch.settle_iterations);
    let mut k = 0;
    loop {
        assert_eq!(stepper.sample(), k);
        assert_eq!(stepper.time(), pattern.t[k]);
        assert_eq!(stepper.q().as_slice(), batch.configuration(k), "sample {k}");
        assert_eq!(<[f64; 3]>::from(stepper.com()), batch.com[k]);
        assert_eq!(stepper.zmp(), pattern.zmp[k]);
        if stepper.done() {
            break;
        }
        let tick = stepper.step().unwrap();
        k += 1;
        assert_eq!(tick.sample, k);
    }
    assert_eq!(k + 1, pattern.len());
    assert!(matches!(
        stepper.step(),
        Err(WalkError::Finished { samples }) if samples == pattern.len()
    ));

    // With a gaze slot the stack differs (the pelvis attitude above the gaze, no chest
    // attitude): unfed, the walk still keeps the feet and the CoM within tolerance.
    let camera = model.camera_id("head_camera").unwrap();
    let mut gazing = Stepper::new(
        model,
        pattern,
        TrackingParams::default(),
        Some(GazeSlot::new(camera)),
    )
    .unwrap();
    assert!(gazing.has_gaze());
    let (mut feet, mut com) = (0.0_f64, 0.0_f64);
    while !gazing.done() {
        let e = gazing.step().unwrap().errors;
        feet = feet.max(e.feet[0].0).max(e.feet[1].0);
        com = com.max(e.com);
    }
    println!(
        "unfed gaze slot: feet {feet:.2e} m, CoM {com:.2e} m (batch {:.2e} / {:.2e})",
        batch.max_foot_position_error(),
        batch.max_com_error()
    );
    assert!(feet < 1e-3 && com < 1e-3);
}

#[test]
fn gaze_calls_are_checked() {
    let model = Model::from_json_file(MODEL).unwrap();
    let params = pattern_params_for(&model).unwrap();
    let pattern = PatternGenerator::new(params)
        .unwrap()
        .generate(&forward_walk(2, 0.1, 0.0))
        .unwrap();
    let mut plain = Stepper::new(
        model.clone(),
        pattern.clone(),
        TrackingParams::default(),
        None,
    )
    .unwrap();
    let l = DMatrix::from_element(8, 6, 0.1);
    let message = plain
        .set_visual(l.as_view(), &[0.0; 8])
        .unwrap_err()
        .to_string();
    assert!(message.contains("no gaze slot"), "{message}");
    assert!(plain.visual_task().is_none());

    let camera = model.camera_id("head_camera").unwrap();
    let mut slot = GazeSlot::new(camera);
    slot.gain = f64::NAN;
    let message = Stepper::new(
        model.clone(),
        pattern.clone(),
        TrackingParams::default(),
        Some(slot),
    )
    .err()
    .unwrap()
    .to_string();
    assert!(message.contains("gaze gain"), "{message}");

    let mut gazing = Stepper::new(
        model,
        pattern,
        TrackingParams::default(),
        Some(GazeSlot::new(camera)),
    )
    .unwrap();
    let too_many = DMatrix::from_element(18, 6, 0.1);
    let message = gazing
        .set_visual(too_many.as_view(), &[0.0; 18])
        .unwrap_err()
        .to_string();
    assert!(message.contains("at most 16×6"), "{message}");
    let mut bad = DMatrix::from_element(8, 6, 0.1);
    bad[(3, 2)] = f64::NAN;
    let message = gazing
        .set_visual(bad.as_view(), &[0.0; 8])
        .unwrap_err()
        .to_string();
    assert!(message.contains("entry (3, 2) is NaN"), "{message}");
    let message = gazing
        .set_centering(l.rows(0, 2), &[0.0, f64::INFINITY])
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("centering") && message.contains("inf"),
        "{message}"
    );
    gazing.set_visual(l.as_view(), &[0.01; 8]).unwrap();
    assert_eq!(gazing.visual_task().unwrap().interaction().rows(0, 8), l);
    gazing.clear_gaze().unwrap();
    assert_eq!(gazing.visual_task().unwrap().interaction().amax(), 0.0);
}
