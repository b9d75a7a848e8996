//! Visual features: point features from a landmark's points at a pose or from an image, their
//! interaction matrices, the depth they use, and the centroid for centering.
//!
//! Frame: the camera's optical frame (x right, y down, z forward, metres); the camera velocity
//! screw is `(v, ω)` in that frame, ViSP's order.

mod centroid;
mod depth;
mod point;
mod points;
mod tag;

pub use centroid::centroid;
pub use depth::DepthChoice;
pub use point::ImagePoint;
pub use points::PointFeatures;
pub use tag::tag_corners;
