//! Visual features: point features from a landmark's points at a pose or from an image, their
//! interaction matrices, the depth they use, and the centroid for centering.
//!
//! Frame: the camera's optical frame (x right, y down, z forward, metres); the camera velocity
//! screw is `(v, ω)` in that frame, ViSP's order.

mod centroid;
mod depth;
mod point;
mod points;

pub use centroid::centroid;
pub use depth::DepthChoice;
pub use point::ImagePoint;
pub use points::PointFeatures;
/// The corners of a square tag in ViSP's tag frame, in detection order (vigil-geom's tag
/// corner model).
pub use vigil_geom::tag::tag_corners;
