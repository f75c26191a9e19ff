//! The identities of compositing per subpixel, on random masked scenes with points and
//! exponential volumes, hard-surface (linear) and matte samples:
//! - a mask-split image (each subpixel's samples as an ordinary image, flattened by the
//!   ordinary flatten, the 64 flattens averaged in f64) flattens as the subpixel flatten does,
//!   and with the split pixels composited in f64 the subpixel flatten is their mean's rounding;
//! - the ADD identity: the cutouts of a scene's masked images by each other add up to their
//!   merge, per subpixel and so per pixel;
//! - the ADD identity per subpixel: the deep cutouts of a scene's masked images by each
//!   other, split by subpixel, add up to the ordinary merge of the images split so;
//! - deep merges and cutouts flatten to the flat ones;
//! - flattening, merging and cutting out into a caller's buffer gives the flat results;
//! - results do not depend on the thread count.
//!
//! Tolerances. Every flat value is an f64 composite rounded once to f32: within half an ulp,
//! 2⁻²⁴ relative (`u`). The mask-split average of 64 f32 values is within the mean of their
//! half-ulps of the exact mean, the subpixel flatten within half an ulp of it, and the two
//! paths' f64 sums differ by a few f64 roundings of the values (`64·ε₆₄·max`, far below):
//! `u·(|r| + max|vₛ|) + 64·ε₆₄·max`. The ADD identity over k cutouts: the k + 1 roundings,
//! `u·(Σ|cₖ| + |F|)`, doubled for the f64 sums' own roundings. A deep result stores f32
//! samples (each α and colour within `u` relative); flattening N stored points of alpha at
//! most 0.9 (so `α/(1-α) <= 9`) moves by at most `u·Σ|cᵢ|·(1 + 9N)`, plus the two flats'
//! roundings; the ADD identity per subpixel adds those of each cutout's stored samples to the
//! ADD identity's.

mod common;

use common::masks::{some_mask, subpixel_image, with_masks};
use common::rng::uniform;
use deepcut::subpixel::{Flags, COUNT};
use deepcut::{
    cutout, cutout_deep, flatten, merge, merge_flat, ops, Channel, DeepImage, DepthMode, FlatImage,
    Options, Subpixel, Window,
};
use half::f16;

const U: f64 = 5.960_464_477_539_063e-8; // 2^-24

const W: i32 = 9;
const H: i32 = 7;

/// A random image over the test window: up to 6 samples a pixel, a third of them volumes,
/// alphas in [0, 0.9], colours in [0, 1), with masks from `some_mask` and, when `flags`,
/// some hard surfaces and mattes.
fn scene(seed: u64, flags: bool) -> DeepImage {
    let mut r = uniform(seed);
    let window = Window::new(0, 0, W - 1, H - 1);
    let mut counts = Vec::new();
    let mut cols: Vec<Vec<f32>> = vec![Vec::new(); 6];
    for _ in 0..W * H {
        let n = (r() * 7.0) as u32;
        counts.push(n);
        for _ in 0..n {
            let z = (r() * 20.0).floor() / 2.0;
            let zb = if r() < 0.33 { z + 0.5 + r() * 4.0 } else { z };
            let a = r() * 0.9;
            let vals = [z, zb, a, a * r(), a * r(), a * r()];
            for (c, v) in cols.iter_mut().zip(vals) {
                c.push(v);
            }
        }
    }
    let names = ["Z", "ZBack", "A", "R", "G", "B"];
    let channels: Vec<Channel> = names
        .iter()
        .zip(cols)
        .map(|(n, c)| Channel::float(*n, c))
        .collect();
    let plain = DeepImage::new(window, &counts, channels).unwrap();
    let f = move |i: usize| -> u32 {
        if !flags {
            return 0;
        }
        match (i as u64 * 2_654_435_761 + seed) % 5 {
            0 => Flags::LINEAR_INTERP,
            1 => Flags::MATTE_OBJECT,
            _ => 0,
        }
    };
    with_masks(&plain, |i| some_mask(i, seed), f)
}

