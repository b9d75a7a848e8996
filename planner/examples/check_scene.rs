//! Validates scene files and prints `ok` or every problem found:
//! `cargo run -p vigil-planner --example check_scene -- FILE...`.

fn main() {
    let mut failed = false;
    for path in std::env::args().skip(1) {
        match vigil_planner::scene::Scene::from_file(&path) {
            Ok(_) => println!("{path}: ok"),
            Err(e) => {
                failed = true;
                for line in e.lines() {
                    println!("{line}");
                }
            }
        }
    }
    std::process::exit(if failed { 2 } else { 0 });
}
