//! The one error type of vigil-vision.

use std::path::PathBuf;

/// Everything that can go wrong in vigil-vision. Messages name the input (file, field, family)
/// and the reason.
#[derive(Debug, thiserror::Error)]
pub enum VisionError {
    /// The image file does not exist.
    #[error("image file {path}: no such file")]
    ImageNotFound {
        /// The path as given.
        path: PathBuf,
    },
    /// The image file exists but could not be read (permissions, a directory, I/O error).
    #[error("image file {path}: cannot read: {source}")]
    ImageRead {
        /// The path as given.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The image file is empty (0 bytes).
    #[error("image file {path}: empty file (0 bytes)")]
    ImageEmptyFile {
        /// The path as given.
        path: PathBuf,
    },
    /// The image file's bytes are not a decodable image: unknown format, corrupt or truncated.
    #[error("image file {path}: cannot decode: {reason}")]
    ImageDecode {
        /// The path as given.
        path: PathBuf,
        /// The decoder's explanation.
        reason: String,
    },
    /// The image decoded to zero pixels.
    #[error("image file {path}: zero-size image ({width}×{height} pixels)")]
    ImageZeroSize {
        /// The path as given.
        path: PathBuf,
        /// Width in pixels.
        width: u32,
        /// Height in pixels.
        height: u32,
    },
    /// An in-memory image buffer is inconsistent with its width, height or stride.
    #[error("image buffer: {field} {reason}")]
    ImageBuffer {
        /// The offending field: `width`, `height`, `stride` or `data`.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// A tag family name that is not one of libapriltag 3.3's families.
    #[error("unknown AprilTag family {name:?}: expected one of {expected}")]
    UnknownFamily {
        /// The name as given.
        name: String,
        /// The accepted canonical names, comma-separated.
        expected: String,
    },
    /// A detector option outside its valid range.
    #[error("AprilTag detector option {field} = {value}: {reason}")]
    InvalidOption {
        /// The option's field name in [`crate::apriltag::DetectorOptions`].
        field: &'static str,
        /// The rejected value, formatted.
        value: String,
        /// Why it is rejected.
        reason: String,
    },
    /// A tag id that the family does not have.
    #[error("AprilTag family {family}: id {id} out of range (the family has ids 0..{count})")]
    TagIdOutOfRange {
        /// The family's canonical name.
        family: &'static str,
        /// The requested id.
        id: u32,
        /// How many codes the family has.
        count: u32,
    },
    /// A tag size that is not a positive number of metres.
    #[error("tag pose: tag size {size} m must be a positive finite number")]
    TagSize {
        /// The rejected size.
        size: f64,
    },
    /// Four corners from which no pose can be computed.
    #[error("tag pose: degenerate corners: {reason}")]
    DegenerateCorners {
        /// What is wrong with them.
        reason: String,
    },
    /// libapriltag returned no object (allocation failure or a broken installation).
    #[error("libapriltag: {what} failed")]
    AprilTag {
        /// The C call that failed, e.g. `tag36h11_create()`.
        what: String,
    },
    /// The Rust FFI declarations disagree with the installed libapriltag headers.
    #[error(
        "libapriltag's struct layout differs from vigil's FFI declarations ({}); \
         vigil-vision supports libapriltag 3.3",
        mismatches.join("; ")
    )]
    AbiMismatch {
        /// One line per differing size or offset.
        mismatches: Vec<String>,
    },
    /// A camera file could not be read.
    #[error("camera file {}: cannot read: {source}", path.display())]
    CameraRead {
        /// The file as given.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// A camera file is not well-formed XML or YAML.
    #[error("camera file {}: {reason}", path.display())]
    CameraSyntax {
        /// The file as given.
        path: PathBuf,
        /// The parser's explanation.
        reason: String,
    },
    /// A field of a camera file is missing, not a number, or out of range.
    #[error("camera file {}: {field}: {reason}", path.display())]
    CameraField {
        /// The file as given.
        path: PathBuf,
        /// The element or key, with its line where known.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A camera parameter given in code is invalid.
    #[error("camera parameter {field}: {reason}")]
    CameraParameter {
        /// The parameter: `px`, `py`, `u0`, `v0`, `size`, `fovy` or a distortion coefficient.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// A 4×4 matrix that is not a rigid transform.
    #[error("rigid transform: {reason}")]
    Transform {
        /// What is wrong with it.
        reason: String,
    },
    /// A point cannot be projected: it is not in front of the camera.
    #[error("cannot project a point with z = {z} (it must lie in front of the camera)")]
    BehindCamera {
        /// Its depth in the optical frame, metres.
        z: f64,
    },
    /// An image sequence's folder, pattern or glob matched no image file.
    #[error("image sequence {source_spec:?}: no image files found")]
    SequenceEmpty {
        /// The folder, pattern or glob as given.
        source_spec: String,
    },
    /// An image sequence's folder does not exist or cannot be listed.
    #[error("image sequence {}: cannot list: {source}", path.display())]
    SequenceList {
        /// The folder as given.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// A `%d` pattern or glob is malformed.
    #[error("image sequence {spec:?}: {reason}")]
    SequencePattern {
        /// The pattern as given.
        spec: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A sequence's metadata file (timestamps, ground-truth pose) could not be read.
    #[error("{}: cannot read: {source}", path.display())]
    MetadataRead {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// A timestamps file is malformed (line 0: the file as a whole).
    #[error("{}:{line}: {reason}", path.display())]
    Timestamps {
        /// The file.
        path: PathBuf,
        /// 1-based line, or 0 for the file as a whole.
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// A ground-truth pose file is malformed.
    #[error("pose file {}: {reason}", path.display())]
    PoseFile {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A frame index past the end of a sequence.
    #[error("frame {index} requested from a sequence of {len} frames")]
    NoSuchFrame {
        /// The index asked for.
        index: usize,
        /// The number of frames.
        len: usize,
    },
}