#[test]
fn a_mask_split_image_flattens_as_the_subpixel_flatten() {
    for seed in [1u64, 2, 3] {
        let img = scene(seed, false);
        let o = Options::default();
        let sub = flatten(&img, &o).unwrap();
        let flats: Vec<FlatImage> = (0..COUNT)
            .map(|s| flatten(&subpixel_image(&img, s), &o).unwrap())
            .collect();
        let n = sub.channel_names().len();
        let z = sub.channel_index("Z").unwrap();
        let (mut worst, mut differ, mut values) = (0.0f64, 0usize, 0usize);
        for (i, &r) in sub.data().iter().enumerate() {
            let vs: Vec<f64> = flats.iter().map(|f| f64::from(f.data()[i])).collect();
            if i % n == z {
                // The nearest of the subpixels' front depths, exactly.
                let front = vs.iter().copied().fold(f64::INFINITY, f64::min);
                assert_eq!(f64::from(r), front, "value {i}");
                continue;
            }
            let mean = vs.iter().sum::<f64>() / COUNT as f64;
            let max = vs.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let bound = U * (f64::from(r).abs() + max) + 64.0 * f64::EPSILON * max;
            worst = worst.max((f64::from(r) - mean).abs() / bound.max(f64::MIN_POSITIVE));
            differ += usize::from(r != mean as f32);
            values += 1;
            assert!(
                (f64::from(r) - mean).abs() <= bound,
                "seed {seed} value {i}: {r} vs {mean}"
            );
        }
        println!(
            "[figures] mask split, seed {seed}: {differ} of {values} values differ from the \
             split flattens' mean rounded to f32, the worst by {worst:.3} of its bound"
        );
        // The triangle filter: the mask-split flattens weighted by the filter's normalised
        // weights at the subpixel centres.
        let tri = Options {
            subpixel: Subpixel::On(ops::Filter::Triangle),
            ..o
        };
        let sub = flatten(&img, &tri).unwrap();
        let w: Vec<f64> = (0..COUNT)
            .map(|s| {
                let (dx, dy) = deepcut::subpixel::centre(s);
                (1.0 - dx.abs()) * (1.0 - dy.abs())
            })
            .collect();
        let total: f64 = w.iter().sum();
        for (i, &r) in sub.data().iter().enumerate() {
            if i % n == z {
                continue;
            }
            let vs: Vec<f64> = flats.iter().map(|f| f64::from(f.data()[i])).collect();
            let mean = vs.iter().zip(&w).map(|(v, w)| v * w).sum::<f64>() / total;
            let max = vs.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let bound = U * (f64::from(r).abs() + max) + 64.0 * f64::EPSILON * max;
            assert!((f64::from(r) - mean).abs() <= bound, "triangle, value {i}");
        }
    }
}

#[test]
fn the_subpixel_flatten_is_the_rounding_of_the_split_flattens_mean_in_f64() {
    // Each split image's pixel composited in f64 (before any rounding), the 64 averaged in
    // f64 and rounded once to f32: the subpixel flatten's value, but for the f64 roundings of
    // the two sums (64·ε₆₄·max apart at most), which change the f32 only where the mean lies
    // that close to a rounding boundary.
    let o = Options::default();
    let (mut differ, mut values) = (0usize, 0usize);
    for seed in [1u64, 2, 3] {
        let img = scene(seed, false);
        let sub = flatten(&img, &o).unwrap();
        let split: Vec<DeepImage> = (0..COUNT).map(|s| subpixel_image(&img, s)).collect();
        for (x, y) in (0..H).flat_map(|y| (0..W).map(move |x| (x, y))) {
            let px: Vec<ops::PixelValues> = split
                .iter()
                .map(|s| {
                    ops::composite_pixel_f64(&[(s, deepcut::Part::Element)], x, y, &o).unwrap()
                })
                .collect();
            for ch in ["R", "G", "B", "A"] {
                let vs: Vec<f64> = px.iter().map(|p| p.get(ch).unwrap()).collect();
                let mean = vs.iter().sum::<f64>() / COUNT as f64;
                let max = vs.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let r = sub.value(x, y, ch).unwrap();
                if r != mean as f32 {
                    differ += 1;
                    // Then the mean lies within the f64 error of a midpoint between f32s.
                    let err = 64.0 * f64::EPSILON * max;
                    assert!(
                        (mean - err) as f32 != (mean + err) as f32,
                        "seed {seed} ({x}, {y}) {ch}: {r} is not a rounding of {mean}"
                    );
                }
                values += 1;
            }
        }
    }
    println!(
        "[figures] mask split in f64: {differ} of {values} values differ from the rounding of \
         the split pixels' mean"
    );
}

