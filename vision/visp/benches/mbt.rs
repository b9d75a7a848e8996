//! ms/frame of model-based tracking on Debian's `mbt/cube` (218 frames, 640×480) through the
//! bridge (`MbtTracker`) against the same ViSP calls in a plain C++ loop (`benches/mbt_loop.cpp`,
//! compiled here with the flags of `pkg-config visp`), in the same run, and their ratio.
//!
//! Criterion times each side; then, because the machine may be shared, the ratio is also taken
//! from passes run alternately (bridge, C++, bridge, …), medians and minima per side. Both sides must
//! report the same mean projection error (same frames, same ViSP calls).
//!
//! `cargo bench -p vigil-visp --bench mbt`

use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Isometry3;
use vigil_vision::GrayView;
use vigil_visp::{Features, MbtTracker, read_pose_file};

const FRAMES: usize = 218;
/// Alternating passes per side under `cargo bench`; one under `cargo test --benches`, which
/// runs each criterion benchmark once as a smoke test.
fn alternate_passes() -> usize {
    if std::env::args().any(|a| a == "--bench") {
        15
    } else {
        1
    }
}

fn mbt() -> PathBuf {
    PathBuf::from("/usr/share/visp-images-data/ViSP-images/mbt")
}

/// Reads a binary (P5, maxval 255) PGM without comments, as the cube frames are.
fn read_pgm(path: &Path) -> (u32, u32, Vec<u8>) {
    let bytes = std::fs::read(path).unwrap();
    let mut fields = bytes.splitn(5, |b| b.is_ascii_whitespace());
    let magic = fields.next().unwrap();
    assert_eq!(magic, b"P5", "{}", path.display());
    let mut number = || -> u32 {
        std::str::from_utf8(fields.next().unwrap())
            .unwrap()
            .parse()
            .unwrap()
    };
    let (width, height, maxval) = (number(), number(), number());
    assert_eq!(maxval, 255);
    let pixels = fields.next().unwrap().to_vec();
    assert_eq!(pixels.len(), (width * height) as usize);
    (width, height, pixels)
}

fn compile_cpp_loop() -> PathBuf {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("mbt_loop");
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/mbt_loop.cpp");
    let flags = Command::new("pkg-config")
        .args(["--cflags", "--libs", "visp"])
        .output()
        .expect("pkg-config");
    let flags = String::from_utf8(flags.stdout).unwrap();
    let status = Command::new("c++")
        .args(["-O2", "-o"])
        .arg(&out)
        .arg(&source)
        .args(flags.split_whitespace())
        .status()
        .expect("c++");
    assert!(status.success(), "compiling {}", source.display());
    out
}

/// Total time of `passes` passes of the C++ loop, as measured inside the program, and the mean
/// projection error (degrees) over all frames it tracked.
fn run_cpp_loop(program: &Path, klt: bool, passes: u64) -> (Duration, f64) {
    let data = mbt();
    let output = Command::new(program)
        .arg(data.join("cube.xml"))
        .arg(data.join("cube.cao"))
        .arg(data.join("cube.0.pos"))
        .arg(data.join("cube/image%04d.pgm"))
        .arg(FRAMES.to_string())
        .arg(if klt { "1" } else { "0" })
        .arg(passes.to_string())
        .output()
        .unwrap();
    assert!(output.status.success(), "{output:?}");
    let text = String::from_utf8(output.stdout).unwrap();
    let line = text.lines().find(|l| l.starts_with("elapsed_ns ")).unwrap();
    let words: Vec<&str> = line.split_whitespace().collect();
    let ns: u64 = words[1].parse().unwrap();
    (Duration::from_nanos(ns), words[7].parse().unwrap())
}

/// One bridge pass over `frames` from `init`: its time and mean projection error (degrees).
fn bridge_pass(
    frames: &[(u32, u32, Vec<u8>)],
    init: &Isometry3<f64>,
    features: Features,
) -> (Duration, f64) {
    let mut tracker =
        MbtTracker::new(&mbt().join("cube.xml"), &mbt().join("cube.cao"), features).unwrap();
    let start = Instant::now();
    tracker.init_from_pose(view(&frames[0]), init).unwrap();
    let mut error_sum = 0.0;
    for frame in frames {
        error_sum += std::hint::black_box(tracker.track(view(frame)).unwrap()).projection_error;
    }
    (start.elapsed(), error_sum / frames.len() as f64)
}

