//! libapriltag's tag images, read back by the detector: ids, corner order and the pixel
//! convention, on images whose true edges are known exactly.

use vigil_vision::GrayImage;
use vigil_vision::apriltag::{Detection, Detector, DetectorOptions, Family, tag_image};

/// A rendering of `tag` with `cell` output pixels per tag cell on a white canvas, the tag's
/// top-left corner at `2·cell + shift/8` output pixels from the image's left and top edges.
/// Each output pixel is the mean of 8×8 samples, so edges off the pixel grid are anti-aliased.
/// Returns the image and the detected square's true near (left/top) and far (right/bottom)
/// edges in vigil's pixel-centre coordinates (pixel i spans [i − 0.5, i + 0.5], so an edge
/// `e` output pixels from the image's border is at `e − 0.5`).
fn render(family: Family, id: u32, cell: u32, shift: u32) -> (GrayImage, f64, f64) {
    const SUPER: u32 = 8;
    let tag = tag_image(family, id).unwrap();
    let fine_cell = cell * SUPER;
    let pad = 2 * fine_cell + shift;
    let side = (tag.width() * fine_cell + 2 * pad).div_ceil(SUPER);
    let tag_side = tag.width() * fine_cell;
    let mut sums = vec![0u32; (side * side) as usize];
    for y in 0..side * SUPER {
        for x in 0..side * SUPER {
            let inside = (pad..pad + tag_side).contains(&x) && (pad..pad + tag_side).contains(&y);
            let value = if inside {
                tag.get((x - pad) / fine_cell, (y - pad) / fine_cell)
                    .unwrap()
            } else {
                255
            };
            sums[((y / SUPER) * side + x / SUPER) as usize] += u32::from(value);
        }
    }
    let samples = f64::from(SUPER * SUPER);
    let data = sums
        .iter()
        .map(|&s| (f64::from(s) / samples).round() as u8)
        .collect();
    let grid = family.grid();
    let near = f64::from(pad + grid.border_start() * fine_cell) / f64::from(SUPER) - 0.5;
    let far = near + f64::from(grid.width_at_border * cell);
    (GrayImage::new(side, side, data).unwrap(), near, far)
}

fn render_and_detect(
    family: Family,
    id: u32,
    cell: u32,
    shift: u32,
    options: DetectorOptions,
) -> (Vec<Detection>, f64, f64) {
    let (image, near, far) = render(family, id, cell, shift);
    let found = Detector::new(family, options).unwrap().detect(image.view());
    (found, near, far)
}

/// Signed x and y offsets of the corners from an upright square's corners, in libapriltag's
/// order: bottom-left, bottom-right, top-right, top-left.
fn corner_offsets(detection: &Detection, near: f64, far: f64) -> Vec<f64> {
    let expected = [[near, far], [far, far], [far, near], [near, near]];
    detection
        .corners
        .iter()
        .zip(expected)
        .flat_map(|(got, want)| [got[0] - want[0], got[1] - want[1]])
        .collect()
}

fn max_abs(values: &[f64]) -> f64 {
    values.iter().fold(0.0, |m, v| v.abs().max(m))
}

#[test]
fn every_family_reads_back_its_first_and_last_id() {
    for family in Family::ALL {
        for id in [0, 1, family.code_count() - 1] {
            let (found, _, _) = render_and_detect(family, id, 10, 0, DetectorOptions::default());
            let ids: Vec<u32> = found.iter().map(|d| d.id).collect();
            assert_eq!(ids, [id], "{family} id {id}");
            assert_eq!(found[0].hamming, 0, "{family} id {id}");
        }
    }
}

#[test]
fn corners_follow_the_documented_order_and_grid_without_edge_refinement() {
    let options = DetectorOptions {
        refine_edges: false,
        ..DetectorOptions::default()
    };
    for family in Family::ALL {
        let (found, near, far) = render_and_detect(family, 3, 10, 0, options);
        let offset = max_abs(&corner_offsets(&found[0], near, far));
        assert!(
            offset < 0.02,
            "{family}: corners {:?}, square [{near}, {far}]",
            found[0].corners
        );
    }
}

/// The pixel convention (documented on `Detection`): pixel (0, 0)'s centre is at (0, 0), so
/// pixel i spans [i − 0.5, i + 0.5]. Unrefined corners of pixel-aligned edges sit on the pixel
/// boundaries (half-integers); refined corners of anti-aliased edges at eighth-pixel shifts stay
/// within 0.3 px, with a mean bias near −0.1 px (without libapriltag's conversion the bias would
/// be +0.4 px).
#[test]
fn apriltag_pixel_convention() {
    let unrefined = DetectorOptions {
        refine_edges: false,
        ..DetectorOptions::default()
    };
    for cell in [7, 10, 13] {
        let (found, near, far) = render_and_detect(Family::Tag36h11, 5, cell, 0, unrefined);
        assert!(
            max_abs(&corner_offsets(&found[0], near, far)) < 0.02,
            "{:?}",
            found[0].corners
        );
    }
    let mut offsets = Vec::new();
    for cell in [9, 12] {
        for shift in 0..8 {
            let (found, near, far) =
                render_and_detect(Family::Tag36h11, 5, cell, shift, DetectorOptions::default());
            offsets.extend(corner_offsets(&found[0], near, far));
        }
    }
    let mean = offsets.iter().sum::<f64>() / offsets.len() as f64;
    println!(
        "refined corners: mean offset {mean:+.4} px, max |offset| {:.4} px",
        max_abs(&offsets)
    );
    assert!((-0.2..=0.0).contains(&mean), "mean offset {mean}");
    assert!(max_abs(&offsets) < 0.3, "max offset {}", max_abs(&offsets));
}

