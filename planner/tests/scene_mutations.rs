//! Scene files mutated as a careless user would mutate them never crash the reader or the
//! planner, and never take the process past 60 s of wall time or 4 GB of address space.
//!
//! Each shipped scene (`datasets/scenes/*.toml`) yields [`MUTANTS_PER_SCENE`] mutants, made
//! from a fixed seed by one to three edits each: a number replaced by an extreme value (0, -0,
//! ±1e308, 1e-300, 1e-9, NaN, ±inf, negative values, integers beyond 64 bits, a string, a boolean,
//! an array) or by a scaled copy of itself (×1000, ÷1000, negated, …); a key line deleted or
//! duplicated; any line deleted or duplicated; an array shortened or lengthened; a bit of a
//! byte flipped; the file truncated. Every mutant is read by [`Scene::from_toml_str`], inside
//! `catch_unwind`: it must either be refused with `file:line:column: …` messages or load. Every
//! mutant that loads and has a query is then planned, also inside `catch_unwind`:
//! [`Planner::new`] and [`Planner::plan`] (time limit [`PLAN_TIME_LIMIT`]) must return, with a
//! plan or an error. Before the mutants, the widest scene the ranges allow (20 km across) is
//! planned twice: at 0.2 m steps it gets a path, at 5 cm steps a refusal for too many
//! footprints. The whole loop takes about 10 s in the test profile, so every mutant is planned.
//!
//! The limits are those of the process, so the loop runs in a child: the test re-executes its
//! own binary, running only [`mutation_loop`] (which does nothing unless [`CHILD`] is set), under
//! `prlimit --as` (util-linux) with a wall-time limit, and checks its exit status and the counts
//! it reports. An abort (a failed allocation, a panic across the C++ boundary), a kill or a
//! timeout names the last scene the child started, and the test prints a mutant's text.

use std::io::Read;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vigil_planner::footprints::MAX_FOOTPRINTS;
use vigil_planner::plan::{PlanOptions, Planner, Status};
use vigil_planner::scene::Scene;

/// Mutants made from each shipped scene.
const MUTANTS_PER_SCENE: usize = 1000;
/// Seed of the mutations.
const SEED: u64 = 21;
/// Time limit of each mutant's query.
const PLAN_TIME_LIMIT: Duration = Duration::from_millis(500);
/// Environment variable that makes [`mutation_loop`] run (set in the child only).
const CHILD: &str = "VIGIL_SCENE_MUTATION_CHILD";
/// Address-space limit of the child, bytes.
const ADDRESS_SPACE: u64 = 4 << 30;
/// Wall-time limit of the child.
const WALL_TIME: Duration = Duration::from_secs(60);

fn scenes() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../datasets/scenes");
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
}

/// Replacements for a number: extremes, wrong types, and values just outside typical ranges.
const EXTREMES: &[&str] = &[
    "0",
    "-0",
    "0.0",
    "-0.0",
    "1e308",
    "-1e308",
    "1e-300",
    "-1e-300",
    "1e-9",
    "1e-5",
    "nan",
    "-nan",
    "inf",
    "-inf",
    "-1",
    "-1.5",
    "1e9",
    "99999999999999999999",
    "9223372036854775807",
    "-9223372036854775808",
    "4294967296",
    "10000.5",
    "-10000.5",
    "0.049",
    "360.5",
    "\"1.0\"",
    "true",
    "[]",
    "[1.0, 2.0]",
];

/// Byte ranges of the numbers of `text` (outside strings and comments).
fn numbers(text: &str) -> Vec<std::ops::Range<usize>> {
    let b = text.as_bytes();
    let token = |c: u8| c.is_ascii_alphanumeric() || matches!(c, b'_' | b'.' | b'+' | b'-');
    let mut out = Vec::new();
    let (mut i, mut in_string, mut in_comment) = (0, false, false);
    while i < b.len() {
        let c = b[i];
        if in_comment {
            in_comment = c != b'\n';
        } else if in_string {
            in_string = c != b'"' && c != b'\n';
        } else if c == b'#' {
            in_comment = true;
        } else if c == b'"' {
            in_string = true;
        } else if token(c) {
            let start = i;
            while i < b.len() && token(b[i]) {
                i += 1;
            }
            let word = text[start..i].replace('_', "");
            let bare = word.trim_start_matches(['+', '-']);
            if word.parse::<f64>().is_ok() || bare == "nan" || bare == "inf" {
                out.push(start..i);
            }
            continue;
        }
        i += 1;
    }
    out
}

