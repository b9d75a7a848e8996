//! Footprint lists for simple walks (straight, curved, backward, turning in place), placed from
//! a sequence of strides of a reference frame between the feet.

use super::footstep::{Foot, Footstep};

/// Footprints for a walk starting from the frame `start` = (x, y, θ) (world, metres, radians;
/// the midpoint between the feet, x forward): footprints 0 (`first`, the first foot to move)
/// and 1 stand at ±`width`/2 beside it; then each stride (advance m, turn rad) moves the frame by
/// `advance` along its mid-stride heading and turns it by `turn`, and the next foot (alternating)
/// is placed beside the new frame. A final stride (0, 0) brings the feet side by side.
pub fn walk_footsteps(
    start: [f64; 3],
    width: f64,
    first: Foot,
    strides: &[[f64; 2]],
) -> Vec<Footstep> {
    let place = |frame: [f64; 3], foot: Foot| {
        let (s, c) = frame[2].sin_cos();
        let lateral = 0.5 * width * foot.side();
        Footstep::new(
            foot,
            frame[0] - s * lateral,
            frame[1] + c * lateral,
            frame[2],
        )
    };
    let mut steps = vec![place(start, first), place(start, first.other())];
    let mut frame = start;
    let mut foot = first;
    for &[advance, turn] in strides {
        let heading = frame[2] + 0.5 * turn;
        frame = [
            frame[0] + advance * heading.cos(),
            frame[1] + advance * heading.sin(),
            frame[2] + turn,
        ];
        steps.push(place(frame, foot));
        foot = foot.other();
    }
    steps
}
