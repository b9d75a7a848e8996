//! The product's walking closed loop (`walking_common`: `GazeWalk`, the gaze controller, the
//! schedule and the whole-body stepper that `vigil simulate` runs), with a synthetic camera at
//! 30 Hz instead of rendered images: standing 5 s then six steps. Standing, the true centering
//! error decays at ≈ λ; walking, the tag stays in the image and the error stays bounded; a 1 s
//! occlusion is bridged by prediction; a switch of the guiding tag with the continuity term
//! does not make the joint velocity jump, without it the head does.

mod walking_common;

use vigil_servo::predict::PoseSource;
use walking_common::{OCCLUSION, Options, RATE, Record, fitted_rate, run};

fn max(records: &[Record], f: impl Fn(&Record) -> f64) -> f64 {
    records.iter().map(f).fold(0.0, f64::max)
}

#[test]
fn standing_the_error_decays_at_its_rate_and_walking_it_stays_bounded_through_an_occlusion() {
    let r = run(Options {
        switch: None,
        continuity: false,
    });
    let standing: Vec<(f64, f64)> = r
        .iter()
        .filter(|x| x.t <= 2.0)
        .map(|x| (x.t, x.true_error))
        .collect();
    let rate = fitted_rate(&standing);
    let first_walking = r.iter().position(|x| x.walking).unwrap();
    let walking = &r[first_walking..];
    let bound = max(walking, |x| x.true_error);
    let min_margin = r.iter().map(|x| x.margin).fold(f64::INFINITY, f64::min);
    let occluded: Vec<&Record> = r
        .iter()
        .filter(|x| x.t >= OCCLUSION.0 && x.t < OCCLUSION.1)
        .collect();
    let lost = occluded
        .iter()
        .all(|x| !x.detected && x.source == PoseSource::Predicted);
    let back = r
        .iter()
        .position(|x| x.t >= OCCLUSION.1 && x.detected)
        .unwrap();
    let jump = (r[back].error - r[back - 1].error).abs();
    // Frame-to-frame changes of the servo's error while walking, outside the occlusion.
    let before = r[first_walking..back - occluded.len()]
        .windows(2)
        .filter(|w| w[1].detected)
        .map(|w| (w[1].error - w[0].error).abs())
        .fold(0.0_f64, f64::max);
    let feet = max(&r, |x| x.foot_error);
    let frames = r.iter().filter(|x| x.frame).count();
    let detected = r.iter().filter(|x| x.detected).count();
    println!(
        "walking loop: {} ticks, {frames} frames ({detected} with the tag detected); standing: \
         true error {:.3e} → {:.3e} at 2 s, fitted rate {rate:.3} /s (λ = {RATE}); walking from \
         t = {:.2} s: largest true error {bound:.3e}, final {:.3e}; smallest corner margin \
         {min_margin:.1} px; occlusion {:?} s bridged: {lost}; error jump at re-detection \
         {jump:.2e} (largest frame change while walking {before:.2e}); feet error ≤ {feet:.2e} m",
        r.len(),
        r[0].true_error,
        standing.last().unwrap().1,
        r[first_walking].t,
        r.last().unwrap().true_error,
        OCCLUSION,
    );
    assert!((rate - RATE).abs() < 0.1 * RATE, "rate {rate}");
    assert!(
        r[first_walking].t > 2.0,
        "walking from {}",
        r[first_walking].t
    );
    assert!(
        min_margin > 10.0,
        "the tag came within {min_margin} px of the border"
    );
    assert!(bound < 0.06, "walking error bound {bound}");
    assert!(lost);
    assert!(jump <= 2.0 * before, "jump {jump:e} vs {before:e}");
    assert!(feet < 1e-3, "feet error {feet}");
}

#[test]
fn a_switch_of_the_guiding_tag_with_the_continuity_term_keeps_the_joint_velocity_continuous() {
    // The schedule switches between two camera frames; the controller takes the new landmark
    // at the next frame, where the gaze tasks' features change anyway (a new measurement):
    // the switch's change is compared with those of the frames around it.
    let switch = 8.51;
    let mut jumps = Vec::new();
    for continuity in [true, false] {
        let r = run(Options {
            switch: Some(switch),
            continuity,
        });
        let scheduled = r.iter().position(|x| x.guiding == 1).unwrap();
        assert!(!r[scheduled].frame);
        let at = scheduled + r[scheduled..].iter().position(|x| x.frame).unwrap();
        // The largest tick-to-tick change at the frames over the 0.5 s before and after.
        let between = |range: std::ops::Range<usize>| {
            r[range]
                .iter()
                .filter(|x| x.frame)
                .map(|x| x.gaze_qdot_change)
                .fold(0.0_f64, f64::max)
        };
        let (before, after) = (between(at - 100..at), between(at + 1..at + 100));
        let settled = r[r.len() - 1].true_error;
        println!(
            "switch A → B at t = {:.3} s (continuity {continuity}): chest + neck ‖Δq̇‖∞ at the \
             switch {:.3e} rad/s (all joints {:.3e}), largest change at the other frames over the 0.5 s before \
             {before:.3e} and after {after:.3e}; B's true error {:.3e} → {settled:.3e} at the end",
            r[at].t, r[at].gaze_qdot_change, r[at].qdot_change, r[at].true_error,
        );
        assert!(r[at].margin > 0.0 && r[at - 1].margin > 0.0);
        jumps.push((r[at].gaze_qdot_change, before, settled, r[at].true_error));
    }
    let (with, without) = (jumps[0], jumps[1]);
    // With the continuity term the error fed is continuous at the switch: the joint velocity
    // changes there no more than at an ordinary frame; without it, the head jumps.
    assert!(
        with.0 <= 1.5 * with.1,
        "with continuity: {} rad/s at the switch, {} at the frames before",
        with.0,
        with.1
    );
    assert!(
        without.0 > 2.0 * with.0,
        "without: {} vs with: {}",
        without.0,
        with.0
    );
    assert!(
        with.2 < 0.3 * with.3,
        "B's error did not decay: {} → {}",
        with.3,
        with.2
    );
}
