//! The segment Voronoi diagram of a free space's boundary by Boost.Polygon (Fortune's sweep on
//! integer input, lazy then exact predicates; `cpp/voronoi.cpp`, Debian's libboost-dev):
//! coordinates are scaled to [`SCALE`] units per metre and snapped; snapped segments that would
//! cross or overlap another (the library needs segments that meet at most at their end points)
//! are left out, which only thins the diagram, never the validity tests. The Rust port of the
//! same algorithm (`boostvoronoi`) cross-checks it in the tests and is its baseline in the
//! benchmark: Boost.Polygon is about 1.6 times faster on these inputs.

use std::ffi::{c_int, c_void};

use geo::{MultiPolygon, Simplify};

use crate::freespace::P;

/// Integer units per metre (10 µm).
pub const SCALE: f64 = 1e5;

/// Tolerance of the diagram's input, metres. The free space's curved pieces are fine polygons
/// (24-gons at obstacle corners, 96-gons for the range circles): runs of short sides turning by
/// a few degrees, whose triples of nearly collinear segments are where the segment Voronoi
/// diagram spends its time (its floating-point circle predicates give up on them and redo
/// them in exact arithmetic, about 5 µs each) and which give the GVG nothing but spokes. The
/// rings are simplified by Ramer–Douglas–Peucker within this tolerance before the diagram is
/// built (a 90° corner of a 0.25–0.35 m robot becomes two or three chords), which moves the
/// diagram by at most about as much; the roadmap's edges and clearances are still checked
/// exactly against the unsimplified free space. When the coarse input splits the roadmap of a
/// piece of the free space, the roadmap is rebuilt from the input simplified within
/// [`FALLBACK_TOLERANCE`] ([`super::Roadmap::build`]).
pub const INPUT_TOLERANCE: f64 = 0.05;

/// Tolerance of the fallback input, metres: the one used when the coarse input's roadmap
/// leaves a piece of the free space in several components (the GVG of a connected region is
/// connected).
pub const FALLBACK_TOLERANCE: f64 = 0.01;

/// The boundary segments of `region` with every ring simplified within `tolerance` metres
/// (Ramer–Douglas–Peucker, geo's `Simplify`).
pub fn simplified_boundary(region: &MultiPolygon<f64>, tolerance: f64) -> Vec<[P; 2]> {
    crate::freespace::boundary(&region.simplify(tolerance))
}

/// A finite primary Voronoi edge, as the chord between its two vertices (metres), with the
/// library's vertex indices.
#[derive(Clone, Copy, Debug)]
pub struct VEdge {
    pub a: (usize, P),
    pub b: (usize, P),
}

type Seg = [i64; 4];

fn orient(ax: i64, ay: i64, bx: i64, by: i64, cx: i64, cy: i64) -> i128 {
    (bx - ax) as i128 * (cy - ay) as i128 - (by - ay) as i128 * (cx - ax) as i128
}

fn on_box(s: &Seg, x: i64, y: i64) -> bool {
    x >= s[0].min(s[2]) && x <= s[0].max(s[2]) && y >= s[1].min(s[3]) && y <= s[1].max(s[3])
}

/// Whether two snapped segments meet anywhere other than at a shared end point.
fn conflict(s: &Seg, t: &Seg) -> bool {
    let ends_s = [(s[0], s[1]), (s[2], s[3])];
    let ends_t = [(t[0], t[1]), (t[2], t[3])];
    let o = |u: &Seg, (x, y): (i64, i64)| orient(u[0], u[1], u[2], u[3], x, y).signum();
    let (o1, o2) = (o(s, ends_t[0]), o(s, ends_t[1]));
    let (o3, o4) = (o(t, ends_s[0]), o(t, ends_s[1]));
    let shared = ends_s.iter().filter(|e| ends_t.contains(e)).count();
    if o1 == 0 && o2 == 0 {
        // Collinear: they conflict when they overlap in more than a shared end point.
        let inner = |u: &Seg, (x, y): (i64, i64), ends: &[(i64, i64); 2]| {
            on_box(u, x, y) && !ends.contains(&(x, y))
        };
        return ends_t.iter().any(|&e| inner(s, e, &ends_s))
            || ends_s.iter().any(|&e| inner(t, e, &ends_t))
            || shared == 2;
    }
    if shared > 0 {
        return false;
    }
    if o1 * o2 < 0 && o3 * o4 < 0 {
        return true;
    }
    (o1 == 0 && on_box(s, ends_t[0].0, ends_t[0].1))
        || (o2 == 0 && on_box(s, ends_t[1].0, ends_t[1].1))
        || (o3 == 0 && on_box(t, ends_s[0].0, ends_s[0].1))
        || (o4 == 0 && on_box(t, ends_s[1].0, ends_s[1].1))
}

unsafe extern "C" {
    fn vigil_segment_voronoi(
        coords: *const i32,
        n: usize,
        sink: extern "C" fn(*mut c_void, usize, f64, f64, usize, f64, f64),
        ctx: *mut c_void,
    ) -> c_int;
}

/// Collects the C++ side's edges, in diagram units, into the `Vec<VEdge>` behind `ctx`.
extern "C" fn collect(ctx: *mut c_void, a: usize, ax: f64, ay: f64, b: usize, bx: f64, by: f64) {
    // SAFETY: `ctx` is the `&mut Vec<VEdge>` that `diagram_edges` passes, alive for the call.
    let out = unsafe { &mut *(ctx as *mut Vec<VEdge>) };
    out.push(VEdge {
        a: (a, [ax, ay]),
        b: (b, [bx, by]),
    });
}

/// The finite primary edges of the diagram of snapped, non-crossing segments, in diagram units.
pub fn diagram_edges(segments: &[[i32; 4]]) -> Result<Vec<VEdge>, String> {
    let mut out: Vec<VEdge> = Vec::new();
    // SAFETY: `segments` is `n` contiguous `[i32; 4]`, read as that many (x0, y0, x1, y1);
    // `collect` only pushes onto `out`, which outlives the call.
    let status = unsafe {
        vigil_segment_voronoi(
            segments.as_ptr().cast(),
            segments.len(),
            collect,
            (&mut out as *mut Vec<VEdge>).cast(),
        )
    };
    if status != 0 {
        return Err(format!(
            "segment Voronoi diagram failed (Boost.Polygon threw) on {} segments",
            segments.len()
        ));
    }
    Ok(out)
}

/// `segments` (metres) snapped to the diagram's integer units, without the zero-length ones and
/// without those that would cross or overlap an earlier one.
pub fn snapped(segments: &[[P; 2]]) -> Vec<[i32; 4]> {
    let snap = |v: f64| (v * SCALE).round() as i64;
    let mut kept: Vec<Seg> = Vec::with_capacity(segments.len());
    for [a, b] in segments {
        let s = [snap(a[0]), snap(a[1]), snap(b[0]), snap(b[1])];
        if (s[0], s[1]) == (s[2], s[3]) {
            continue;
        }
        if kept.iter().any(|t| conflict(&s, t)) {
            continue;
        }
        kept.push(s);
    }
    kept.iter()
        .map(|s| [s[0] as i32, s[1] as i32, s[2] as i32, s[3] as i32])
        .collect()
}

/// The finite primary edges of the Voronoi diagram of `segments` (metres), each once.
pub fn primary_edges(segments: &[[P; 2]]) -> Result<Vec<VEdge>, String> {
    let mut edges = diagram_edges(&snapped(segments))?;
    for e in &mut edges {
        for v in [&mut e.a.1, &mut e.b.1] {
            *v = [v[0] / SCALE, v[1] / SCALE];
        }
    }
    Ok(edges)
}
