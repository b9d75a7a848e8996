//! The hand-written C interface to Debian's libapriltag 3.3 (`/usr/include/apriltag`).
//!
//! Only the structs and fields vigil touches are declared. [`layout_mismatches`] compares every
//! declared size and offset with the values the installed headers give (`layout.c`, compiled by
//! `build.rs`); [`super::Detector::new`] refuses to run if they differ, so a libapriltag whose
//! layout moved fails loudly instead of reading garbage. The `apriltag-sys` crate is not used:
//! its 0.4 layout does not match 3.3 (its `matd_t` differs).

// Names follow the C headers, so that `layout.c` and this file can be read side by side.
#![allow(non_camel_case_types, non_snake_case)]

use std::ffi::{CStr, c_char, c_float, c_int, c_uint, c_void};
use std::mem::{offset_of, size_of};

/// `image_u8_t`: an 8-bit image header; pixel (x, y) is `buf[y * stride + x]`.
#[repr(C)]
pub struct image_u8_t {
    pub width: i32,
    pub height: i32,
    pub stride: i32,
    pub buf: *mut u8,
}

/// `zarray_t`: a growable array of `el_sz`-byte elements.
#[repr(C)]
pub struct zarray_t {
    pub el_sz: usize,
    pub size: c_int,
    pub alloc: c_int,
    pub data: *mut c_char,
}

/// `matd_t`: a row-major `nrows × ncols` matrix of doubles stored inline after the header.
#[repr(C)]
pub struct matd_t {
    pub nrows: c_uint,
    pub ncols: c_uint,
    pub data: [f64; 0],
}

/// `apriltag_family_t`: a tag family's codes and bit layout.
#[repr(C)]
pub struct apriltag_family_t {
    pub ncodes: u32,
    pub codes: *mut u64,
    pub width_at_border: c_int,
    pub total_width: c_int,
    pub reversed_border: bool,
    pub nbits: u32,
    pub bit_x: *mut u32,
    pub bit_y: *mut u32,
    pub h: u32,
    pub name: *mut c_char,
    pub impl_: *mut c_void,
}

/// `apriltag_detection_t`: one decoded tag.
#[repr(C)]
pub struct apriltag_detection_t {
    pub family: *mut apriltag_family_t,
    pub id: c_int,
    pub hamming: c_int,
    pub decision_margin: c_float,
    pub H: *mut matd_t,
    pub c: [f64; 2],
    pub p: [[f64; 2]; 4],
}

/// The leading fields of `apriltag_detector_t` (tuning options). The struct is only ever
/// allocated and freed by libapriltag, so the rest (statistics, worker pool, mutex) stays opaque.
#[repr(C)]
pub struct apriltag_detector_t {
    pub nthreads: c_int,
    pub quad_decimate: c_float,
    pub quad_sigma: c_float,
    pub refine_edges: bool,
    pub decode_sharpening: f64,
    pub debug: bool,
    _opaque: [u8; 0],
}

/// A family's constructor and destructor (`tag36h11_create` / `tag36h11_destroy`, …).
pub type FamilyCreate = unsafe extern "C" fn() -> *mut apriltag_family_t;
/// See [`FamilyCreate`].
pub type FamilyDestroy = unsafe extern "C" fn(*mut apriltag_family_t);

#[link(name = "apriltag")]
unsafe extern "C" {
    pub fn apriltag_detector_create() -> *mut apriltag_detector_t;
    pub fn apriltag_detector_add_family_bits(
        td: *mut apriltag_detector_t,
        fam: *mut apriltag_family_t,
        bits_corrected: c_int,
    );
    pub fn apriltag_detector_destroy(td: *mut apriltag_detector_t);
    pub fn apriltag_detector_detect(
        td: *mut apriltag_detector_t,
        im_orig: *mut image_u8_t,
    ) -> *mut zarray_t;
    pub fn apriltag_detections_destroy(detections: *mut zarray_t);
    pub fn apriltag_to_image(fam: *mut apriltag_family_t, idx: c_int) -> *mut image_u8_t;

    pub fn tag16h5_create() -> *mut apriltag_family_t;
    pub fn tag16h5_destroy(tf: *mut apriltag_family_t);
    pub fn tag25h9_create() -> *mut apriltag_family_t;
    pub fn tag25h9_destroy(tf: *mut apriltag_family_t);
    pub fn tag36h10_create() -> *mut apriltag_family_t;
    pub fn tag36h10_destroy(tf: *mut apriltag_family_t);
    pub fn tag36h11_create() -> *mut apriltag_family_t;
    pub fn tag36h11_destroy(tf: *mut apriltag_family_t);
    pub fn tagCircle21h7_create() -> *mut apriltag_family_t;
    pub fn tagCircle21h7_destroy(tf: *mut apriltag_family_t);
    pub fn tagCircle49h12_create() -> *mut apriltag_family_t;
    pub fn tagCircle49h12_destroy(tf: *mut apriltag_family_t);
    pub fn tagCustom48h12_create() -> *mut apriltag_family_t;
    pub fn tagCustom48h12_destroy(tf: *mut apriltag_family_t);
    pub fn tagStandard41h12_create() -> *mut apriltag_family_t;
    pub fn tagStandard41h12_destroy(tf: *mut apriltag_family_t);
    pub fn tagStandard52h13_create() -> *mut apriltag_family_t;
    pub fn tagStandard52h13_destroy(tf: *mut apriltag_family_t);
}