/// Byte ranges of the innermost inline arrays of `text` (after an `=`, brackets excluded).
fn arrays(text: &str) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut line_start = 0;
    for line in text.split_inclusive('\n') {
        if let Some(eq) = line.find('=') {
            let mut open = None;
            for (j, c) in line.char_indices().skip(eq) {
                match c {
                    '[' => open = Some(j + 1),
                    ']' => {
                        if let Some(o) = open.take() {
                            out.push(line_start + o..line_start + j);
                        }
                    }
                    '#' => break,
                    _ => {}
                }
            }
        }
        line_start += line.len();
    }
    out
}

fn pick<T: Clone>(rng: &mut ChaCha8Rng, items: &[T]) -> Option<T> {
    (!items.is_empty()).then(|| items[rng.random_range(0..items.len())].clone())
}

/// The largest char boundary of `text` at or below `at`.
fn floor_boundary(text: &str, mut at: usize) -> usize {
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    at
}

/// One careless edit of `text`, and its description.
fn mutate(rng: &mut ChaCha8Rng, text: &str) -> (String, String) {
    let lines: Vec<&str> = text.split_inclusive('\n').collect();
    let splice = |r: std::ops::Range<usize>, with: &str| {
        format!("{}{with}{}", &text[..r.start], &text[r.end..])
    };
    loop {
        match rng.random_range(0..10) {
            0..=3 => {
                let Some(r) = pick(rng, &numbers(text)) else {
                    continue;
                };
                let old = &text[r.clone()];
                let new = if rng.random_bool(0.5) {
                    EXTREMES[rng.random_range(0..EXTREMES.len())].to_string()
                } else {
                    let v: f64 = old.replace('_', "").parse().unwrap_or(1.0);
                    let scaled = match rng.random_range(0..6) {
                        0 => v * 1000.0,
                        1 => v / 1000.0,
                        2 => -v,
                        3 => v * 1.5,
                        4 => v + 1.0,
                        _ => v * 100.0,
                    };
                    format!("{scaled:?}")
                };
                let what = format!("number `{old}` at byte {} -> `{new}`", r.start);
                return (splice(r, &new), what);
            }
            4 => {
                let keys: Vec<usize> = (0..lines.len())
                    .filter(|&i| {
                        let l = lines[i].trim_start();
                        !l.starts_with('#') && !l.starts_with('[') && l.contains('=')
                    })
                    .collect();
                let Some(i) = pick(rng, &keys) else { continue };
                let mut out = lines.clone();
                let what = if rng.random_bool(0.5) {
                    out.remove(i);
                    format!("key line {} deleted", i + 1)
                } else {
                    out.insert(i, lines[i]);
                    format!("key line {} duplicated", i + 1)
                };
                return (out.concat(), what);
            }
            5 => {
                let Some(i) = pick(rng, &(0..lines.len()).collect::<Vec<_>>()) else {
                    continue;
                };
                let mut out = lines.clone();
                let what = if rng.random_bool(0.5) {
                    out.remove(i);
                    format!("line {} deleted", i + 1)
                } else {
                    out.insert(i, lines[i]);
                    format!("line {} duplicated", i + 1)
                };
                return (out.concat(), what);
            }
            6 => {
                let Some(r) = pick(rng, &arrays(text)) else {
                    continue;
                };
                let inner = &text[r.clone()];
                let (new, what) = if rng.random_bool(0.5) {
                    match inner.rfind(',') {
                        Some(cut) => (inner[..cut].to_string(), "shortened"),
                        None => (String::new(), "emptied"),
                    }
                } else {
                    (format!("{inner}, 0.5"), "lengthened")
                };
                let what = format!("array at byte {} {what}", r.start);
                return (splice(r, &new), what);
            }
            7 => {
                if text.is_empty() {
                    continue;
                }
                let mut bytes = text.as_bytes().to_vec();
                let at = rng.random_range(0..bytes.len());
                let bit = rng.random_range(0..8);
                bytes[at] ^= 1 << bit;
                let what = format!("bit {bit} of byte {at} flipped");
                return (String::from_utf8_lossy(&bytes).into_owned(), what);
            }
            8 => {
                let Some(r) = pick(rng, &numbers(text)) else {
                    continue;
                };
                let what = format!("number at byte {} -> a string", r.start);
                return (splice(r, "\"twenty\""), what);
            }
            _ => {
                let at = floor_boundary(text, rng.random_range(0..=text.len()));
                return (text[..at].to_string(), format!("truncated at byte {at}"));
            }
        }
    }
}

/// Every mutant: (scene file, description, text), in a fixed order.
fn mutants() -> Vec<(PathBuf, String, String)> {
    let mut out = Vec::new();
    for (k, path) in scenes().into_iter().enumerate() {
        let original = std::fs::read_to_string(&path).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(SEED ^ ((k as u64) << 32));
        for _ in 0..MUTANTS_PER_SCENE {
            let mut text = original.clone();
            let mut what = Vec::new();
            let edits = if rng.random_bool(0.6) {
                1
            } else {
                rng.random_range(2..=3)
            };
            for _ in 0..edits {
                let (t, w) = mutate(&mut rng, &text);
                text = t;
                what.push(w);
            }
            out.push((path.clone(), what.join("; "), text));
        }
    }
    out
}

