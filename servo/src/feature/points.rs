//! [`PointFeatures`]: a set of point features of bounded size, refilled in place each frame.

use super::{DepthChoice, ImagePoint};
use crate::ServoError;
use nalgebra::{Isometry3, Point3};

/// Up to `capacity` point features of one role (`"current"` or `"desired"`, used in errors).
/// Refilling never allocates once built.
#[derive(Clone, Debug)]
pub struct PointFeatures {
    role: &'static str,
    capacity: usize,
    points: Vec<ImagePoint>,
}

impl PointFeatures {
    /// An empty set for up to `capacity` points; `role` names it in errors.
    pub fn new(role: &'static str, capacity: usize) -> Self {
        PointFeatures {
            role,
            capacity,
            points: Vec::with_capacity(capacity),
        }
    }

    /// The features, in the order they were given.
    pub fn points(&self) -> &[ImagePoint] {
        &self.points
    }

    /// The number of features.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether the set is empty.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The largest number of points the set holds.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    fn check_count(&self, n: usize) -> Result<(), ServoError> {
        if n == 0 || n > self.capacity() {
            return Err(ServoError::Count {
                what: "features",
                reason: format!(
                    "{} features: got {n} points, need 1 to {}",
                    self.role,
                    self.capacity()
                ),
            });
        }
        Ok(())
    }

    /// The features of `model` points (metres, in the landmark's frame: a tag's
    /// [`tag_corners`](super::tag_corners) or chosen points of a CAD model) seen at the
    /// landmark pose `c_m_o` (landmark frame → optical frame; for desired features, ViSP's
    /// `cdMo`). Each point's depth is its own Z. Rejects a point behind the camera, naming it.
    pub fn set_from_pose(
        &mut self,
        c_m_o: &Isometry3<f64>,
        model: &[Point3<f64>],
    ) -> Result<(), ServoError> {
        self.check_count(model.len())?;
        let role = self.role;
        self.points.clear();
        for (i, p) in model.iter().enumerate() {
            let c = c_m_o * p;
            match ImagePoint::from_camera_point(&c, || format!("{role} point {i}")) {
                Ok(f) => self.points.push(f),
                Err(e) => {
                    self.points.clear();
                    return Err(e);
                }
            }
        }
        Ok(())
    }

    /// Features from normalised image coordinates `xy` and depths `depths` (metres), one each
    /// per point. Rejects mismatched counts, a non-finite entry and a depth ≤ 0, naming them.
    pub fn set_from_image(&mut self, xy: &[[f64; 2]], depths: &[f64]) -> Result<(), ServoError> {
        if xy.len() != depths.len() {
            return Err(ServoError::Count {
                what: "features",
                reason: format!(
                    "{} features: {} points but {} depths",
                    self.role,
                    xy.len(),
                    depths.len()
                ),
            });
        }
        self.check_count(xy.len())?;
        let role = self.role;
        self.points.clear();
        for (i, (&[x, y], &z)) in xy.iter().zip(depths).enumerate() {
            let p = ImagePoint { x, y, z };
            if let Err(e) = p.check(|| format!("{role} point {i}")) {
                self.points.clear();
                return Err(e);
            }
            self.points.push(p);
        }
        Ok(())
    }

    /// Replaces the depths by `choice` (the desired depths from `desired`, which must have as
    /// many points). [`DepthChoice::Current`] leaves them as they are.
    pub fn apply_depth(
        &mut self,
        choice: DepthChoice,
        desired: &PointFeatures,
    ) -> Result<(), ServoError> {
        match choice {
            DepthChoice::Current => {}
            DepthChoice::Desired => {
                if desired.len() != self.len() {
                    return Err(ServoError::Count {
                        what: "features",
                        reason: format!(
                            "{} current but {} desired points",
                            self.len(),
                            desired.len()
                        ),
                    });
                }
                for (p, d) in self.points.iter_mut().zip(&desired.points) {
                    p.z = d.z;
                }
            }
            DepthChoice::Constant(z) => {
                if !(z.is_finite() && z > 0.0) {
                    return Err(ServoError::Option {
                        option: "depth",
                        reason: format!("constant depth {z} m is not finite and > 0"),
                    });
                }
                self.points.iter_mut().for_each(|p| p.z = z);
            }
            DepthChoice::Mean => {
                let z = self.points.iter().map(|p| p.z).sum::<f64>() / self.len() as f64;
                self.points.iter_mut().for_each(|p| p.z = z);
            }
        }
        Ok(())
    }
}
