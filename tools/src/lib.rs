//! # vigil-py — the Python face of vigil
//!
//! The extension module `vigil._core`, built by maturin into the Python package `vigil`
//! (source under `tools/python/vigil`). Each submodule of `_core` wraps one crate:
//! `camera` and `sequence` (camera models and image sequences), `geom` (vigil-geom's footprints and
//! their JSON reader), `planner` (planning among obstacles: `Planner`, `Plan`), `scene`
//! (vigil-planner's scene format, the typed `Scene`), `synthesis` (free-space optimal paths),
//! `vision` (AprilTag detection), `wholebody` (humanoid kinematics and walking) and, with the `visp` feature, `visp` (ViSP's model-based
//! tracker). The Python package adds the `vigil` command line, plots and videos on top.

use pyo3::prelude::*;

mod camera;
mod gaze;
mod geom;
mod planner;
mod pyjson;
mod scene;
mod sequence;
mod servo;
mod synthesis;
mod track;
mod vision;
#[cfg(feature = "visp")]
mod visp;
mod walk;
mod wholebody;

/// Adds `name` as a submodule of `parent`, filled by `fill`, and makes it importable as
/// `vigil._core.<name>`.
fn add_submodule(
    parent: &Bound<'_, PyModule>,
    name: &str,
    fill: impl FnOnce(&Bound<'_, PyModule>) -> PyResult<()>,
) -> PyResult<()> {
    let py = parent.py();
    let module = PyModule::new(py, name)?;
    fill(&module)?;
    parent.add_submodule(&module)?;
    py.import("sys")?
        .getattr("modules")?
        .set_item(format!("vigil._core.{name}"), &module)?;
    Ok(())
}

/// The compiled core of the `vigil` Python package.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    add_submodule(m, "camera", camera::register)?;
    add_submodule(m, "gaze", gaze::register)?;
    add_submodule(m, "geom", geom::register)?;
    add_submodule(m, "planner", planner::register)?;
    add_submodule(m, "scene", scene::register)?;
    add_submodule(m, "sequence", sequence::register)?;
    add_submodule(m, "servo", servo::register)?;
    add_submodule(m, "synthesis", synthesis::register)?;
    add_submodule(m, "track", track::register)?;
    add_submodule(m, "vision", vision::register)?;
    add_submodule(m, "walk", walk::register)?;
    add_submodule(m, "wholebody", wholebody::register)?;
    #[cfg(feature = "visp")]
    add_submodule(m, "visp", visp::register)?;
    Ok(())
}
