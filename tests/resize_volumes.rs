//! Resize of volume samples read under the linear model: the weighted sum of the footprint's
//! accumulated functions, one linear volume per span between its breakpoints, exact at every
//! depth (checked by truncating input and output at depths inside the spans, with truncation
//! written in the test from the model's definition). Exponential volumes are refused.

mod common;

use common::volumes::{read_pixel, truncate, v, volume_image, volume_pixel, V};
use deepcut::compress;
use deepcut::ops::{resize, resize_flat, Filter};
use deepcut::{DeepImage, FlatImage, Model, Options, Window};

/// A 9×7 image whose pixels hold sorted, non-overlapping chains of linear volumes and points
/// (points also at volume ends), from a fixed xorshift stream.
fn chains(seed: u64) -> Vec<Vec<V>> {
    let mut next = common::rng::uniform_f64(seed);
    (0..63)
        .map(|_| {
            let mut z = (next() * 4.0).floor() as f32 * 0.5;
            let n = (next() * 5.0) as usize;
            let mut px = Vec::new();
            for _ in 0..n {
                let len = [0.0f32, 0.5, 1.0, 1.5][(next() * 4.0) as usize];
                let a = [0.0, 0.25, 0.5, 0.9, 1.0][(next() * 5.0) as usize] as f32;
                let mut c = || (next() * 0.8) as f32;
                px.push(v(z, z + len, a, c() * a.max(0.1), c(), c()));
                z += len + [0.0f32, 0.5][(next() * 2.0) as usize];
            }
            px
        })
        .collect()
}

fn linear(pixels: &[Vec<V>]) -> DeepImage {
    volume_image(Window::new(0, 0, 8, 6), pixels).with_volume_model(Some(Model::Linear))
}

fn rgba(f: &FlatImage) -> Vec<[f64; 4]> {
    common::flat::values(f, ["R", "G", "B", "A"])
}

#[test]
fn a_linear_volume_boxed_with_an_empty_pixel_by_hand() {
    // [0, 2) of α 1/2, red 1/2, beside nothing: box 2 → 1 halves the accumulated functions,
    // V(z) = z/8 on [0, 2): one volume of α 1/4, red 1/4.
    let img = volume_image(
        Window::new(0, 0, 1, 0),
        &[vec![v(0.0, 2.0, 0.5, 0.5, 0.0, 0.0)], vec![]],
    )
    .with_volume_model(Some(Model::Linear));
    let o = Options::default();
    let r = resize(&img, 1, 1, Filter::Box, &o).unwrap();
    assert_eq!(r.volume_model(), Some(Model::Linear));
    assert_eq!(r.float("Z").unwrap(), [0.0]);
    assert_eq!(r.float("ZBack").unwrap(), [2.0]);
    assert_eq!(r.float("A").unwrap(), [0.25]);
    assert_eq!(r.float("R").unwrap(), [0.25]);
}

#[test]
fn a_resized_linear_image_is_the_resized_flatten_at_every_depth() {
    // Truncating at z (everything beyond discarded, seed §1) and flattening gives the
    // accumulated functions at z; resize is linear in them, so truncating the output equals
    // resizing the flattened truncation of the input, at depths inside spans as at their
    // ends. Each side holds f32 values: the input pieces and the output samples are rounded
    // (2^-24 relative each) and composited, within 2^-24·2·S·(k + reach + 3) as in
    // tests/resize_ops.rs: S the output pixel's Σ|α, r, g, b| (at least 1), k its samples,
    // reach the input samples a footprint can hold.
    let o = Options::default();
    let (mut checked, mut worst) = (0, 0.0f64);
    for seed in 1..4 {
        let px = chains(seed);
        let img = linear(&px);
        for filter in [Filter::Box, Filter::Triangle, Filter::Gaussian] {
            for (ow, oh) in [(4, 3), (9, 7), (13, 11)] {
                let r = resize(&img, ow, oh, filter, &o).unwrap();
                assert!(r.has_volumes());
                let taps = |len: usize, out: usize| {
                    let scale = (len as f64 / out as f64).max(1.0);
                    (2.0 * 1.5 * scale).ceil() + 2.0
                };
                let max_spp = img.counts().max().unwrap_or(0) as f64;
                let reach = max_spp * taps(9, ow) * taps(7, oh);
                let rw = r.window();
                for k in 0..12 {
                    let zc = k as f32 * 0.375 + 0.1;
                    let cut_in: Vec<Vec<V>> = px.iter().map(|p| truncate(p, zc, true)).collect();
                    let want_img = linear(&cut_in);
                    let want = rgba(
                        &resize_flat(&deepcut::flatten(&want_img, &o).unwrap(), ow, oh, filter)
                            .unwrap(),
                    );
                    let cut_out: Vec<Vec<V>> = (rw.y_min..=rw.y_max)
                        .flat_map(|y| (rw.x_min..=rw.x_max).map(move |x| (x, y)))
                        .map(|(x, y)| truncate(&read_pixel(&r, x, y), zc, true))
                        .collect();
                    let got_img = volume_image(rw, &cut_out).with_volume_model(Some(Model::Linear));
                    let got = rgba(&deepcut::flatten(&got_img, &o).unwrap());
                    for (p, (g, w)) in got.iter().zip(&want).enumerate() {
                        let mags: f64 = cut_out[p]
                            .iter()
                            .map(|q| {
                                f64::from(q.a.abs() + q.rgb.iter().map(|c| c.abs()).sum::<f32>())
                            })
                            .sum::<f64>()
                            .max(1.0);
                        let bound =
                            2f64.powi(-24) * 2.0 * mags * (cut_out[p].len() as f64 + reach + 3.0);
                        for c in 0..4 {
                            let diff = (g[c] - w[c]).abs();
                            worst = worst.max(diff);
                            assert!(
                                diff <= bound,
                                "seed {seed} {filter:?} {ow}x{oh} z {zc} pixel {p} channel {c}: {} vs {}",
                                g[c],
                                w[c]
                            );
                            checked += 1;
                        }
                    }
                }
            }
        }
    }
    println!(
        "[figures] linear-volume resize equals the resized flatten at {checked} depth-values, largest difference {worst:.2e}"
    );
}