/// The largest excess over its bound of |Σ parts − whole| over colour and alpha.
fn add_excess(parts: &[FlatImage], whole: &FlatImage) -> f64 {
    let n = whole.channel_names().len();
    let z = whole.channel_index("Z").unwrap();
    let mut worst = f64::NEG_INFINITY;
    for (i, &f) in whole.data().iter().enumerate() {
        if i % n == z {
            continue;
        }
        let vs: Vec<f64> = parts.iter().map(|p| f64::from(p.data()[i])).collect();
        let sum: f64 = vs.iter().sum();
        let mag: f64 = vs.iter().map(|v| v.abs()).sum();
        let bound = 2.0 * U * (mag + f64::from(f).abs()) + 1e-30;
        worst = worst.max((sum - f64::from(f)).abs() - bound);
    }
    worst
}

#[test]
fn the_cutouts_of_masked_images_add_up_to_their_merge() {
    for seed in [11u64, 12, 13, 14] {
        let imgs = [
            scene(seed, true),
            scene(seed + 100, true),
            scene(seed + 200, false),
        ];
        let refs: Vec<&DeepImage> = imgs.iter().collect();
        let o = Options::default();
        let whole = merge_flat(&refs, &o).unwrap();
        let cuts: Vec<FlatImage> = (0..3)
            .map(|k| {
                let others: Vec<&DeepImage> = (0..3).filter(|&j| j != k).map(|j| refs[j]).collect();
                cutout(refs[k], &others, &o).unwrap()
            })
            .collect();
        let excess = add_excess(&cuts, &whole);
        assert!(
            excess <= 0.0,
            "seed {seed}: the sum exceeds its bound by {excess:e}"
        );
        // The flatten of the merge is the flat merge, whatever the inputs' split into images.
        let deep = merge(&refs, &o).unwrap();
        let excess = add_excess(&[flatten(&deep, &o).unwrap()], &whole);
        assert!(
            excess <= 0.0,
            "seed {seed}: deep merge off by {excess:e} over its bound"
        );
        // With subpixels off the same images composite as without masks: the ADD identity
        // holds too, on other values.
        let off = Options {
            subpixel: Subpixel::Off,
            ..o
        };
        assert_ne!(merge_flat(&refs, &off).unwrap(), whole);
    }
}

/// The bound of the module docs on re-flattening a deep result's stored samples at (x, y).
fn stored_bound(deep: &DeepImage, x: i32, y: i32, channel: &str) -> f64 {
    let r = deep.samples_at(x, y);
    let c = deep.float(channel).unwrap();
    let sum: f64 = r.clone().map(|i| f64::from(c[i]).abs()).sum();
    U * sum * (1.0 + 9.0 * r.len() as f64)
}

