//! Links Debian's libapriltag 3.3 and compiles the C half of the FFI layout check.
//!
//! libapriltag is found with pkg-config. Debian moves the `image_u8_*` helpers into a second
//! library, `libapriltag-utils`, that the `.pc` file does not mention, so it is linked by name.
//! `src/apriltag/layout.c` reports `sizeof`/`offsetof` of every C struct field the Rust side
//! declares, as compiled against the installed headers; `apriltag::ffi` compares them.

fn main() {
    // Without the `apriltag` feature (vigil-vision's pure-Rust part: cameras, families, poses,
    // track state) nothing is linked.
    if std::env::var_os("CARGO_FEATURE_APRILTAG").is_none() {
        return;
    }
    let apriltag = pkg_config::Config::new()
        .atleast_version("3.3")
        .probe("apriltag")
        .unwrap_or_else(|err| {
            panic!(
                "vigil-vision needs libapriltag >= 3.3 through pkg-config \
                 (Debian: apt-get install libapriltag-dev, or `make setup`): {err}"
            )
        });
    for dir in &apriltag.link_paths {
        println!("cargo:rustc-link-search=native={}", dir.display());
    }
    println!("cargo:rustc-link-lib=dylib=apriltag-utils");

    let mut layout = cc::Build::new();
    for dir in &apriltag.include_paths {
        layout.include(dir);
    }
    layout
        .file("src/apriltag/layout.c")
        .warnings(true)
        .extra_warnings(true)
        .compile("vigil_apriltag_layout");
    println!("cargo:rerun-if-changed=src/apriltag/layout.c");
}
