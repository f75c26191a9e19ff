//! A real case: anti-aliased edges where two opaque objects meet inside pixels, one in front
//! of a fog and one behind it (`common::edges`), rendered as separate deep passes at 8×8
//! subpixels with and without masks, and merged. Against the supersampled reference (the
//! render-time compositor given every fragment at once), the plain deep merge shows a seam
//! along the edge; the merge per subpixel is the reference to f32 rounding.
//!
//! The compositor's recording with masks, cut out per subpixel, equals its flat output: each
//! subpixel is the same fragments in the same order, weighted 1/64 as the compositor's box
//! filter weighs it, both summed in f64 and rounded once to f32, so the two differ by at most
//! one f32 ulp of the value (their f64 sums differ by a few f64 roundings, far below half an
//! ulp; two roundings of nearby values to f32 then land at most one ulp apart).

mod common;

use common::edges::{edge_error, plain, render, SUB};
use deepcut::{cutout, flatten, merge, merge_flat, DeepImage, FlatImage, Options};

const W: u32 = 64;

fn refs(v: &[DeepImage]) -> Vec<&DeepImage> {
    v.iter().collect()
}
const H: u32 = 48;

/// The ulp of an f32 at `v` (of its binade; the smallest normal's for 0 and denormals).
fn ulp(v: f32) -> f64 {
    let v = v.abs().max(f32::MIN_POSITIVE);
    f64::from(f32::from_bits(v.to_bits() + 1) - v)
}

#[test]
fn the_plain_merge_seams_the_edge_and_the_subpixel_merge_does_not() {
    let scene = render(W, H, false).unwrap();
    let mut all = scene.all;
    let (recorded, _) = all.finish_deep_masked().unwrap();
    let reference = all.finish().unwrap();
    let masked: Vec<DeepImage> = scene
        .passes
        .iter()
        .map(|p| p.finish_deep_masked().unwrap().0)
        .collect();
    let plain: Vec<DeepImage> = masked.iter().map(plain).collect();
    let o = Options::default();
    let plain_merge = merge_flat(&refs(&plain), &o).unwrap();
    let sub_merge = merge_flat(&refs(&masked), &o).unwrap();
    let (plain_err, plain_px) = edge_error(&plain_merge, &reference);
    let (sub_err, sub_px) = edge_error(&sub_merge, &reference);
    println!(
        "[figures] edges {W}x{H} at {SUB}x{SUB} subpixels: plain deep merge max error \
         {plain_err:.4} ({plain_px} pixels above 1/256); subpixel merge max error {sub_err:.2e} \
         ({sub_px} pixels above 1/256)"
    );
    // The seam: where the two objects meet, the rectangle's share goes behind the disc's.
    assert!(plain_err > 0.1 && plain_px > 20, "{plain_err} {plain_px}");
    // Per subpixel: the reference's own fragments, within one ulp of each value.
    for y in 0..H as i32 {
        for x in 0..W as i32 {
            for ch in ["R", "G", "B", "A"] {
                let (a, b) = (
                    sub_merge.value(x, y, ch).unwrap(),
                    reference.value(x, y, ch).unwrap(),
                );
                assert!(
                    f64::from((a - b).abs()) <= ulp(a.max(b)),
                    "({x}, {y}) {ch}: {a} vs {b}"
                );
            }
        }
    }
    // The compositor's masked recording, flattened per subpixel, is its flat output.
    let back = flatten(&recorded, &o).unwrap();
    let (mut exact, mut total) = (0usize, 0usize);
    for y in 0..H as i32 {
        for x in 0..W as i32 {
            for ch in ["R", "G", "B", "A"] {
                let (a, b) = (
                    back.value(x, y, ch).unwrap(),
                    reference.value(x, y, ch).unwrap(),
                );
                assert!(
                    f64::from((a - b).abs()) <= ulp(a.max(b)),
                    "({x}, {y}) {ch}: {a} vs {b}"
                );
                exact += usize::from(a == b);
                total += 1;
            }
        }
    }
    println!(
        "[figures] edges: the compositor's masked recording flattened per subpixel: {exact} of \
         {total} values bit-exact"
    );
    // The deep merge keeps each sample's mask: flattened, it is the flat merge.
    let deep = merge(&refs(&masked), &o).unwrap();
    assert_eq!(flatten(&deep, &o).unwrap().data(), sub_merge.data());
    let samples: usize = masked.iter().map(DeepImage::total_samples).sum();
    println!(
        "[figures] edges: {samples} masked pass samples, {} in their deep merge",
        deep.total_samples()
    );
}

#[test]
fn the_compositors_masked_recording_cuts_out_to_its_flat_output() {
    let scene = render(W, H, true).unwrap();
    let mut all = scene.all;
    let (elements, holdouts) = all.finish_deep_masked().unwrap();
    let flat: FlatImage = all.finish().unwrap();
    let o = Options::default();
    let cut = cutout(&elements, &[&holdouts], &o).unwrap();
    let (mut exact, mut total, mut worst) = (0usize, 0usize, 0.0f64);
    for y in 0..H as i32 {
        for x in 0..W as i32 {
            for ch in ["R", "G", "B", "A"] {
                let (a, b) = (cut.value(x, y, ch).unwrap(), flat.value(x, y, ch).unwrap());
                let d = f64::from((a - b).abs());
                assert!(d <= ulp(a.max(b)), "({x}, {y}) {ch}: {a} vs {b}");
                worst = worst.max(d / ulp(a.max(b)));
                exact += usize::from(a == b);
                total += 1;
            }
        }
    }
    // The same fragments without masks (coverage in alpha), at pixel resolution: within the
    // filtering error only.
    let plain_cut = cutout(&plain(&elements), &[&plain(&holdouts)], &o).unwrap();
    let (plain_err, _) = edge_error(&plain_cut, &flat);
    println!(
        "[figures] compositor {W}x{H} at {SUB}x{SUB}: masked recording cut out per subpixel: \
         {exact} of {total} values bit-exact, the rest within {worst:.0} ulp; without masks \
         max error {plain_err:.4}"
    );
    assert!(plain_err > 0.01);
}
