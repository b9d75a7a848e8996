//! The primitives' closed forms against numerical integration of the kinematics
//! ẋ = v cos θ, ẏ = v sin θ, θ̇ = ω (`docs/synthesis.md` §1–2).

use std::f64::consts::PI;
use vigil_planner::synthesis::{Direction, Kind, Pose, Segment, Sign, bearing};

/// RK4 integration of the unicycle at unit speed `dir` with ω = ω(pose), over arc length `s`.
fn integrate(start: Pose, dir: f64, s: f64, omega: impl Fn([f64; 3]) -> f64) -> Pose {
    let n = 20_000;
    let h = s / n as f64;
    let f = |y: [f64; 3]| [dir * y[2].cos(), dir * y[2].sin(), omega(y)];
    let mut y = [start.x, start.y, start.theta];
    for _ in 0..n {
        let k1 = f(y);
        let k2 = f([0, 1, 2].map(|i| y[i] + 0.5 * h * k1[i]));
        let k3 = f([0, 1, 2].map(|i| y[i] + 0.5 * h * k2[i]));
        let k4 = f([0, 1, 2].map(|i| y[i] + h * k3[i]));
        y = [0, 1, 2].map(|i| y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    }
    Pose::new(y[0], y[1], y[2])
}

/// A pose at `r`, polar angle `psi` about `landmark`, whose bearing to it is `phi`.
fn pose_with_bearing(landmark: [f64; 2], r: f64, psi: f64, phi: f64) -> Pose {
    Pose::new(
        landmark[0] + r * psi.cos(),
        landmark[1] + r * psi.sin(),
        psi + PI - phi,
    )
}

fn segment(
    kind: Kind,
    direction: Direction,
    start: Pose,
    length: f64,
    landmark: [f64; 2],
) -> Segment {
    let mut s = Segment {
        kind,
        direction,
        length,
        cost: length,
        start,
        end: start,
    };
    s.end = s.pose_at(0.999_999_999_999, landmark);
    s
}

fn angle_diff(a: f64, b: f64) -> f64 {
    (a - b).sin().atan2((a - b).cos()).abs()
}

#[test]
fn spirals_match_rk4_integration_with_the_bearing_held() {
    let landmark = [0.7, -1.3];
    for (phi, sign) in [
        (35f64, Sign::Plus),
        (-20.0, Sign::Minus),
        (60.0, Sign::Plus),
        (-75.0, Sign::Minus),
    ] {
        let phi = phi.to_radians();
        for (direction, dir, length) in [
            (Direction::Forward, 1.0, 1.2),
            (Direction::Backward, -1.0, 3.0),
        ] {
            let start = pose_with_bearing(landmark, 2.0, 0.4, phi);
            // Holding φ̇ = (v/r) sin φ − ω = 0 gives the steering ω = v sin φ / r.
            let reference = integrate(start, dir, length, |y| {
                let r = (y[0] - landmark[0]).hypot(y[1] - landmark[1]);
                dir * phi.sin() / r
            });
            let seg = segment(Kind::Spiral(sign), direction, start, length, landmark);
            let exact = seg.pose_at(0.999_999_999_999, landmark);
            let err = (exact.x - reference.x).hypot(exact.y - reference.y);
            assert!(
                err < 1e-10,
                "φ = {phi}, dir {dir}: closed form off by {err} m"
            );
            assert!(angle_diff(exact.theta, reference.theta) < 1e-10);
            assert!(
                (bearing(exact, landmark) - phi).abs() < 1e-12,
                "the spiral must hold φ"
            );
        }
    }
}

#[test]
fn spiral_length_is_the_radius_change_over_cos_phi() {
    let landmark = [0.0, 0.0];
    let phi = 40f64.to_radians();
    let start = pose_with_bearing(landmark, 3.0, 1.0, phi);
    let seg = segment(
        Kind::Spiral(Sign::Plus),
        Direction::Forward,
        start,
        2.0,
        landmark,
    );
    let end = seg.pose_at(0.999_999_999_999, landmark);
    let dr = 3.0 - end.x.hypot(end.y);
    assert!(
        (dr / phi.cos() - 2.0).abs() < 1e-9,
        "forward S+ of length 2 lowers r by 2 cos φ"
    );
    let mut chord_sum = 0.0;
    let n = 100_000;
    let mut prev = start;
    for i in 1..=n {
        let p = seg.pose_at(i as f64 / n as f64 * 0.999_999_999_999, landmark);
        chord_sum += (p.x - prev.x).hypot(p.y - prev.y);
        prev = p;
    }
    assert!(
        (chord_sum - 2.0).abs() < 1e-7,
        "arc length from chords: {chord_sum}"
    );
}

#[test]
fn forward_lines_widen_the_bearing_and_backward_lines_narrow_it() {
    let landmark = [0.0, 0.0];
    let start = pose_with_bearing(landmark, 2.0, 0.0, 10f64.to_radians());
    let fwd = segment(Kind::Line, Direction::Forward, start, 1.0, landmark);
    let bwd = segment(Kind::Line, Direction::Backward, start, 1.0, landmark);
    let reference = integrate(start, 1.0, 1.0, |_| 0.0);
    let end = fwd.pose_at(0.999_999_999_999, landmark);
    assert!((end.x - reference.x).hypot(end.y - reference.y) < 1e-9);
    let phis = |seg: &Segment| {
        (0..=10)
            .map(|i| bearing(seg.pose_at(i as f64 / 10.0 * 0.999_999, landmark), landmark))
            .collect::<Vec<_>>()
    };
    assert!(
        phis(&fwd).windows(2).all(|w| w[1] > w[0]),
        "forward: |φ| grows"
    );
    assert!(
        phis(&bwd).windows(2).all(|w| w[1] < w[0] && w[1] > 0.0),
        "backward: |φ| shrinks, keeps its sign"
    );
}

#[test]
fn rotations_turn_in_place_through_the_short_way() {
    let start = Pose::new(1.0, 2.0, 3.0);
    let end = Pose::new(1.0, 2.0, -3.0);
    let seg = Segment {
        kind: Kind::Rotate,
        direction: Direction::InPlace,
        length: 0.0,
        cost: 0.0,
        start,
        end,
    };
    assert!((seg.turn() - (2.0 * PI - 6.0)).abs() < 1e-12);
    let mid = seg.pose_at(0.5, [0.0, 0.0]);
    assert_eq!((mid.x, mid.y), (1.0, 2.0));
    assert!(angle_diff(mid.theta, 3.0 + (PI - 3.0)) < 1e-12);
    assert_eq!(seg.pose_at(1.0, [0.0, 0.0]), end);
}
