//! The scene format (in progress).
