//! Resize with filters of negative lobes (Catmull-Rom, Mitchell-Netravali, Lanczos3): the deep
//! result's flatten is the flattened input resized with the weights clamped at 0 and
//! renormalised, and the reported error is the largest difference from the true filter on the
//! flattened input; both are recomputed here by plain loops (the filters from their expanded
//! textbook forms, a front-to-back flatten), and the error is 0 for the exact filters.
//!
//! Tolerance of "the reported error equals the recomputed one": the library rounds each
//! flattened value to f32 (values in [0, 1] here: colour <= alpha <= 1, so 2⁻²⁴ each), and the
//! true-filter resize of the rounded flatten moves by at most L·2⁻²⁴ (L the largest sum of
//! |weight| of an output pixel) and is rounded again (≤ L·2⁻²⁴ more, |value| <= L); the f64
//! sums here and there differ in order only (≈1e-15). A max of differences moves by at most
//! the largest move: 2⁻²⁴·(1 + 2L) + 1e-12. The clamped resize's flatten against the flatten
//! of the deep result: the deep side stores its samples in f32 (the bound of
//! `tests/resize_ops.rs`, 2⁻²⁴·2·(m + n + 3) for values <= 1), plus the rounding of the flatten.

mod common;

use common::data::data_dir;
use deepcut::exr::{read_deep_part, PartSelector};
use deepcut::files::{self, FileOptions, ResizeTo};
use deepcut::ops::{resize, resize_in_frame, resize_with_report, Filter, FrameResize};
use deepcut::{Channel, DeepImage, Options, Window};

/// The filters with their expanded textbook forms and radii.
fn kernel(filter: Filter, t: f64) -> f64 {
    let x = t.abs();
    match filter {
        // Keys' cubic, a = -1/2.
        Filter::CatmullRom if x < 1.0 => 1.5 * x.powi(3) - 2.5 * x * x + 1.0,
        Filter::CatmullRom if x < 2.0 => -0.5 * x.powi(3) + 2.5 * x * x - 4.0 * x + 2.0,
        // Mitchell-Netravali at B = C = 1/3.
        Filter::Mitchell if x < 1.0 => 7.0 / 6.0 * x.powi(3) - 2.0 * x * x + 8.0 / 9.0,
        Filter::Mitchell if x < 2.0 => {
            -7.0 / 18.0 * x.powi(3) + 2.0 * x * x - 10.0 / 3.0 * x + 16.0 / 9.0
        }
        Filter::Lanczos3 if x == 0.0 => 1.0,
        Filter::Lanczos3 if x < 3.0 => {
            let p = std::f64::consts::PI;
            3.0 * (p * x).sin() * (p * x / 3.0).sin() / (p * p * x * x)
        }
        Filter::Box => f64::from(u8::from((-0.5..0.5).contains(&t))),
        Filter::Triangle => (1.0 - x).max(0.0),
        Filter::Gaussian if x <= 1.5 => (-2.0 * t * t).exp(),
        _ => 0.0,
    }
}

/// Per output pixel along an axis: every input pixel's weight (centres at `(o + 1/2)·ratio`,
/// the filter widened by the ratio when shrinking), clamped at 0 when `clamp`, normalised.
fn weights(len: usize, out: usize, filter: Filter, clamp: bool) -> Vec<Vec<f64>> {
    let ratio = len as f64 / out as f64;
    let scale = ratio.max(1.0);
    (0..out)
        .map(|o| {
            let u = (o as f64 + 0.5) * ratio;
            let mut w: Vec<f64> = (0..len)
                .map(|i| kernel(filter, (i as f64 + 0.5 - u) / scale))
                .map(|w| if clamp { w.max(0.0) } else { w })
                .collect();
            let sum: f64 = w.iter().sum();
            assert!(sum > 0.0, "no window here falls between centres");
            w.iter_mut().for_each(|x| *x /= sum);
            w
        })
        .collect()
}

