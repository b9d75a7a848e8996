//! The corners of a square tag in its own frame, in the order the detector reports them.

use nalgebra::Point3;

/// The four corners of a square tag of side `size` (metres) in ViSP's tag frame (origin at the
/// centre, x right, y up, z out of the tag towards the viewer), in the order of libapriltag's
/// detection corners (`docs/vision.md`): libapriltag's frame has y down and z into the tag,
/// corners `(−s/2, s/2)`, `(s/2, s/2)`, `(s/2, −s/2)`, `(−s/2, −s/2)`; ViSP's frame is that one
/// turned by π about x, which negates y. So `corners[k]` projected through a tag pose `cMo`
/// lands on detection corner `k`.
pub fn tag_corners(size: f64) -> [Point3<f64>; 4] {
    let h = size / 2.0;
    [(-h, -h), (h, -h), (h, h), (-h, h)].map(|(x, y)| Point3::new(x, y, 0.0))
}