#[test]
fn deep_merges_and_cutouts_flatten_to_the_flat_ones() {
    let o = Options::default();
    for seed in [21u64, 22] {
        let (a, b) = (scene(seed, true), scene(seed + 1, true));
        for (deep, flat) in [
            (
                merge(&[&a, &b], &o).unwrap(),
                merge_flat(&[&a, &b], &o).unwrap(),
            ),
            (
                cutout_deep(&a, &[&b], &o).unwrap(),
                cutout(&a, &[&b], &o).unwrap(),
            ),
            (
                cutout_deep(&b, &[&a], &o).unwrap(),
                cutout(&b, &[&a], &o).unwrap(),
            ),
        ] {
            let back = flatten(&deep, &o).unwrap();
            for y in 0..H {
                for x in 0..W {
                    for ch in ["R", "G", "B", "A"] {
                        let (g, w) = (back.value(x, y, ch).unwrap(), flat.value(x, y, ch).unwrap());
                        let (g, w) = (f64::from(g), f64::from(w));
                        let bound = stored_bound(&deep, x, y, ch) + U * (g.abs() + w.abs()) + 1e-30;
                        assert!(
                            (g - w).abs() <= bound,
                            "seed {seed} ({x}, {y}) {ch}: {g} vs {w}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn the_deep_cutouts_add_up_to_the_merge_subpixel_by_subpixel() {
    let o = Options::default();
    for seed in [41u64, 42] {
        // No flags: a split image is then an ordinary image, composited by the ordinary
        // engine, independently of the per-subpixel code.
        let imgs = [
            scene(seed, false),
            scene(seed + 100, false),
            scene(seed + 200, false),
        ];
        let refs: Vec<&DeepImage> = imgs.iter().collect();
        let cuts: Vec<DeepImage> = (0..3)
            .map(|k| {
                let others: Vec<&DeepImage> = (0..3).filter(|&j| j != k).map(|j| refs[j]).collect();
                cutout_deep(refs[k], &others, &o).unwrap()
            })
            .collect();
        let mut worst = 0.0f64;
        for s in 0..COUNT {
            let split: Vec<DeepImage> = imgs.iter().map(|i| subpixel_image(i, s)).collect();
            let whole = merge_flat(&split.iter().collect::<Vec<_>>(), &o).unwrap();
            let pieces: Vec<DeepImage> = cuts.iter().map(|c| subpixel_image(c, s)).collect();
            let flats: Vec<FlatImage> = pieces.iter().map(|p| flatten(p, &o).unwrap()).collect();
            for y in 0..H {
                for x in 0..W {
                    for ch in ["R", "G", "B", "A"] {
                        let vs: Vec<f64> = flats
                            .iter()
                            .map(|f| f64::from(f.value(x, y, ch).unwrap_or(0.0)))
                            .collect();
                        let sum: f64 = vs.iter().sum();
                        let want = f64::from(whole.value(x, y, ch).unwrap());
                        let mag: f64 = vs.iter().map(|v| v.abs()).sum();
                        let stored: f64 = pieces
                            .iter()
                            .filter(|p| p.window().contains(x, y))
                            .map(|p| stored_bound(p, x, y, ch))
                            .sum();
                        let bound = stored + 2.0 * U * (mag + want.abs()) + 1e-30;
                        worst = worst.max((sum - want).abs() / bound);
                        assert!(
                            (sum - want).abs() <= bound,
                            "seed {seed} subpixel {s} ({x}, {y}) {ch}: {sum} vs {want}"
                        );
                    }
                }
            }
        }
        println!(
            "[figures] ADD per subpixel, seed {seed}: worst difference {worst:.3} of its bound"
        );
    }
}

#[test]
fn into_a_buffer_gives_the_flat_results() {
    let (a, b) = (scene(51, true), scene(52, true));
    let o = Options {
        depth: DepthMode::Weighted,
        ..Options::default()
    };
    let names = ["R", "G", "B", "A", "Z"];
    // A window larger than the images' on every side, so that empty pixels are written too.
    let window = Window::new(-2, -1, W + 1, H + 2);
    let n = window.pixel_count().unwrap() * names.len();
    let wanted = |f: &FlatImage| -> Vec<f32> {
        let mut v = Vec::with_capacity(n);
        for y in window.y_min..=window.y_max {
            for x in window.x_min..=window.x_max {
                for ch in names {
                    let empty = if ch == "Z" { f32::INFINITY } else { 0.0 };
                    let c = f.channel_index(ch).unwrap();
                    v.push(f.get(x, y, c).unwrap_or(empty));
                }
            }
        }
        v
    };
    type IntoFn<'a> = dyn Fn(&mut ops::FlatTarget) -> deepcut::Result<()> + 'a;
    let cases: [(&str, FlatImage, Box<IntoFn>); 3] = [
        (
            "flatten",
            flatten(&a, &o).unwrap(),
            Box::new(|t| ops::flatten_into(&a, &o, t)),
        ),
        (
            "merge",
            merge_flat(&[&a, &b], &o).unwrap(),
            Box::new(|t| ops::merge_flat_into(&[&a, &b], &o, t)),
        ),
        (
            "cutout",
            cutout(&b, &[&a], &o).unwrap(),
            Box::new(|t| ops::cutout_into(&b, &[&a], &o, t)),
        ),
    ];
    for (what, flat, into) in cases {
        let want = wanted(&flat);
        let mut f32s = vec![-1.0f32; n];
        into(&mut ops::FlatTarget::interleaved(window, &mut f32s, &names)).unwrap();
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&f32s), bits(&want), "{what}, f32");
        let mut f16s = vec![f16::from_f32(-1.0); n];
        into(&mut ops::FlatTarget::interleaved(window, &mut f16s, &names)).unwrap();
        let halves: Vec<f16> = want.iter().map(|v| f16::from_f32(*v)).collect();
        assert_eq!(f16s, halves, "{what}, f16");
    }
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let (a, b) = (scene(31, true), scene(32, true));
    let one = Options {
        threads: 1,
        depth: DepthMode::Weighted,
        ..Options::default()
    };
    let many = Options { threads: 4, ..one };
    assert_eq!(
        merge_flat(&[&a, &b], &one).unwrap(),
        merge_flat(&[&a, &b], &many).unwrap()
    );
    assert_eq!(
        merge(&[&a, &b], &one).unwrap(),
        merge(&[&a, &b], &many).unwrap()
    );
    assert_eq!(
        cutout_deep(&a, &[&b], &one).unwrap(),
        cutout_deep(&a, &[&b], &many).unwrap()
    );
}