/// Median and minimum.
fn median_min(mut v: Vec<f64>) -> (f64, f64) {
    v.sort_by(f64::total_cmp);
    (v[v.len() / 2], v[0])
}

fn view(frame: &(u32, u32, Vec<u8>)) -> GrayView<'_> {
    GrayView::new(&frame.2, frame.0, frame.1, frame.0).unwrap()
}

fn bench(c: &mut Criterion) {
    let program = compile_cpp_loop();
    let frames: Vec<(u32, u32, Vec<u8>)> = (0..FRAMES)
        .map(|k| read_pgm(&mbt().join(format!("cube/image{k:04}.pgm"))))
        .collect();
    let init = read_pose_file(&mbt().join("cube.0.pos")).unwrap();

    for (label, features) in [
        ("edges", Features::Edges),
        ("edges+klt", Features::EdgesAndKlt),
    ] {
        // (total time, passes) per side, over every sample criterion takes.
        let bridge_total = RefCell::new((Duration::ZERO, 0u64));
        let cpp_total = RefCell::new((Duration::ZERO, 0u64));
        let mut group = c.benchmark_group(format!("mbt_cube_{FRAMES}_frames_{label}"));
        group
            .sample_size(10)
            .measurement_time(Duration::from_secs(8));
        group.bench_function("bridge", |b| {
            b.iter_custom(|passes| {
                let elapsed: Duration = (0..passes)
                    .map(|_| bridge_pass(&frames, &init, features).0)
                    .sum();
                let mut total = bridge_total.borrow_mut();
                *total = (total.0 + elapsed, total.1 + passes);
                elapsed
            })
        });
        group.bench_function("cpp_loop", |b| {
            b.iter_custom(|passes| {
                let (elapsed, _) =
                    run_cpp_loop(&program, features == Features::EdgesAndKlt, passes);
                let mut total = cpp_total.borrow_mut();
                *total = (total.0 + elapsed, total.1 + passes);
                elapsed
            })
        });
        group.finish();
        let per_frame =
            |(t, n): (Duration, u64)| t.as_secs_f64() * 1e3 / (n as f64 * FRAMES as f64);
        let (bridge, cpp) = (
            per_frame(*bridge_total.borrow()),
            per_frame(*cpp_total.borrow()),
        );
        println!(
            "{label}, criterion means: bridge {bridge:.3} ms/frame, C++ loop {cpp:.3} ms/frame, \
             ratio {:.3}",
            bridge / cpp
        );
        let (mut bridge_ms, mut cpp_ms) = (Vec::new(), Vec::new());
        let passes = alternate_passes();
        for _ in 0..passes {
            let (t, bridge_error) = bridge_pass(&frames, &init, features);
            bridge_ms.push(t.as_secs_f64() * 1e3 / FRAMES as f64);
            let (t, cpp_error) = run_cpp_loop(&program, features == Features::EdgesAndKlt, 1);
            cpp_ms.push(t.as_secs_f64() * 1e3 / FRAMES as f64);
            // the C++ program prints 6 significant digits
            assert!(
                (bridge_error - cpp_error).abs() < 1e-4 * cpp_error,
                "{label}: mean projection error {bridge_error} through the bridge, {cpp_error} in C++"
            );
        }
        let ((bridge, bridge_min), (cpp, cpp_min)) = (median_min(bridge_ms), median_min(cpp_ms));
        println!(
            "{label}, alternating, {passes} passes each: bridge median {bridge:.3} \
             (min {bridge_min:.3}) ms/frame, C++ loop median {cpp:.3} (min {cpp_min:.3}) ms/frame, \
             ratio of medians {:.3}, of minima {:.3}",
            bridge / cpp,
            bridge_min / cpp_min
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
