//! # vigil-vision — what the camera sees
//!
//! Camera models, AprilTag detection over Debian's libapriltag, per-landmark tracking state and
//! readers for recorded image sequences. Its observations (corners, pose, id) feed `vigil-servo`.
