//! Shared scenes, point features and an independent oracle of eq. (7) for the stack-of-tasks
//! tests.

#![allow(dead_code)]

use nalgebra::{DMatrix, DVector, Isometry3, Point3, Translation3, Vector3};
use vigil_servo::feature::{DepthChoice, PointFeatures};
use vigil_servo::gaze::GazeFeed;
use vigil_servo::law::{InteractionChoice, form};
use vigil_wholebody::kinematics::com;
use vigil_wholebody::sot::{
    ComTask, FramePoseTask, GazeTask, JointLimitTask, Level, PostureTask, Stack, Task,
};
use vigil_wholebody::{Data, Frame, Model};

pub const MODEL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../datasets/robots/hrp2c/hrp2c.model.json"
);

/// Five points about 2 m in front of the camera at `data`, not coplanar (world frame, m).
pub fn scene(model: &Model, data: &Data) -> Vec<Point3<f64>> {
    let camera = data.camera_optical_pose(model.camera_id("head_camera").unwrap());
    [
        [0.0, 0.0, 2.0],
        [0.3, 0.2, 2.2],
        [-0.25, 0.15, 1.8],
        [0.2, -0.3, 2.5],
        [-0.3, -0.2, 2.1],
    ]
    .iter()
    .map(|&[x, y, z]| camera.transform_point(&Point3::new(x, y, z)))
    .collect()
}

/// Normalised image coordinates `(X/Z, Y/Z)` of `points` in the optical frame of `camera`.
pub fn project(data: &Data, camera: usize, points: &[Point3<f64>]) -> DVector<f64> {
    let pose = data.camera_optical_pose(camera);
    let mut s = DVector::zeros(2 * points.len());
    for (i, p) in points.iter().enumerate() {
        let c = pose.inverse_transform_point(p);
        s[2 * i] = c.x / c.z;
        s[2 * i + 1] = c.y / c.z;
    }
    s
}

/// The servo's point features of world `points` seen through `camera` at `data` (the world is
/// the landmark frame; its pose in the optical frame is the camera pose's inverse).
pub fn features(data: &Data, camera: usize, points: &[Point3<f64>]) -> PointFeatures {
    let mut f = PointFeatures::new("current", points.len());
    f.set_from_pose(&data.camera_optical_pose(camera).inverse(), points)
        .unwrap();
    f
}

/// The point interaction matrix (2 rows per point, optical-frame screw `(v, ω)`) of `points`
/// at `data`, as `vigil_servo` forms it.
pub fn point_interaction(data: &Data, camera: usize, points: &[Point3<f64>]) -> DMatrix<f64> {
    let f = features(data, camera, points);
    let mut l = DMatrix::zeros(2 * points.len(), 6);
    let mut e = vec![0.0; 2 * points.len()];
    form(
        InteractionChoice::Current,
        DepthChoice::Current,
        f.points(),
        f.points(),
        &mut l,
        &mut e,
    )
    .unwrap();
    l
}

/// Level 0: both feet and the CoM, each offset from where they are by `offset` (m, rad).
pub fn feet_and_com(model: &Model, data: &Data, offset: f64) -> Level {
    let shift = Translation3::new(offset, -offset, 0.5 * offset);
    let mut tasks: Vec<Box<dyn Task>> = Vec::new();
    for foot in ["left_foot", "right_foot"] {
        let frame = Frame::Site(model.site_id(foot).unwrap());
        let target: Isometry3<f64> = shift * data.frame_pose(frame);
        tasks.push(Box::new(FramePoseTask::new(model, foot, frame, target)));
    }
    let target = com(model, data) + Vector3::new(offset, 0.0, -offset);
    tasks.push(Box::new(ComTask::new(model, target, false)));
    Level::new(tasks, 10.0, 1e-3)
}