#[test]
fn exponential_volumes_are_refused_and_compressed_ones_resize() {
    let o = Options::default();
    let fog = volume_pixel(&[
        v(1.0, 3.0, 0.8, 0.4, 0.2, 0.1),
        v(3.0, 3.0, 0.5, 0.5, 0.5, 0.5),
    ]);
    let e = resize(&fog, 1, 1, Filter::Box, &o).unwrap_err().to_string();
    assert!(e.contains("exponential volumes"), "{e}");
    // Compressed, the fog is linear pieces within the tolerance, recorded as linear.
    let (small, report) = compress(&fog, 1e-4, &o).unwrap();
    assert_eq!(small.volume_model(), Some(Model::Linear));
    let r = resize(&small, 1, 1, Filter::Box, &o).unwrap();
    let (a, b) = (
        rgba(&deepcut::flatten(&r, &o).unwrap()),
        rgba(&deepcut::flatten(&fog, &o).unwrap()),
    );
    for c in 0..4 {
        assert!(
            (a[0][c] - b[0][c]).abs() <= report.max_error + 1e-6,
            "{a:?} vs {b:?}"
        );
    }
}

#[test]
fn the_file_call_resizes_files_recording_the_linear_model() {
    use deepcut::exr::{read_deep, write_deep, PartSelector, WriteOptions};
    let tmp = common::tmp::Tmp::new("resize-volumes");
    let img = linear(&chains(9));
    let (lin, exp, out) = (
        tmp.file("lin.exr"),
        tmp.file("exp.exr"),
        tmp.file("out.exr"),
    );
    write_deep(&lin, &img, &WriteOptions::default()).unwrap();
    write_deep(
        &exp,
        &img.clone().with_volume_model(None),
        &WriteOptions::default(),
    )
    .unwrap();
    let run = |input: &str| {
        let fo = deepcut::files::FileOptions::default();
        let to = deepcut::files::ResizeTo::Size(4, 3);
        let quiet = &mut deepcut::files::quiet();
        deepcut::files::resize(input, to, Filter::Triangle, None, &out, &fo, quiet)
    };
    run(&lin).unwrap();
    let got = read_deep(&out, PartSelector::FirstDeep).unwrap();
    assert_eq!(got.volume_model(), Some(Model::Linear));
    let o = Options::default();
    let want = resize(&img, 4, 3, Filter::Triangle, &o).unwrap();
    // The same values bit for bit (the file keeps its channels in name order).
    assert_eq!(
        rgba(&deepcut::flatten(&got, &o).unwrap()),
        rgba(&deepcut::flatten(&want, &o).unwrap())
    );
    // Read exponential (no record), the same volumes are refused with one clear line.
    let refused = run(&exp).unwrap_err();
    assert_eq!(refused.kind(), deepcut::ErrorKind::Unsupported);
    assert!(
        refused.message().contains("exponential volumes"),
        "{refused}"
    );
}