#[test]
fn homography_maps_the_ideal_square_to_the_corners_and_the_origin_to_the_centre() {
    let (found, _, _) = render_and_detect(Family::Tag25h9, 7, 10, 3, DetectorOptions::default());
    let d = &found[0];
    let project = |x: f64, y: f64| {
        let h = &d.homography;
        let w = h[2][0] * x + h[2][1] * y + h[2][2];
        [
            (h[0][0] * x + h[0][1] * y + h[0][2]) / w,
            (h[1][0] * x + h[1][1] * y + h[1][2]) / w,
        ]
    };
    for (corner, (x, y)) in
        d.corners
            .iter()
            .zip([(-1.0, 1.0), (1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)])
    {
        let p = project(x, y);
        assert!(
            (p[0] - corner[0]).abs() < 1e-6 && (p[1] - corner[1]).abs() < 1e-6,
            "{p:?} vs {corner:?}"
        );
    }
    let c = project(0.0, 0.0);
    assert!((c[0] - d.center[0]).abs() < 1e-6 && (c[1] - d.center[1]).abs() < 1e-6);
}

#[test]
fn tag_images_are_one_pixel_per_cell_with_a_white_outer_ring_for_classic_families() {
    for family in [
        Family::Tag16h5,
        Family::Tag25h9,
        Family::Tag36h10,
        Family::Tag36h11,
    ] {
        let image = tag_image(family, 0).unwrap();
        let n = family.grid().total_width;
        assert_eq!((image.width(), image.height()), (n, n));
        for i in 0..n {
            for (x, y) in [(i, 0), (i, n - 1), (0, i), (n - 1, i)] {
                assert_eq!(image.get(x, y), Some(255), "{family} ({x}, {y})");
            }
            for (x, y) in [(i, 1), (i, n - 2), (1, i), (n - 2, i)] {
                if (1..n - 1).contains(&x) && (1..n - 1).contains(&y) {
                    assert_eq!(image.get(x, y), Some(0), "{family} black border ({x}, {y})");
                }
            }
        }
    }
}

#[test]
fn out_of_range_ids_are_rejected() {
    let err = tag_image(Family::Tag16h5, 30).unwrap_err();
    assert_eq!(
        err.to_string(),
        "AprilTag family tag16h5: id 30 out of range (the family has ids 0..30)"
    );
}

/// vigil-geom's tag corner model is the detector's order: corner `k` of
/// `vigil_geom::tag::UNIT_CORNERS` maps through the detection's homography onto detection corner
/// `k`, and corner `k` of `vigil_geom::tag::tag_corners` (ViSP's frame) seen by a camera facing
/// the upright tag projects onto the same image corner.
#[test]
fn geoms_corner_model_is_the_detectors_order() {
    let (found, near, far) =
        render_and_detect(Family::Tag36h11, 3, 10, 0, DetectorOptions::default());
    let d = &found[0];
    let h = d.homography;
    for (k, [x, y]) in vigil_geom::tag::UNIT_CORNERS.into_iter().enumerate() {
        let w = h[2][0] * x + h[2][1] * y + h[2][2];
        let u = (h[0][0] * x + h[0][1] * y + h[0][2]) / w;
        let v = (h[1][0] * x + h[1][1] * y + h[1][2]) / w;
        assert!(
            (u - d.corners[k][0]).abs() < 1e-6 && (v - d.corners[k][1]).abs() < 1e-6,
            "corner {k}: homography gives ({u}, {v}), detection {:?}",
            d.corners[k]
        );
    }
    // A camera 1 m in front of the upright tag, optical z into it: cMo = Rx(π) (tag y up → image
    // y down, tag z towards the viewer → camera −z).
    let (mid, half) = (0.5 * (near + far), 0.5 * (far - near));
    for (k, p) in vigil_geom::tag::tag_corners(0.2).iter().enumerate() {
        let (xc, yc, zc) = (p.x, -p.y, 1.0 - p.z);
        let (u, v) = (mid + half / 0.1 * xc / zc, mid + half / 0.1 * yc / zc);
        assert!(
            (u - d.corners[k][0]).abs() < 0.5 && (v - d.corners[k][1]).abs() < 0.5,
            "corner {k}: model projects to ({u}, {v}), detection {:?}",
            d.corners[k]
        );
    }
}
