//! Compiles `cpp/voronoi.cpp`, the roadmaps' segment Voronoi diagram through Boost.Polygon
//! (header-only; Debian's libboost-dev). Optimised in every profile: the diagram is most of a
//! roadmap build, and the debug test runs build many.

fn main() {
    println!("cargo:rerun-if-changed=cpp/voronoi.cpp");
    let header = "boost/polygon/voronoi.hpp";
    let found = cc::Build::new()
        .cpp(true)
        .get_compiler()
        .args()
        .iter()
        .filter_map(|a| a.to_str()?.strip_prefix("-I").map(std::path::PathBuf::from))
        .chain(["/usr/include".into(), "/usr/local/include".into()])
        .any(|dir| dir.join(header).is_file());
    if !found {
        panic!(
            "vigil-planner needs Boost.Polygon's headers ({header} not found under /usr/include \
             or /usr/local/include; Debian: apt-get install libboost-dev, or `make setup`)"
        );
    }
    cc::Build::new()
        .cpp(true)
        .std("c++17")
        .opt_level(2)
        .warnings(true)
        .file("cpp/voronoi.cpp")
        .compile("vigil_voronoi");
}
