//! The control law against ViSP's `vpServo` (eye-in-hand, through vigil-visp's bridge): for
//! 1 000 random point sets and every choice of interaction matrix × inverse, with a constant and
//! an adaptive gain and with the continuity term, vigil's camera velocity equals vpServo's.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vigil_servo::feature::{DepthChoice, ImagePoint};
use vigil_servo::law::{Gain, GainArgument, InteractionChoice, Inversion, Law, LawOptions};
use vigil_visp::{Continuity, InteractionMatrix, ServoGain, ServoPoint, servo_step};

const SETS: usize = 1000;

fn random_points(rng: &mut ChaCha8Rng, n: usize) -> Vec<ImagePoint> {
    (0..n)
        .map(|_| ImagePoint {
            x: rng.random_range(-0.5..0.5),
            y: rng.random_range(-0.4..0.4),
            z: rng.random_range(0.4..3.0),
        })
        .collect()
}

fn to_visp(points: &[ImagePoint]) -> Vec<ServoPoint> {
    points
        .iter()
        .map(|p| ServoPoint {
            x: p.x,
            y: p.y,
            z: p.z,
        })
        .collect()
}

/// The current points with the depths `depth` puts in their interaction matrix: what vpServo
/// must be given to see the same matrix.
fn with_depth(
    current: &[ImagePoint],
    desired: &[ImagePoint],
    depth: DepthChoice,
) -> Vec<ImagePoint> {
    let mean = current.iter().map(|p| p.z).sum::<f64>() / current.len() as f64;
    current
        .iter()
        .zip(desired)
        .map(|(p, d)| ImagePoint {
            z: match depth {
                DepthChoice::Current => p.z,
                DepthChoice::Desired => d.z,
                DepthChoice::Constant(z) => z,
                DepthChoice::Mean => mean,
            },
            ..*p
        })
        .collect()
}

#[derive(Clone, Copy, Debug)]
enum Variant {
    Constant,
    Adaptive,
    Continuity,
}

#[test]
fn every_law_choice_without_a_task_switch_gives_vpservo_s_velocity() {
    compare(&[Variant::Constant, Variant::Adaptive]);
}

/// With the continuity term (`computeControlLaw(t)`). Once, on the day the test was written, set
/// 963 (mean L̂, mean depth) differed from vpServo by 0.09 m/s in vz; it has not been seen again
/// (docs/servo.md).
#[test]
fn the_continuity_term_gives_vpservo_s_velocity() {
    compare(&[Variant::Continuity]);
}

fn compare(variants: &[Variant]) {
    let mut rng = ChaCha8Rng::seed_from_u64(2012);
    let depths = [
        DepthChoice::Current,
        DepthChoice::Desired,
        DepthChoice::Constant(1.3),
        DepthChoice::Mean,
    ];
    let mut report = Vec::new();
    for &variant in variants {
        for interaction in [
            InteractionChoice::Current,
            InteractionChoice::Desired,
            InteractionChoice::Mean,
        ] {
            for inversion in [Inversion::PseudoInverse, Inversion::Transpose] {
                let (mut worst_abs, mut worst_rel, mut largest) = (0.0_f64, 0.0_f64, 0.0_f64);
                for set in 0..SETS {
                    let n = rng.random_range(4..=8);
                    let current = random_points(&mut rng, n);
                    let desired = random_points(&mut rng, n);
                    let initial = random_points(&mut rng, n);
                    let depth = depths[set % depths.len()];
                    let (gain, visp_gain) = match variant {
                        Variant::Adaptive => {
                            let (a0, ainf, slope) = (
                                rng.random_range(1.0..4.0),
                                rng.random_range(0.05..0.8),
                                rng.random_range(0.5..30.0),
                            );
                            (
                                Gain::Adaptive {
                                    at_zero: a0,
                                    at_infinity: ainf,
                                    slope_at_zero: slope,
                                    of: GainArgument::VelocityInfNorm,
                                },
                                ServoGain::Adaptive {
                                    at_zero: a0,
                                    at_infinity: ainf,
                                    slope_at_zero: slope,
                                },
                            )
                        }
                        _ => {
                            let l = rng.random_range(0.1..3.0);
                            (Gain::Constant(l), ServoGain::Constant(l))
                        }
                    };
                    let options = LawOptions {
                        interaction,
                        inversion,
                        gain,
                        depth,
                    };
                    let mut law = Law::new(options, 8).unwrap();
                    let (t, mu) = (rng.random_range(0.001..2.0), rng.random_range(0.5..8.0));
                    let ours = match variant {
                        Variant::Continuity => {
                            law.velocity_after_switch(&initial, &desired, 0.0, mu)
                                .unwrap();
                            law.velocity_after_switch(&current, &desired, t, mu)
                                .unwrap()
                        }
                        _ => law.velocity(&current, &desired).unwrap(),
                    };
                    let continuity = Continuity {
                        initial: to_visp(&with_depth(&initial, &desired, depth)),
                        t,
                        mu,
                    };
                    let visp = servo_step(
                        &to_visp(&with_depth(&current, &desired, depth)),
                        &to_visp(&desired),
                        match interaction {
                            InteractionChoice::Current => InteractionMatrix::Current,
                            InteractionChoice::Desired => InteractionMatrix::Desired,
                            InteractionChoice::Mean => InteractionMatrix::Mean,
                        },
                        match inversion {
                            Inversion::PseudoInverse => vigil_visp::Inversion::PseudoInverse,
                            Inversion::Transpose => vigil_visp::Inversion::Transpose,
                        },
                        visp_gain,
                        matches!(variant, Variant::Continuity).then_some(&continuity),
                    )
                    .unwrap();
                    let scale = visp.velocity.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
                    let d = ours
                        .iter()
                        .zip(&visp.velocity)
                        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
                    assert!(
                        d <= 1e-9 * scale.max(1.0),
                        "{variant:?} {interaction:?} {inversion:?} {depth:?} set {set}: \
                         vigil {ours:?} vs vpServo {:?}",
                        visp.velocity
                    );
                    worst_abs = worst_abs.max(d);
                    worst_rel = worst_rel.max(d / scale.max(1e-300));
                    largest = largest.max(scale);
                }
                report.push(format!(
                    "{variant:>10?} {interaction:>8?} {inversion:>13?}: max |Δv| {worst_abs:.1e} \
                     (relative {worst_rel:.1e}, largest |v|∞ {largest:.2})"
                ));
            }
        }
    }
    println!("vigil vs vpServo, {SETS} random sets of 4–8 points per row:");
    for line in &report {
        println!("  {line}");
    }
}