/// The widest scene the ranges allow, 20 km across, with two landmarks and no range limit, so
/// that both free spaces (and the box of their switching region) span the bounds; a walk of
/// 8 km at `step_length`.
fn widest_scene(step_length: f64) -> String {
    format!(
        r#"
        [bounds]
        min = [-10000.0, -10000.0]
        max = [10000.0, 10000.0]
        [robot]
        radius = 0.3
        fov_deg = 30.0
        step_length = {step_length}
        step_width = 0.19
        [[landmark]]
        name = "west"
        position = [-1.0, 0.0, 1.2]
        kind = "apriltag"
        family = "tag36h11"
        id = 0
        size = 0.2
        [[landmark]]
        name = "east"
        position = [1.0, 0.0, 1.2]
        kind = "apriltag"
        family = "tag36h11"
        id = 1
        size = 0.2
        [[obstacle]]
        polygon = [[-3000.0, 500.0], [3000.0, 500.0], [3000.0, 600.0], [-3000.0, 600.0]]
        [query]
        start = [-4000.0, 0.0, 0.0]
        goal = [4000.0, 0.0, 180.0]
        "#
    )
}

/// The message of the last panic, recorded by the hook [`mutation_loop`] installs.
static PANIC: Mutex<String> = Mutex::new(String::new());

/// What became of one mutant.
#[derive(Debug, PartialEq)]
enum Outcome {
    /// Refused by the reader with well-formed messages.
    Rejected,
    /// Loaded without a query.
    LoadedWithoutQuery,
    /// Loaded and planned: a plan with a path, a plan without one, or the planner's error.
    Planned(Served),
}

#[derive(Debug, PartialEq)]
enum Served {
    Path,
    NoPath,
    Refused,
}

/// Reads and plans one mutant; `Err` describes a panic or a malformed error.
fn run_one(path: &Path, text: &str) -> Result<Outcome, String> {
    let loaded = catch_unwind(|| Scene::from_toml_str(text, path))
        .map_err(|_| format!("Scene::from_toml_str panicked: {}", PANIC.lock().unwrap()))?;
    let scene = match loaded {
        Err(e) => {
            let lines = e.lines();
            let prefix = format!("{}:", path.display());
            let well_formed = !lines.is_empty()
                && lines.iter().all(|l| {
                    let rest = l.strip_prefix(&prefix).unwrap_or("");
                    let mut parts = rest.splitn(3, ':');
                    let numeric = |p: Option<&str>| p.is_some_and(|p| p.parse::<usize>().is_ok());
                    numeric(parts.next()) && numeric(parts.next()) && l.len() < 1000
                });
            return if well_formed {
                Ok(Outcome::Rejected)
            } else {
                Err(format!("malformed error: {lines:?}"))
            };
        }
        Ok(scene) => scene,
    };
    if scene.query.is_none() {
        return Ok(Outcome::LoadedWithoutQuery);
    }
    let served = catch_unwind(AssertUnwindSafe(|| {
        let Ok(planner) = Planner::new(&scene) else {
            return Served::Refused;
        };
        let (start, goal) = planner.scene_query().expect("the scene has a query");
        let options = PlanOptions {
            time_limit: PLAN_TIME_LIMIT,
            ..PlanOptions::from_scene(&scene)
        };
        match planner.plan(start, goal, &options) {
            Ok(plan) if plan.status == Status::Ok => Served::Path,
            Ok(_) => Served::NoPath,
            Err(_) => Served::Refused,
        }
    }))
    .map_err(|_| format!("the planner panicked: {}", PANIC.lock().unwrap()))?;
    Ok(Outcome::Planned(served))
}