/// The flatten of every pixel, front to back (depths distinct within a pixel): A, R, G, B.
fn flatten(img: &DeepImage) -> Vec<[f64; 4]> {
    let f = |n: &str| img.float(n).unwrap();
    let (z, a) = (f("Z"), f("A"));
    let c = [f("R"), f("G"), f("B")];
    img.offsets()
        .windows(2)
        .map(|r| {
            let mut order: Vec<usize> = (r[0]..r[1]).collect();
            order.sort_by(|&i, &j| z[i].total_cmp(&z[j]));
            let (mut t, mut out) = (1.0f64, [0.0f64; 4]);
            for s in order {
                for k in 0..3 {
                    out[k + 1] += t * f64::from(c[k][s]);
                }
                t *= 1.0 - f64::from(a[s]);
            }
            out[0] = 1.0 - t;
            out
        })
        .collect()
}

/// `flat` (`w` x `h` pixels) resized to `ow` x `oh` with separable weights, and the largest
/// sum of |weight| of an output pixel.
fn resize_values(
    flat: &[[f64; 4]],
    (w, h): (usize, usize),
    (ow, oh): (usize, usize),
    filter: Filter,
    clamp: bool,
) -> (Vec<[f64; 4]>, f64) {
    // Each output pixel's taps: the input pixels of non-zero weight.
    let taps = |len: usize, out: usize| -> Vec<Vec<(usize, f64)>> {
        weights(len, out, filter, clamp)
            .into_iter()
            .map(|r| r.into_iter().enumerate().filter(|t| t.1 != 0.0).collect())
            .collect()
    };
    let (wx, wy) = (taps(w, ow), taps(h, oh));
    let mut out = vec![[0.0; 4]; ow * oh];
    let mut l1 = 0f64;
    for (oy, ry) in wy.iter().enumerate() {
        for (ox, rx) in wx.iter().enumerate() {
            let o = &mut out[oy * ow + ox];
            for &(iy, b) in ry {
                for &(ix, a) in rx {
                    for k in 0..4 {
                        o[k] += a * b * flat[iy * w + ix][k];
                    }
                }
            }
            let sx: f64 = rx.iter().map(|v| v.1.abs()).sum();
            let sy: f64 = ry.iter().map(|v| v.1.abs()).sum();
            l1 = l1.max(sx * sy);
        }
    }
    (out, l1)
}

fn max_difference(a: &[[f64; 4]], b: &[[f64; 4]]) -> f64 {
    a.iter()
        .zip(b)
        .flat_map(|(x, y)| (0..4).map(move |k| (x[k] - y[k]).abs()))
        .fold(0.0, f64::max)
}

/// 9 x 7 pixels of 1 to 4 point samples at distinct depths, colour <= alpha, with edges
/// (opaque next to empty-ish pixels) for the negative lobes to ring on.
fn edgy_image() -> DeepImage {
    let window = Window::new(3, -2, 11, 4);
    let mut seed = 99u64;
    let mut next = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 40) as f32 / (1u64 << 24) as f32
    };
    let (mut counts, mut z, mut a, mut rgb) = (vec![], vec![], vec![], [vec![], vec![], vec![]]);
    for p in 0..window.width() * window.height() {
        let n = 1 + (p * 7 % 4) as u32;
        counts.push(n);
        let bright = (p % 9 < 4) == (p / 9 % 3 == 0);
        for s in 0..n {
            z.push(s as f32 + next());
            let alpha = if bright {
                0.9 + 0.1 * next()
            } else {
                0.05 * next()
            };
            a.push(alpha);
            for c in &mut rgb {
                c.push(alpha * next());
            }
        }
    }
    let [r, g, b] = rgb;
    DeepImage::new(
        window,
        &counts,
        vec![
            Channel::float("Z", z),
            Channel::float("A", a),
            Channel::float("R", r),
            Channel::float("G", g),
            Channel::float("B", b),
        ],
    )
    .unwrap()
}

