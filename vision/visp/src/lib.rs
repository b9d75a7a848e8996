//! # vigil-visp — the bridge to ViSP
//!
//! A `cxx` bridge to Debian's ViSP 3.5: `vpMbGenericTracker` for CAD-modelled landmarks, and
//! `vpDetectorAprilTag` and `vpServo` as cross-checks in tests. GPL-2.0-or-later like ViSP;
//! the other vigil crates build without it.
