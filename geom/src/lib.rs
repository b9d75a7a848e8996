//! The vocabulary the vigil crates share, defined once: the planar pose and angle wrapping
//! ([`Pose2`], [`wrap_angle`]), feet, footprints and the sole ([`Foot`], [`Footprint`],
//! [`Sole`], the one footprint JSON reader [`footprints_from_json`] over the small JSON reader
//! [`json`]), the tag's corner model
//! ([`tag`]) and the face of an obstacle a landmark is mounted on ([`mounting`]).
//!
//! Frames and units: world frame z up, ground at z = 0; metres and radians; headings
//! counter-clockwise from world x.

pub mod angle;
pub mod foot;
pub mod json;
pub mod mounting;
pub mod pose;
pub mod tag;

pub use angle::wrap_angle;
pub use foot::{
    Foot, Footprint, FootprintError, MAX_COORDINATE, Sole, footprints_from_json, footprints_of,
};
pub use json::{Json, JsonError};
pub use mounting::{FACE_TOLERANCE, Mounting, mounting};
pub use pose::Pose2;