#[test]
fn clamped_filters_report_their_error_against_the_true_filter() {
    let img = edgy_image();
    let o = Options::default();
    let size = (img.window().width(), img.window().height());
    let flat = flatten(&img);
    for filter in [Filter::CatmullRom, Filter::Mitchell, Filter::Lanczos3] {
        assert!(filter.has_negative_lobes());
        for out in [(4, 3), (13, 11), (9, 7), (5, 9)] {
            let r = resize_with_report(&img, out.0, out.1, filter, &o).unwrap();
            assert_eq!(r.image, resize(&img, out.0, out.1, filter, &o).unwrap());
            let got = flatten(&r.image);
            // The deep result flattens to the clamped filter's resize of the flatten.
            let (clamped, _) = resize_values(&flat, size, out, filter, true);
            let most = r.image.counts().max().unwrap() as f64;
            let reach = img.counts().max().unwrap() as f64 * (size.0 * size.1) as f64;
            let bound = 2f64.powi(-24) * 2.0 * (most + reach + 3.0) + 2f64.powi(-24);
            let d = max_difference(&got, &clamped);
            assert!(d <= bound, "{filter:?} {out:?}: clamped {d:e} > {bound:e}");
            // The reported error is the distance to the true filter.
            let (true_resize, l1) = resize_values(&flat, size, out, filter, false);
            let want = max_difference(&got, &true_resize);
            let tol = 2f64.powi(-24) * (1.0 + 2.0 * l1) + 1e-12;
            assert!(
                (r.clamp_error - want).abs() <= tol,
                "{filter:?} {out:?}: reported {:e}, recomputed {want:e}",
                r.clamp_error
            );
            if out == size {
                // At the same size the taps sit at whole offsets, where none of the three is
                // negative (Catmull-Rom and Lanczos are 0 there, Mitchell 1/18 at 1, 0 at 2):
                // nothing is clamped and the resize is exact.
                assert_eq!(r.clamp_error, 0.0, "{filter:?} {out:?}");
            } else {
                assert!(
                    want > 1e-4,
                    "{filter:?} {out:?}: the lobes matter here ({want:e})"
                );
            }
        }
    }
    for filter in [Filter::Box, Filter::Triangle, Filter::Gaussian] {
        assert!(!filter.has_negative_lobes());
        let r = resize_with_report(&img, 4, 3, filter, &o).unwrap();
        assert_eq!(r.clamp_error, 0.0);
        assert_eq!(r.image, resize(&img, 4, 3, filter, &o).unwrap());
        // Exact: within the roundings only.
        let (exact, _) = resize_values(&flat, size, (4, 3), filter, false);
        assert!(max_difference(&flatten(&r.image), &exact) < 1e-5);
    }
    assert_eq!(Filter::from_name("lanczos3"), Some(Filter::Lanczos3));
    assert_eq!(Filter::from_name("catmull-rom"), Some(Filter::CatmullRom));
    assert_eq!(Filter::from_name("mitchell"), Some(Filter::Mitchell));
    assert_eq!(Filter::from_name("lanczos"), None);
}

/// Balls.exr's path and image, when the shared data is there.
/// The display window of the first deep part of `path`.
fn display_window(path: &std::path::Path) -> Window {
    read_deep_part(path, PartSelector::FirstDeep)
        .unwrap()
        .header()
        .display_window
}

fn balls() -> Option<(std::path::PathBuf, DeepImage)> {
    let path = data_dir()?.join("openexr-images/v2/LowResLeftView/Balls.exr");
    let img = read_deep_part(&path, PartSelector::FirstDeep)
        .unwrap()
        .to_image()
        .unwrap();
    Some((path, img))
}

