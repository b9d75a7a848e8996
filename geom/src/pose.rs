//! The planar pose, SE(2).

use serde::{Deserialize, Serialize};

use crate::wrap_angle;

/// A planar pose: position (metres) and heading (radians counter-clockwise from the x axis of
/// the frame it is expressed in, usually the world frame). The robot base's x is forward, y left.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pose2 {
    /// x, metres.
    pub x: f64,
    /// y, metres.
    pub y: f64,
    /// Heading, radians counter-clockwise from x.
    pub theta: f64,
}

impl Pose2 {
    /// A pose from its position (metres) and heading (radians).
    pub fn new(x: f64, y: f64, theta: f64) -> Pose2 {
        Pose2 { x, y, theta }
    }

    /// The identity: origin, heading 0.
    pub fn identity() -> Pose2 {
        Pose2::new(0.0, 0.0, 0.0)
    }

    /// `self ∘ other`: `other`, given in this pose's frame, expressed in the frame this pose
    /// is given in. The heading is the plain sum (not wrapped).
    pub fn compose(&self, other: &Pose2) -> Pose2 {
        let [x, y] = self.transform_point([other.x, other.y]);
        Pose2::new(x, y, self.theta + other.theta)
    }

    /// The inverse: this frame's parent seen from this pose.
    pub fn inverse(&self) -> Pose2 {
        let (s, c) = self.theta.sin_cos();
        Pose2::new(
            -(c * self.x + s * self.y),
            s * self.x - c * self.y,
            -self.theta,
        )
    }

    /// The point `p` given in this pose's frame, expressed in the parent frame.
    pub fn transform_point(&self, p: [f64; 2]) -> [f64; 2] {
        let (s, c) = self.theta.sin_cos();
        [self.x + c * p[0] - s * p[1], self.y + s * p[0] + c * p[1]]
    }

    /// This pose expressed in the frame of `reference` (both in the same parent frame):
    /// `reference⁻¹ ∘ self`, heading wrapped to (−π, π].
    pub fn relative_to(&self, reference: &Pose2) -> Pose2 {
        let (s, c) = reference.theta.sin_cos();
        let (dx, dy) = (self.x - reference.x, self.y - reference.y);
        Pose2::new(
            c * dx + s * dy,
            -s * dx + c * dy,
            wrap_angle(self.theta - reference.theta),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Pose2, b: Pose2) -> bool {
        (a.x - b.x).abs() < 1e-12
            && (a.y - b.y).abs() < 1e-12
            && wrap_angle(a.theta - b.theta).abs() < 1e-12
    }

    #[test]
    fn composition_moves_along_the_heading() {
        let a = Pose2::new(1.0, 2.0, std::f64::consts::FRAC_PI_2);
        let b = Pose2::new(0.5, 0.0, 0.25);
        assert!(close(
            a.compose(&b),
            Pose2::new(1.0, 2.5, std::f64::consts::FRAC_PI_2 + 0.25)
        ));
    }

    #[test]
    fn inverse_and_relative_undo_composition() {
        let a = Pose2::new(-0.3, 1.7, 2.9);
        let b = Pose2::new(0.8, -0.4, -2.1);
        assert!(close(a.compose(&a.inverse()), Pose2::identity()));
        assert!(close(a.inverse().compose(&a), Pose2::identity()));
        assert!(close(a.compose(&b).relative_to(&a), b));
        assert!(close(b.relative_to(&a), a.inverse().compose(&b)));
        let c = Pose2::new(2.0, 0.1, 1.0);
        assert!(close(a.compose(&b).compose(&c), a.compose(&b.compose(&c))));
    }

    #[test]
    fn relative_heading_is_wrapped() {
        let r = Pose2::new(0.0, 0.0, 3.0).relative_to(&Pose2::new(0.0, 0.0, -3.0));
        assert!((r.theta - (6.0 - std::f64::consts::TAU)).abs() < 1e-15);
    }

    #[test]
    fn serialises_as_x_y_theta() {
        let text = serde_json::to_string(&Pose2::new(1.0, -2.0, 0.5)).unwrap();
        assert_eq!(text, r#"{"x":1.0,"y":-2.0,"theta":0.5}"#);
    }
}
