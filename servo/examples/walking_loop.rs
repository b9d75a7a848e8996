//! The walking closed loop of `tests/walking_loop.rs`, written out for plotting:
//!
//! ```text
//! cargo run --release -p vigil-servo --example walking_loop -- OUT_DIR
//! .venv/bin/python servo/examples/plot_walking_loop.py OUT_DIR docs/img
//! ```
//!
//! writes `OUT_DIR/walking.csv` (tag A guiding throughout: standing 5 s, six steps, a 1 s
//! occlusion) and `OUT_DIR/switch.csv` (the guiding tag switches to B at 8.51 s with the
//! continuity term), one row per 5 ms control tick.

#[path = "../tests/walking_common/mod.rs"]
mod walking_common;

use std::io::Write;
use vigil_servo::predict::PoseSource;
use walking_common::{Options, Record, run};

fn write(path: &std::path::Path, records: &[Record]) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(
        f,
        "t,guiding,frame,detected,predicted,error,true_error,margin_px,walking,qdot_change,gaze_qdot_change,foot_error"
    )?;
    for r in records {
        writeln!(
            f,
            "{},{},{},{},{},{:e},{:e},{},{},{:e},{:e},{:e}",
            r.t,
            r.guiding,
            r.frame as u8,
            r.detected as u8,
            (r.source == PoseSource::Predicted) as u8,
            r.error,
            r.true_error,
            r.margin,
            r.walking as u8,
            r.qdot_change,
            r.gaze_qdot_change,
            r.foot_error
        )?;
    }
    f.flush()
}

fn main() -> std::io::Result<()> {
    let out = std::path::PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "target/servo-loop".into()),
    );
    std::fs::create_dir_all(&out)?;
    let walking = run(Options {
        switch: None,
        continuity: false,
    });
    write(&out.join("walking.csv"), &walking)?;
    let switch = run(Options {
        switch: Some(8.51),
        continuity: true,
    });
    write(&out.join("switch.csv"), &switch)?;
    println!(
        "{} and {} ticks written to {}",
        walking.len(),
        switch.len(),
        out.display()
    );
    Ok(())
}
