//! Generates a demonstration walk (forward steps, a 90° in-place turn at a cusp, a curved walk,
//! backward steps) and writes `{"params": …, "pattern": …}` as JSON, for
//! `tools/python/vigil/plot_pattern.py`.
//!
//! `cargo run --release -p vigil-wholebody --example pattern_demo -- OUT.json`

use std::f64::consts::FRAC_PI_2;

use vigil_wholebody::pattern::{Foot, PatternGenerator, PatternParams, walk_footsteps};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .ok_or("usage: pattern_demo OUT.json")?;
    let mut strides = vec![[0.2, 0.0]; 5];
    strides.push([0.0, 0.0]);
    strides.extend(std::iter::repeat_n([0.0, FRAC_PI_2 / 4.0], 4));
    strides.push([0.0, 0.0]);
    strides.extend(std::iter::repeat_n([0.2, -0.1], 5));
    strides.push([0.0, 0.0]);
    strides.extend(std::iter::repeat_n([-0.12, 0.0], 3));
    strides.push([0.0, 0.0]);
    let steps = walk_footsteps([0.0, 0.0, 0.0], 0.19, Foot::Left, &strides);

    let params = PatternParams::default();
    let pattern = PatternGenerator::new(params)?.generate(&steps)?;
    let sole = params.sole;
    let worst_margin = (0..pattern.len())
        .map(|k| pattern.support_margin(k, &sole))
        .fold(f64::INFINITY, f64::min);
    println!(
        "{} footprints, {} samples ({:.2} s): max |ZMP − ZMP_ref| = {:.2} mm, worst support margin {:.1} mm",
        steps.len(),
        pattern.len(),
        pattern.len() as f64 * pattern.sample_period,
        pattern.max_tracking_error() * 1e3,
        worst_margin * 1e3
    );
    let document = serde_json::json!({ "params": params, "pattern": pattern });
    std::fs::write(&out, serde_json::to_string(&document)?)?;
    println!("wrote {out}");
    Ok(())
}
