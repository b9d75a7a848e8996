//! [`GazeFeed`]: the servo's side of the stack's visual tasks — it forms `L̂` and `e` of the
//! landmark's point features and the centering feature and writes them into
//! `vigil_wholebody::sot::GazeTask`s, whose Jacobian is `L̂ · J_c(q)` of the head camera.
//!
//! The visual task is sized once for the largest feature set: a set of n points fills the
//! first 2n rows and leaves the others zero, which the stack drops exactly, so the target
//! landmark (and its number of points) can change between steps without rebuilding the stack.

use crate::ServoError;
use crate::feature::{DepthChoice, ImagePoint, centroid};
use crate::law::{InteractionChoice, form};
use nalgebra::{DMatrix, Matrix2x6};
use vigil_wholebody::sot::GazeTask;

/// Forms and feeds the visual task (2·`max_points` rows) and the centering task (2 rows).
#[derive(Clone, Debug)]
pub struct GazeFeed {
    interaction: InteractionChoice,
    depth: DepthChoice,
    l: DMatrix<f64>,
    e: Vec<f64>,
    centering_l: DMatrix<f64>,
    active: usize,
}

impl GazeFeed {
    /// A feed for sets of up to `max_points` points, with the `interaction` and `depth` choices
    /// of the law (the stack's level does the inversion and sets the rate).
    pub fn new(
        max_points: usize,
        interaction: InteractionChoice,
        depth: DepthChoice,
    ) -> Result<Self, ServoError> {
        if max_points == 0 {
            return Err(ServoError::Count {
                what: "features",
                reason: "a gaze feed needs room for at least one point".into(),
            });
        }
        Ok(GazeFeed {
            interaction,
            depth,
            l: DMatrix::zeros(2 * max_points, 6),
            e: vec![0.0; 2 * max_points],
            centering_l: DMatrix::zeros(2, 6),
            active: 0,
        })
    }

    /// The number of rows of the visual task this feed fills: 2·`max_points`.
    pub fn rows(&self) -> usize {
        self.e.len()
    }

    /// The number of rows the last [`feed_visual`](GazeFeed::feed_visual) made active (2n).
    pub fn active_rows(&self) -> usize {
        self.active
    }

    /// The error `e` (2·max rows, zero beyond the active ones) of the last visual feed.
    pub fn error(&self) -> &[f64] {
        &self.e
    }

    /// Feeds `task` (2·`max_points` rows) with `e = s − s*` and `L̂` of `current` towards
    /// `desired`; the rows beyond 2n are zero, i.e. inactive. On an error the task keeps its
    /// previous features.
    pub fn feed_visual(
        &mut self,
        task: &mut GazeTask,
        current: &[ImagePoint],
        desired: &[ImagePoint],
    ) -> Result<(), ServoError> {
        self.active = form(
            self.interaction,
            self.depth,
            current,
            desired,
            &mut self.l,
            &mut self.e,
        )?;
        task.set_features(self.l.as_view(), &self.e)?;
        Ok(())
    }

    /// Feeds the centering `task` (2 rows): the centroid of `current` towards `target`
    /// (normalised coordinates; the centroid of the desired features keeps the two tasks
    /// consistent), with the centroid's interaction matrix at the current depths.
    pub fn feed_centering(
        &mut self,
        task: &mut GazeTask,
        current: &[ImagePoint],
        target: [f64; 2],
    ) -> Result<(), ServoError> {
        if current.is_empty() {
            return Err(ServoError::Count {
                what: "features",
                reason: "centering needs at least one current point".into(),
            });
        }
        for (i, p) in current.iter().enumerate() {
            p.check(|| format!("current point {i}"))?;
        }
        for (k, v) in target.iter().enumerate() {
            if !v.is_finite() {
                return Err(ServoError::Feature {
                    feature: "centering target".into(),
                    field: ["x", "y"][k],
                    reason: format!("{v} is not finite"),
                });
            }
        }
        let (c, l) = centroid(current);
        self.centering_l
            .copy_from(&Matrix2x6::from_fn(|r, col| l[r][col]));
        let e = [c[0] - target[0], c[1] - target[1]];
        task.set_features(self.centering_l.as_view(), &e)?;
        Ok(())
    }

    /// Makes `task` (the visual or the centering task) inactive, all rows zero: no landmark to
    /// servo on.
    pub fn clear(&mut self, task: &mut GazeTask) -> Result<(), ServoError> {
        self.l.fill(0.0);
        self.e.fill(0.0);
        self.active = 0;
        let k = task.interaction().nrows().min(self.e.len());
        task.set_features(self.l.rows(0, k), &self.e[..k])?;
        Ok(())
    }
}