/// The child's loop: every mutant, a progress line before each, a summary line at the end.
#[test]
fn mutation_loop() {
    if std::env::var_os(CHILD).is_none() {
        return;
    }
    std::panic::set_hook(Box::new(|info| {
        *PANIC.lock().unwrap() = info.to_string();
    }));
    // The widest scene plans (40 000 steps of 0.2 m), and is refused with a reason at 5 cm
    // steps (160 000 footprints are too many).
    for (step, path) in [(0.2, true), (0.05, false)] {
        println!("started the widest scene, step length {step}");
        let scene = Scene::from_toml_str(&widest_scene(step), "widest.toml").unwrap();
        let planner = Planner::new(&scene).unwrap();
        let (start, goal) = planner.scene_query().unwrap();
        let plan = planner
            .plan(start, goal, &PlanOptions::from_scene(&scene))
            .unwrap();
        if path {
            assert_eq!(plan.status, Status::Ok);
            assert!((40_000..=MAX_FOOTPRINTS).contains(&plan.footprints.len()));
        } else {
            let Status::NoPath { reason } = &plan.status else {
                panic!("{:?}", plan.status)
            };
            assert!(reason.contains("more than 100000 footprints"), "{reason}");
        }
    }
    let all = mutants();
    let (mut rejected, mut loaded) = (0, 0);
    let (mut with_path, mut no_path, mut refused) = (0, 0, 0);
    let mut failures = Vec::new();
    let mut slowest = (Duration::ZERO, 0);
    for (i, (path, what, text)) in all.iter().enumerate() {
        println!("started mutant {i}: {}: {what}", path.display());
        let t = Instant::now();
        match run_one(path, text) {
            Ok(Outcome::Rejected) => rejected += 1,
            Ok(Outcome::LoadedWithoutQuery) => loaded += 1,
            Ok(Outcome::Planned(Served::Path)) => with_path += 1,
            Ok(Outcome::Planned(Served::NoPath)) => no_path += 1,
            Ok(Outcome::Planned(Served::Refused)) => refused += 1,
            Err(why) => failures.push(format!("mutant {i} ({what}): {why}")),
        }
        slowest = slowest.max((t.elapsed(), i));
    }
    let _ = std::panic::take_hook();
    println!(
        "summary: mutants={} rejected={rejected} loaded_without_query={loaded} planned={} path={with_path} no_path={no_path} refused={refused} failures={} slowest={:.3}s (mutant {})",
        all.len(),
        with_path + no_path + refused,
        failures.len(),
        slowest.0.as_secs_f64(),
        slowest.1
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Reads a child's pipe to the end on a thread, so that the child never blocks on it.
fn drain(mut pipe: impl Read + Send + 'static) -> std::thread::JoinHandle<String> {
    std::thread::spawn(move || {
        let mut s = String::new();
        let _ = pipe.read_to_string(&mut s);
        s
    })
}

#[test]
fn mutated_scenes_neither_crash_nor_exceed_the_process_limits() {
    let started = Instant::now();
    let mut child = Command::new("prlimit")
        .arg(format!("--as={ADDRESS_SPACE}"))
        .arg("--")
        .arg(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "mutation_loop",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(CHILD, "1")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("prlimit (util-linux) runs the mutation loop under an address-space limit");
    let (out, err) = (
        drain(child.stdout.take().unwrap()),
        drain(child.stderr.take().unwrap()),
    );
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break Some(status);
        }
        if started.elapsed() > WALL_TIME {
            child.kill().unwrap();
            child.wait().unwrap();
            break None;
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let (out, err) = (out.join().unwrap(), err.join().unwrap());
    let summary = out.lines().find(|l| l.starts_with("summary: "));
    if status.is_none_or(|s| !s.success()) || summary.is_none() {
        let last = out.lines().rev().find(|l| l.starts_with("started "));
        let text = last
            .and_then(|l| {
                l.strip_prefix("started mutant ")?
                    .split(':')
                    .next()?
                    .parse()
                    .ok()
            })
            .map(|i| mutants().swap_remove(i).2)
            .unwrap_or_default();
        let tail: Vec<&str> = err.lines().rev().take(30).collect::<Vec<_>>();
        panic!(
            "the mutation loop {} after {:.1} s\nlast started: {}\n--- its text ---\n{text}\n--- stderr (last lines) ---\n{}\n--- summary ---\n{}",
            match status {
                None => format!("exceeded the {} s wall-time limit", WALL_TIME.as_secs()),
                Some(s) => format!("failed ({s})"),
            },
            started.elapsed().as_secs_f64(),
            last.unwrap_or("(none)"),
            tail.into_iter().rev().collect::<Vec<_>>().join("\n"),
            summary.unwrap_or("(none)"),
        );
    }
    let summary = summary.unwrap();
    println!("{summary} in {:.1} s", started.elapsed().as_secs_f64());
    let count = |key: &str| -> usize {
        summary
            .split_whitespace()
            .find_map(|w| w.strip_prefix(&format!("{key}=")))
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("no {key} in {summary:?}"))
    };
    let n = scenes().len() * MUTANTS_PER_SCENE;
    assert!(scenes().len() >= 4, "expected the paper's scenes");
    assert_eq!(count("mutants"), n);
    assert_eq!(count("failures"), 0);
    assert_eq!(
        count("rejected") + count("loaded_without_query") + count("planned"),
        n
    );
    // Both outcomes are exercised, not only the reader's refusals.
    assert!(count("rejected") > n / 4, "{summary}");
    assert!(count("planned") > n / 10, "{summary}");
    assert!(count("path") > n / 20, "{summary}");
}
