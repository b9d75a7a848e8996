//! The one place where scene types become synthesis types and back: field of view, poses,
//! queries for one guiding landmark, and the heading the planner gives intermediate points.

use crate::freespace::P;
use crate::scene::Scene;
use crate::synthesis::{self, Fov, Pose, Query, wrap};

/// The synthesis field of view of the scene's robot.
pub fn fov(scene: &Scene) -> Fov {
    Fov {
        min: scene.robot.fov.0,
        max: scene.robot.fov.1,
    }
}

/// A scene configuration [x, y, θ] (metres, radians) as a synthesis pose.
pub fn pose(c: [f64; 3]) -> Pose {
    Pose::new(c[0], c[1], c[2])
}

/// A synthesis pose as [x, y, θ].
pub fn config(p: Pose) -> [f64; 3] {
    [p.x, p.y, p.theta]
}

/// Planar position of landmark `k`.
pub fn landmark_xy(scene: &Scene, k: usize) -> P {
    let l = &scene.landmarks[k].position;
    [l[0], l[1]]
}

/// The heading at `p` that puts landmark `l` at the centre of the field of view.
pub fn centred_heading(p: P, l: P, fov: Fov) -> f64 {
    wrap((l[1] - p[1]).atan2(l[0] - p[0]) - 0.5 * (fov.min + fov.max))
}

/// The pose at `p` with landmark `k` centred in the field of view.
pub fn centred_pose(scene: &Scene, k: usize, p: P) -> Pose {
    Pose::new(
        p[0],
        p[1],
        centred_heading(p, landmark_xy(scene, k), fov(scene)),
    )
}

/// The free-space synthesis query from `a` to `b` guided by landmark `k`, with the scene's Q
/// and sensor range.
pub fn query(scene: &Scene, k: usize, a: Pose, b: Pose) -> Query {
    let (r_min, r_max) = scene.robot.range;
    Query {
        start: a,
        goal: b,
        landmark: landmark_xy(scene, k),
        fov: fov(scene),
        q: scene.planner.q_backward,
        r_min: (r_min > 0.0).then_some(r_min),
        r_max: r_max.is_finite().then_some(r_max),
    }
}

/// The synthesis path from `a` to `b` guided by landmark `k`, if the synthesis serves it.
pub fn shortest(scene: &Scene, k: usize, a: Pose, b: Pose) -> Option<synthesis::Path> {
    synthesis::shortest(&query(scene, k, a, b)).ok()
}