/// The four-level stack: feet + CoM (15 rows) / a 10-D gaze on five points / joint
/// limits with buffer `margin` / the home posture. Feed the gaze with [`feed_gaze`].
pub fn four_levels(model: &Model, data: &Data, margin: f64) -> Stack {
    let camera = model.camera_id("head_camera").unwrap();
    let home = model.keyframe("home").unwrap().clone();
    let levels = vec![
        feet_and_com(model, data, 0.01),
        Level::new(
            vec![Box::new(GazeTask::new(model, "gaze", camera, 10).unwrap())],
            5.0,
            1e-3,
        ),
        Level::new(
            vec![Box::new(JointLimitTask::new(model, margin))],
            10.0,
            1e-2,
        ),
        Level::new(vec![Box::new(PostureTask::new(model, home))], 1.0, 1e-2),
    ];
    Stack::new(model, levels).unwrap()
}

/// Sets the gaze task (level 1, task 0) to drive `points` to `desired` at `data`.
pub fn feed_gaze(stack: &mut Stack, data: &Data, points: &[Point3<f64>], desired: &DVector<f64>) {
    let xy: Vec<[f64; 2]> = desired
        .as_slice()
        .chunks_exact(2)
        .map(|c| [c[0], c[1]])
        .collect();
    let mut feeder = GazeFeeder::new(points.len());
    feeder.feed(stack, data, points, &xy);
}

/// The servo's features and feed of the gaze task (level 1, task 0), sized once so that
/// [`GazeFeeder::feed`] does not allocate.
pub struct GazeFeeder {
    current: PointFeatures,
    desired: PointFeatures,
    depths: Vec<f64>,
    feed: GazeFeed,
}

impl GazeFeeder {
    /// Room for `n` points.
    pub fn new(n: usize) -> GazeFeeder {
        GazeFeeder {
            current: PointFeatures::new("current", n),
            desired: PointFeatures::new("desired", n),
            depths: vec![1.0; n],
            feed: GazeFeed::new(n, InteractionChoice::Current, DepthChoice::Current).unwrap(),
        }
    }

    /// Feeds the gaze task with `points` (world) towards the normalised image coordinates
    /// `desired` (the current interaction matrix: the desired depths do not enter).
    pub fn feed(
        &mut self,
        stack: &mut Stack,
        data: &Data,
        points: &[Point3<f64>],
        desired: &[[f64; 2]],
    ) {
        let gaze = stack.task_mut::<GazeTask>(1, 0).unwrap();
        let pose = data.camera_optical_pose(gaze.camera()).inverse();
        self.current.set_from_pose(&pose, points).unwrap();
        self.desired
            .set_from_image(desired, &self.depths[..desired.len()])
            .unwrap();
        self.feed
            .feed_visual(gaze, self.current.points(), self.desired.points())
            .unwrap();
    }
}

/// Relative singular-value threshold of the stack's rank decisions.
pub const RANK_TOLERANCE: f64 = 1e-6;

/// Eq. (7) solved with nalgebra's SVD of each projected Jacobian `J̃ = U Σ Vᵀ` (an oracle
/// sharing no code with the stack): the step `Σ_{σ > tol·σ_max} vⱼ σⱼ/(σⱼ² + k²) uⱼᵀ ρ` and
/// the projector update `P −= Σ_{σ > tol·σ_max} vⱼ vⱼᵀ`, on the last solve's Jacobians and
/// errors of `stack`.
pub fn eq7_svd(stack: &Stack, n: usize) -> DVector<f64> {
    let mut qdot = DVector::zeros(n);
    let mut projector = DMatrix::identity(n, n);
    for (i, level) in stack.levels().iter().enumerate() {
        let (jac, error) = (&stack.jacobian(i), stack.error(i));
        let projected = jac * &projector;
        let residual = -error * level.gain - jac * &qdot;
        let svd = projected.clone().svd(true, true);
        let (u, v_t) = (svd.u.unwrap(), svd.v_t.unwrap());
        let largest = svd.singular_values.max();
        let k2 = level.damping * level.damping;
        let mut step = DVector::zeros(n);
        for (j, &s) in svd.singular_values.iter().enumerate() {
            if s > RANK_TOLERANCE * largest {
                let v = v_t.row(j).transpose();
                step += &v * (s / (s * s + k2) * u.column(j).dot(&residual));
                projector -= &v * v.transpose();
            }
        }
        qdot += step;
    }
    qdot
}
