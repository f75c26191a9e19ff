//! Depth slices against independent references: a volume cut by a slice gives the pieces
//! `common::volumes::split_sample` computes from the models' own definitions; points follow
//! the half-open rule; and the slices of a partition of depth composite back to the image:
//! exactly for point images (the same samples, in the same order), and for volumes within
//! the f32 rounding of each stored piece.
//!
//! The volume bound: every piece's alpha and colours are stored in f32 (relative rounding at
//! most 2⁻²⁴ each); the flattened value is multilinear in the pieces' values, each alpha's
//! coefficient at most Σ|c| behind it and each colour's at most 1, so one rounding moves it by
//! at most 2⁻²⁴·2·Σ|c|, with Σ|c| ≤ max(1, the pixel's summed |colour|) counting alpha as a
//! colour; m pieces and the output's own rounding: (m + 1)·2⁻²⁴·2·max(1, Σ|c|).

mod common;

use common::data::data_dir;
use common::volumes::{read_pixel, split_sample, v, volume_image, volume_pixel, V};
use deepcut::exr::{read_deep_part, PartSelector};
use deepcut::ops::slice;
use deepcut::{DeepImage, FlatImage, Model, Options, Window};

fn options(model: Model) -> Options {
    Options {
        model,
        ..Options::default()
    }
}

/// Close within f32 rounding of independently computed values (2 ulps, relative).
fn close(a: f32, b: f32) -> bool {
    let tol = 4.0 * f32::EPSILON * a.abs().max(b.abs()).max(f32::MIN_POSITIVE);
    (a - b).abs() <= tol
}

fn same(a: &V, b: &V) -> bool {
    a.z == b.z
        && a.zb == b.zb
        && close(a.a, b.a)
        && a.rgb.iter().zip(&b.rgb).all(|(x, y)| close(*x, *y))
}

#[test]
fn a_volume_cut_by_a_slice_gives_the_models_pieces() {
    for (model, linear) in [(Model::Exponential, false), (Model::Linear, true)] {
        let o = options(model);
        for s in [
            v(1.0, 3.0, 0.6, 0.3, 0.2, 0.1),
            v(0.0, 10.0, 0.999, 2.0, 0.5, 0.25),
            v(-4.0, -1.0, 0.0, 0.1, 0.1, 0.1),
            v(5.0, 6.0, 1.0, 0.7, 0.7, 0.7),
        ] {
            let img = volume_pixel(&[s]);
            let zs = s.z + 0.3 * (s.zb - s.z);
            let (front, back) = split_sample(&s, zs, linear);
            let got_front = read_pixel(&slice(&img, f32::NEG_INFINITY, zs, &o).unwrap(), 0, 0);
            let got_back = read_pixel(&slice(&img, zs, f32::INFINITY, &o).unwrap(), 0, 0);
            assert!(
                same(&got_front[0], &front),
                "{model:?} {s:?}: {got_front:?} vs {front:?}"
            );
            assert!(
                same(&got_back[0], &back),
                "{model:?} {s:?}: {got_back:?} vs {back:?}"
            );
            // A slice holding the whole volume keeps it as it is.
            let whole = read_pixel(&slice(&img, s.z, s.zb, &o).unwrap(), 0, 0);
            assert_eq!(whole, vec![s]);
            // A slice outside it, or touching it at a point, holds nothing.
            assert!(read_pixel(&slice(&img, s.zb, s.zb + 1.0, &o).unwrap(), 0, 0).is_empty());
        }
    }
}

#[test]
fn points_follow_the_half_open_rule() {
    let img = volume_pixel(&[
        v(1.0, 1.0, 0.5, 0.1, 0.1, 0.1),
        v(2.0, 2.0, 0.5, 0.2, 0.2, 0.2),
    ]);
    let o = Options::default();
    let z = |lo: f32, hi: f32| -> Vec<f32> {
        read_pixel(&slice(&img, lo, hi, &o).unwrap(), 0, 0)
            .iter()
            .map(|s| s.z)
            .collect()
    };
    assert_eq!(z(1.0, 2.0), vec![1.0], "near is in, far is out");
    assert_eq!(z(2.0, 3.0), vec![2.0]);
    assert_eq!(z(0.0, 1.0), Vec::<f32>::new());
    assert!(
        slice(&img, 2.0, 2.0, &o).is_err(),
        "an empty slice is refused"
    );
    assert!(slice(&img, f32::NAN, 2.0, &o).is_err());
}

/// The largest excess of |a − b| over the volume bound of the module docs, per pixel of
/// `samples` pieces and summed colour `mag`.
fn excess(a: &FlatImage, b: &FlatImage, pieces: &[usize], mag: &[f64]) -> f64 {
    let n = a.channel_names().len();
    let mut worst = f64::NEG_INFINITY;
    for (p, (x, y)) in a
        .data()
        .chunks_exact(n)
        .zip(b.data().chunks_exact(n))
        .enumerate()
    {
        let bound = (pieces[p] as f64 + 1.0) * 2f64.powi(-24) * 2.0 * mag[p].max(1.0);
        for c in 0..n {
            if a.channel_names()[c] == "Z" {
                continue;
            }
            worst = worst.max((f64::from(x[c]) - f64::from(y[c])).abs() - bound);
        }
    }
    worst
}

