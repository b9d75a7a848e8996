//! Swing-foot trajectories from lift-off to touch-down: the quintic smooth-step in x, y and yaw
//! and the sextic bump z = 64 h τ³(1 − τ)³ in height, so that velocity and acceleration vanish
//! at both ends.

use serde::Serialize;

use super::footstep::{Footstep, wrap_angle};
use super::smoothstep::smoothstep;

/// A foot's pose and velocity at one instant: sole centre, world frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FootState {
    /// Sole-centre position (x, y, z), metres; z = 0 on the ground.
    pub position: [f64; 3],
    /// Yaw about the world z axis, radians.
    pub yaw: f64,
    /// Orientation as a unit quaternion (w, x, y, z) — a pure yaw.
    pub quaternion: [f64; 4],
    /// Linear velocity, m/s.
    pub velocity: [f64; 3],
    /// Yaw rate, rad/s.
    pub yaw_rate: f64,
    /// Linear acceleration, m/s².
    pub acceleration: [f64; 3],
    /// Yaw acceleration, rad/s².
    pub yaw_acceleration: f64,
}

impl FootState {
    /// A foot standing still on `step`.
    pub fn standing(step: &Footstep) -> Self {
        Self {
            position: [step.x, step.y, 0.0],
            yaw: step.theta,
            quaternion: yaw_quaternion(step.theta),
            velocity: [0.0; 3],
            yaw_rate: 0.0,
            acceleration: [0.0; 3],
            yaw_acceleration: 0.0,
        }
    }
}

/// The unit quaternion (w, x, y, z) of a rotation by `yaw` radians about z.
pub fn yaw_quaternion(yaw: f64) -> [f64; 4] {
    let (s, c) = (0.5 * yaw).sin_cos();
    [c, 0.0, 0.0, s]
}

/// A swing from footprint `from` to footprint `to` lasting `duration` seconds with apex height
/// `height` metres; the yaw turns the short way round.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Swing {
    /// Lift-off footprint.
    pub from: Footstep,
    /// Touch-down footprint.
    pub to: Footstep,
    /// Duration of the swing, seconds.
    pub duration: f64,
    /// Apex height above the ground, metres (reached at mid-swing).
    pub height: f64,
}

impl Swing {
    /// The foot's state `time` seconds after lift-off (clamped to [0, duration]).
    pub fn at(&self, time: f64) -> FootState {
        let d = self.duration;
        let tau = (time / d).clamp(0.0, 1.0);
        let [s, ds, dds] = smoothstep(tau);
        let delta = [
            self.to.x - self.from.x,
            self.to.y - self.from.y,
            wrap_angle(self.to.theta - self.from.theta),
        ];
        let u = tau * (1.0 - tau);
        let z = 64.0 * self.height * u * u * u;
        let dz = 192.0 * self.height * u * u * (1.0 - 2.0 * tau);
        let ddz = 384.0 * self.height * u * ((1.0 - 2.0 * tau).powi(2) - u);
        let yaw = self.from.theta + s * delta[2];
        FootState {
            position: [self.from.x + s * delta[0], self.from.y + s * delta[1], z],
            yaw,
            quaternion: yaw_quaternion(yaw),
            velocity: [ds * delta[0] / d, ds * delta[1] / d, dz / d],
            yaw_rate: ds * delta[2] / d,
            acceleration: [
                dds * delta[0] / (d * d),
                dds * delta[1] / (d * d),
                ddz / (d * d),
            ],
            yaw_acceleration: dds * delta[2] / (d * d),
        }
    }
}
