//! The CAD model's segments as ViSP parses them (`model_lines`), on Debian's `mbt/cube.cao`.

mod common;

use common::*;
use vigil_visp::{Error, Features, MbtTracker, model_lines};

/// The cube of `cube.cao`: side 0.084 m, corners at x ∈ {−0.084, 0}, y, z ∈ {0, 0.084}. Its
/// edges join the corners that differ in exactly one coordinate (an oracle that does not read
/// the file's faces).
fn cube_edges() -> Vec<[[i64; 3]; 2]> {
    let corners: Vec<[i64; 3]> = (0..8)
        .map(|k| [-84 * (k & 1), 84 * ((k >> 1) & 1), 84 * ((k >> 2) & 1)])
        .collect();
    let mut edges = Vec::new();
    for (i, a) in corners.iter().enumerate() {
        for b in &corners[i + 1..] {
            if (0..3).filter(|&d| a[d] != b[d]).count() == 1 {
                edges.push(sorted([*a, *b]));
            }
        }
    }
    edges.sort();
    edges
}

fn sorted(mut pair: [[i64; 3]; 2]) -> [[i64; 3]; 2] {
    pair.sort();
    pair
}

/// Segments in millimetres, each with its ends in order, the list sorted.
fn in_mm(lines: &[[[f64; 3]; 2]]) -> Vec<[[i64; 3]; 2]> {
    let mut out: Vec<[[i64; 3]; 2]> = lines
        .iter()
        .map(|l| {
            for p in l {
                for v in p {
                    let mm = v * 1000.0;
                    assert!((mm - mm.round()).abs() < 1e-9, "{l:?}");
                }
            }
            sorted(l.map(|p| p.map(|v| (v * 1000.0).round() as i64)))
        })
        .collect();
    out.sort();
    out
}

#[test]
fn the_cube_model_has_the_twelve_edges_of_the_cube_each_once() {
    let lines = model_lines(&mbt().join("cube.cao")).unwrap();
    assert_eq!(lines.len(), 12, "{lines:?}");
    assert_eq!(in_mm(&lines), cube_edges());
}

#[test]
fn a_trackers_model_lines_are_those_of_its_model_file() {
    let tracker = MbtTracker::new(
        &mbt().join("cube.xml"),
        &mbt().join("cube.cao"),
        Features::Edges,
    )
    .unwrap();
    assert_eq!(
        in_mm(&tracker.model_lines().unwrap()),
        in_mm(&model_lines(&mbt().join("cube.cao")).unwrap())
    );
}

#[test]
fn a_missing_or_malformed_model_is_an_error_naming_the_file() {
    let err = model_lines(&mbt().join("no-such.cao")).unwrap_err();
    assert!(matches!(err, Error::Io { .. }), "{err}");
    let dir = std::env::temp_dir().join(format!("vigil-visp-model-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.cao");
    std::fs::write(&bad, "V1\n8\n0 0 0\n").unwrap();
    let err = model_lines(&bad).unwrap_err();
    assert!(
        matches!(err, Error::Model { .. }) && err.to_string().contains("bad.cao"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