#[test]
fn slices_of_a_partition_of_depth_composite_back_to_the_image() {
    // Overlapping volumes and points, cut in many places.
    let mut pixels = Vec::new();
    for k in 0..24u32 {
        let f = k as f32;
        pixels.push(vec![
            v(1.0 + 0.1 * f, 4.0 + 0.2 * f, 0.3 + 0.02 * f, 0.2, 0.1, 0.05),
            v(2.0, 2.0, 0.4, 0.3, 0.3, 0.3),
            v(2.5 + 0.05 * f, 9.0, 0.8, 1.5, 0.4, 0.2),
            v(3.0, 3.5, 0.04 * f, 0.01 * f, 0.0, 0.02),
        ]);
    }
    let img = volume_image(Window::new(0, 0, 5, 3), &pixels);
    let cuts = [f32::NEG_INFINITY, 1.7, 2.0, 2.9, 3.25, 6.0, f32::INFINITY];
    for model in [Model::Exponential, Model::Linear] {
        let o = options(model);
        let slices: Vec<DeepImage> = cuts
            .windows(2)
            .map(|c| slice(&img, c[0], c[1], &o).unwrap())
            .collect();
        let refs: Vec<&DeepImage> = slices.iter().collect();
        let back = deepcut::merge_flat(&refs, &o).unwrap();
        let whole = deepcut::flatten(&img, &o).unwrap();
        let pieces: Vec<usize> = (0..pixels.len())
            .map(|p| slices.iter().map(|s| s.counts().nth(p).unwrap()).sum())
            .collect();
        let mag: Vec<f64> = pixels
            .iter()
            .map(|px| {
                px.iter()
                    .map(|s| f64::from(s.a) + s.rgb.iter().map(|c| f64::from(*c)).sum::<f64>())
                    .sum()
            })
            .collect();
        let worst = excess(&back, &whole, &pieces, &mag);
        assert!(
            worst <= 0.0,
            "{model:?}: the slices' composite exceeds the bound by {worst:e}"
        );
    }
}

#[test]
fn slices_of_a_point_image_composite_back_exactly() {
    let Some(d) = data_dir() else { return };
    let o = Options::default();
    for f in ["Balls.exr", "Leaves.exr"] {
        let path = d.join("openexr-images/v2/LowResLeftView").join(f);
        let img = read_deep_part(&path, PartSelector::FirstDeep)
            .unwrap()
            .to_image()
            .unwrap();
        let z = img.float("Z").unwrap();
        let (lo, hi) = z
            .iter()
            .fold((f32::MAX, f32::MIN), |(a, b), &z| (a.min(z), b.max(z)));
        let cuts = [
            f32::NEG_INFINITY,
            lo + (hi - lo) * 0.25,
            lo + (hi - lo) * 0.6,
            f32::INFINITY,
        ];
        let slices: Vec<DeepImage> = cuts
            .windows(2)
            .map(|c| slice(&img, c[0], c[1], &o).unwrap())
            .collect();
        let total: usize = slices.iter().map(|s| s.total_samples()).sum();
        assert_eq!(total, img.total_samples(), "{f}: every point in one slice");
        let refs: Vec<&DeepImage> = slices.iter().collect();
        let back = deepcut::merge_flat(&refs, &o).unwrap();
        assert_eq!(
            back.data(),
            deepcut::flatten(&img, &o).unwrap().data(),
            "{f}"
        );
    }
}

#[test]
fn the_file_calls_write_slices_that_merge_back() {
    use deepcut::files::{self, FileOptions, Outputs};
    let Some(d) = data_dir() else { return };
    let tmp = common::tmp::Tmp::new("slice-files");
    let balls = d.join("openexr-images/v2/LowResLeftView/Balls.exr");
    let balls = balls.to_str().unwrap();
    let fo = FileOptions::default();
    let quiet = &mut files::quiet();
    let (front, back) = (tmp.file("front.exr"), tmp.file("back.exr"));
    let blocks = FileOptions {
        block_rows: Some(7),
        ..FileOptions::default()
    };
    let far = f32::INFINITY;
    files::slice(
        balls,
        f32::NEG_INFINITY,
        40.0,
        &Outputs::deep(&front),
        &blocks,
        quiet,
    )
    .unwrap();
    files::slice(balls, 40.0, far, &Outputs::deep(&back), &fo, quiet).unwrap();
    let img = read_deep_part(balls, PartSelector::FirstDeep)
        .unwrap()
        .to_image()
        .unwrap();
    let o = Options::default();
    let want = slice(&img, f32::NEG_INFINITY, 40.0, &o).unwrap();
    let got = read_deep_part(&front, PartSelector::FirstDeep)
        .unwrap()
        .to_image()
        .unwrap();
    assert_eq!(got.offsets(), want.offsets());
    assert!(got.channels() == want.channels());
    let (merged, flat, mf) = (tmp.file("m.exr"), tmp.file("flat.exr"), tmp.file("mf.exr"));
    let outputs = Outputs::deep(&merged).with_flat(&mf);
    files::merge(&[&front, &back], &outputs, &fo, quiet).unwrap();
    files::flatten(balls, &flat, &fo, quiet).unwrap();
    assert!(
        common::flat::bits(&mf) == common::flat::bits(&flat),
        "the slices merge back to the flatten"
    );
    let bad = files::slice(balls, 5.0, 5.0, &Outputs::deep(&merged), &fo, quiet);
    assert_eq!(bad.unwrap_err().kind(), deepcut::ErrorKind::InvalidArgument);
}