#[test]
fn lanczos3_on_balls_reports_its_error_and_the_file_call_too() {
    let Some((path, img)) = balls() else { return };
    let o = Options::default();
    let (w, h) = (img.window().width(), img.window().height());
    let out = (w / 2, h / 2);
    let r = resize_with_report(&img, out.0, out.1, Filter::Lanczos3, &o).unwrap();
    // Recomputed from the library's flattens (Balls has coincident samples, which the
    // flatten's policy combines), with the true weights resized here.
    let values = |f: &deepcut::FlatImage| common::flat::values(f, ["A", "R", "G", "B"]);
    let input = values(&deepcut::flatten(&img, &o).unwrap());
    let got = values(&deepcut::flatten(&r.image, &o).unwrap());
    let (true_resize, l1) = resize_values(&input, (w, h), out, Filter::Lanczos3, false);
    let want = max_difference(&got, &true_resize);
    // Only the library's final rounding of its true-filter resize differs (values up to M).
    let m = input.iter().flatten().fold(1.0f64, |a, &v| a.max(v.abs()));
    let tol = 2f64.powi(-24) * m * l1 + 1e-12;
    assert!(
        (r.clamp_error - want).abs() <= tol,
        "reported {:e}, recomputed {want:e}",
        r.clamp_error
    );
    println!(
        "[figures] Balls.exr lanczos3 to {} x {}: negative lobes clamped, max flattened error {:.3e}",
        out.0, out.1, r.clamp_error
    );
    let tmp = common::tmp::Tmp::new("resize-lanczos");
    let file = tmp.file("half.exr");
    // The file call resizes in the display window's frame (as oiiotool): to a frame of half
    // size, the data window scaled with it.
    let frame = display_window(&path);
    let to = ResizeTo::Size(frame.width() / 2, frame.height() / 2);
    let plan =
        FrameResize::new(frame, img.window(), frame.width() / 2, frame.height() / 2).unwrap();
    let r = resize_in_frame(&img, &plan, Filter::Lanczos3, &o).unwrap();
    let out = (plan.data.width(), plan.data.height());
    let fo = FileOptions::default();
    let done = files::resize(
        &path,
        to,
        Filter::Lanczos3,
        None,
        &file,
        &fo,
        &mut files::quiet(),
    )
    .unwrap();
    assert_eq!(done.clamp_error, r.clamp_error);
    assert_eq!(done.output, (out.0, out.1, r.image.total_samples()));
}

#[test]
fn a_tolerance_compresses_what_a_wide_filter_multiplies() {
    // Lanczos3 at half size turns Balls' 163k samples into millions; a tolerance T compresses
    // the result as `compress` does: every accumulated function within T (colour: T·max(1,
    // |C|)), so the flatten moves by at most that, plus f32 rounding of the values (2^-22).
    let Some((path, img)) = balls() else { return };
    let o = Options::default();
    let frame = display_window(&path);
    let size = (frame.width() / 2, frame.height() / 2);
    let plan = FrameResize::new(frame, img.window(), size.0, size.1).unwrap();
    let full = resize_in_frame(&img, &plan, Filter::Lanczos3, &o)
        .unwrap()
        .image;
    let tmp = common::tmp::Tmp::new("resize-tolerance");
    let file = tmp.file("small.exr");
    let tolerance = 1e-3;
    let to = ResizeTo::Size(size.0, size.1);
    let fo = FileOptions::default();
    let quiet = &mut files::quiet();
    let done = files::resize(
        &path,
        to,
        Filter::Lanczos3,
        Some(tolerance),
        &file,
        &fo,
        quiet,
    )
    .unwrap();
    assert_eq!(done.compressed.map(|c| c.0), Some(full.total_samples()));
    let small = read_deep_part(&file, PartSelector::FirstDeep).unwrap();
    assert_eq!(small.volume_model(), Some(deepcut::Model::Linear));
    let small = small.to_image().unwrap();
    assert!(
        small.total_samples() < full.total_samples(),
        "{} vs {}",
        small.total_samples(),
        full.total_samples()
    );
    // Each flattened under the model it records.
    let a = deepcut::flatten(&full, &o).unwrap();
    let b = deepcut::flatten(&small, &o).unwrap();
    let mut worst = 0.0f64;
    for c in ["R", "G", "B", "A"] {
        let (ia, ib) = (a.channel_index(c).unwrap(), b.channel_index(c).unwrap());
        let (na, nb) = (a.channel_names().len(), b.channel_names().len());
        for (pa, pb) in a.data().chunks_exact(na).zip(b.data().chunks_exact(nb)) {
            let (x, y) = (f64::from(pa[ia]), f64::from(pb[ib]));
            let allowed = tolerance * x.abs().max(1.0) + 2f64.powi(-22) * x.abs().max(1.0);
            assert!((x - y).abs() <= allowed, "{c}: {x} vs {y}");
            worst = worst.max((x - y).abs());
        }
    }
    println!(
        "[figures] Balls.exr lanczos3 half size: {} samples, compressed to {} within {tolerance}: largest flattened change {worst:.3e}",
        full.total_samples(),
        small.total_samples()
    );
}
