//! Compiles the C++17 shim (`src/shim.cpp`) against Debian's ViSP 3.5, found by pkg-config.
//!
//! The pkg-config crate keeps only `-I`, `-L` and `-l` flags: ViSP's `.pc` file also asks for
//! `-fopenmp -std=c++17`, which are added here by hand.

fn main() {
    let visp = pkg_config::Config::new()
        .atleast_version("3.5")
        .probe("visp")
        .unwrap_or_else(|e| panic!("vigil-visp needs Debian's libvisp-dev (pkg-config visp): {e}"));

    let mut build = cxx_build::bridge("src/ffi.rs");
    build
        .file("src/shim.cpp")
        .std("c++17")
        .flag("-fopenmp")
        .flag_if_supported("-Wno-deprecated-copy")
        .flag_if_supported("-Wno-unused-parameter")
        .includes(&visp.include_paths);
    build.compile("vigil_visp_shim");
    println!("cargo:rustc-link-lib=gomp");

    for path in ["build.rs", "src/ffi.rs", "src/shim.cpp", "include/shim.h"] {
        println!("cargo:rerun-if-changed={path}");
    }
}