#[link(name = "apriltag-utils")]
unsafe extern "C" {
    /// Frees an image allocated by libapriltag (header and pixels).
    pub fn image_u8_destroy(im: *mut image_u8_t);
}

/// One entry of `layout.c`'s table: a name ("Type.field" or "sizeof Type") and its value.
#[repr(C)]
struct LayoutEntry {
    name: *const c_char,
    value: usize,
}

unsafe extern "C" {
    fn vigil_apriltag_layout(count: *mut usize) -> *const LayoutEntry;
}

macro_rules! layout {
    ($($kind:ident $ty:ident $(. $field:ident)?),* $(,)?) => {
        vec![$(layout!(@entry $kind $ty $(. $field)?)),*]
    };
    (@entry size $ty:ident) => {
        (concat!("sizeof ", stringify!($ty)).to_string(), size_of::<$ty>())
    };
    (@entry offset $ty:ident . $field:ident) => {
        (
            // `impl` is a Rust keyword, hence the field `impl_`: drop the underscore.
            concat!(stringify!($ty), ".", stringify!($field)).trim_end_matches('_').to_string(),
            offset_of!($ty, $field),
        )
    };
}

/// The sizes and offsets this module declares, named as `layout.c` names them.
fn rust_layout() -> Vec<(String, usize)> {
    layout![
        size image_u8_t,
        offset image_u8_t.width,
        offset image_u8_t.height,
        offset image_u8_t.stride,
        offset image_u8_t.buf,
        size zarray_t,
        offset zarray_t.el_sz,
        offset zarray_t.size,
        offset zarray_t.alloc,
        offset zarray_t.data,
        size matd_t,
        offset matd_t.nrows,
        offset matd_t.ncols,
        offset matd_t.data,
        size apriltag_family_t,
        offset apriltag_family_t.ncodes,
        offset apriltag_family_t.codes,
        offset apriltag_family_t.width_at_border,
        offset apriltag_family_t.total_width,
        offset apriltag_family_t.reversed_border,
        offset apriltag_family_t.nbits,
        offset apriltag_family_t.bit_x,
        offset apriltag_family_t.bit_y,
        offset apriltag_family_t.h,
        offset apriltag_family_t.name,
        offset apriltag_family_t.impl_,
        size apriltag_detection_t,
        offset apriltag_detection_t.family,
        offset apriltag_detection_t.id,
        offset apriltag_detection_t.hamming,
        offset apriltag_detection_t.decision_margin,
        offset apriltag_detection_t.H,
        offset apriltag_detection_t.c,
        offset apriltag_detection_t.p,
        offset apriltag_detector_t.nthreads,
        offset apriltag_detector_t.quad_decimate,
        offset apriltag_detector_t.quad_sigma,
        offset apriltag_detector_t.refine_edges,
        offset apriltag_detector_t.decode_sharpening,
        offset apriltag_detector_t.debug,
    ]
}

/// The sizes and offsets the C compiler reports for the installed headers.
fn c_layout() -> Vec<(String, usize)> {
    let mut count = 0usize;
    // SAFETY: `vigil_apriltag_layout` returns a pointer to a static array of `count` entries
    // whose names are static NUL-terminated strings.
    unsafe {
        let entries = vigil_apriltag_layout(&mut count);
        std::slice::from_raw_parts(entries, count)
            .iter()
            .map(|e| {
                (
                    CStr::from_ptr(e.name).to_string_lossy().into_owned(),
                    e.value,
                )
            })
            .collect()
    }
}

/// Every difference between the Rust declarations and the C headers, one line each, e.g.
/// `"apriltag_detection_t.H: Rust offset 24, C offset 32"`; empty when they agree.
pub fn layout_mismatches() -> Vec<String> {
    let c = c_layout();
    let rust = rust_layout();
    let mut problems = Vec::new();
    for (name, c_value) in &c {
        match rust.iter().find(|(n, _)| n == name) {
            Some((_, r_value)) if r_value == c_value => {}
            Some((_, r_value)) => problems.push(format!("{name}: Rust {r_value}, C {c_value}")),
            None => problems.push(format!("{name}: measured in C but not declared in Rust")),
        }
    }
    for (name, _) in &rust {
        if !c.iter().any(|(n, _)| n == name) {
            problems.push(format!("{name}: declared in Rust but not measured in C"));
        }
    }
    problems
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rust_declarations_match_the_installed_c_headers() {
        assert_eq!(layout_mismatches(), Vec::<String>::new());
    }

    #[test]
    fn layout_check_covers_every_declared_struct() {
        let names: Vec<String> = c_layout().into_iter().map(|(n, _)| n).collect();
        for ty in [
            "image_u8_t",
            "zarray_t",
            "matd_t",
            "apriltag_family_t",
            "apriltag_detection_t",
        ] {
            assert!(names.contains(&format!("sizeof {ty}")), "no size for {ty}");
        }
        assert!(names.contains(&"apriltag_detector_t.debug".to_string()));
    }
}
