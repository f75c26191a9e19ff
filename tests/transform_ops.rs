//! Transforms on the shared LowRes Balls: a move by whole pixels copies every sample bit for
//! bit and moves the window (streamed, the same bytes for any block size); a sub-pixel move's
//! flatten is the same move of the flatten within the rounding bound derived below; a depth
//! transform `z · s + t` leaves the flatten as it was but its depth.

mod common;

use common::data::data_dir;
use common::tmp::Tmp;
use deepcut::files::{self, FileOptions};
use deepcut::ops::{translate_filtered, translate_flat, Filter};
use deepcut::{ChannelData, DeepImage, Options, Window};
use std::path::PathBuf;
use std::time::Instant;

fn balls() -> Option<PathBuf> {
    data_dir().map(|d| d.join("openexr-images/v2/LowResLeftView/Balls.exr"))
}

fn read(path: impl AsRef<std::path::Path>) -> DeepImage {
    let fo = FileOptions::default();
    files::read_image(path, &fo, &mut files::quiet()).unwrap().0
}

/// Every channel's values as bits, by name.
fn bits(img: &DeepImage) -> Vec<(String, Vec<u32>)> {
    let mut out: Vec<(String, Vec<u32>)> = img
        .channels()
        .iter()
        .map(|c| {
            let v = match &c.data {
                ChannelData::Float(v) => v.iter().map(|x| x.to_bits()).collect(),
                ChannelData::Uint(v) => v.clone(),
            };
            (c.name.clone(), v)
        })
        .collect();
    out.sort();
    out
}

#[test]
fn whole_pixel_moves_copy_every_sample_and_move_the_window() {
    let Some(balls) = balls() else { return };
    let t = Tmp::new("translate-whole");
    let out = t.file("moved.exr");
    let started = Instant::now();
    let fo = FileOptions::default();
    let s = files::translate(
        &balls,
        7.0,
        -3.0,
        Filter::Triangle,
        &out,
        &fo,
        &mut files::quiet(),
    )
    .unwrap();
    let took = started.elapsed().as_secs_f64();
    let (a, b) = (read(&balls), read(&out));
    let w = a.window();
    assert_eq!(
        b.window(),
        Window::new(w.x_min + 7, w.y_min - 3, w.x_max + 7, w.y_max - 3)
    );
    assert_eq!(a.offsets(), b.offsets());
    assert_eq!(bits(&a), bits(&b));
    let headers = |p: &str| deepcut::exr::read_part_headers(p).unwrap().remove(0);
    let (ha, hb) = (headers(balls.to_str().unwrap()), headers(&out));
    assert_eq!(ha.display_window, hb.display_window, "the frame stays");
    assert_eq!(ha.channels, hb.channels, "each channel in its type");
    // Streamed: the same bytes for any block size.
    let whole = std::fs::read(&out).unwrap();
    for rows in [Some(0), Some(1), Some(50)] {
        let other = t.file("other.exr");
        let fo = FileOptions {
            block_rows: rows,
            ..FileOptions::default()
        };
        files::translate(
            &balls,
            7.0,
            -3.0,
            Filter::Box,
            &other,
            &fo,
            &mut files::quiet(),
        )
        .unwrap();
        assert!(
            std::fs::read(&other).unwrap() == whole,
            "block rows {rows:?}"
        );
    }
    println!(
        "[figures] translate by (7, -3) whole pixels: Balls.exr's {} samples moved in {took:.3} s, \
         0 bits changed",
        s.output_samples
    );
}

#[test]
fn sub_pixel_moves_commute_with_flatten_within_the_rounding_bound() {
    let Some(balls) = balls() else { return };
    // A corner of the balls, 160 x 96 pixels, to keep the filter's work small.
    let img = deepcut::ops::crop(&read(&balls), Window::new(691, 362, 850, 457)).unwrap();
    let o = Options::default();
    let densest = img.counts().max().unwrap_or(0) as f64;
    let (mut worst, mut ratio, mut checked, mut samples) = (0f64, 0f64, 0usize, 0usize);
    let started = Instant::now();
    for (filter, dx, dy) in [
        (Filter::Triangle, 0.5, 0.0),
        (Filter::Triangle, -0.25, 0.75),
        (Filter::Gaussian, 2.3, -1.6),
        (Filter::Box, 0.5, 0.5),
    ] {
        let deep = translate_filtered(&img, dx, dy, filter, &o).unwrap();
        samples += deep.total_samples();
        let flat = translate_flat(&deepcut::flatten(&img, &o).unwrap(), dx, dy, filter).unwrap();
        let got = deepcut::flatten(&deep, &o).unwrap();
        assert_eq!(got.window(), flat.window());
        // The deep side is a weighted sum of accumulated functions; its flatten differs from
        // the flat move only by roundings: the deep side stores every output sample's alpha
        // and colours in f32 (after tidying the input), the flat side rounds the flatten and
        // the moved values. The flattened value is multilinear in the stored values, each
        // coefficient at most the pixel's summed |value| S, so each rounding moves it by at
        // most 2^-24 · 2 · S: within 2^-24 · 2 · max(1, S) · (m + n + 3), m the output pixel's
        // samples, n the input samples of its footprint (taps² times the densest pixel).
        let taps = (2.0 * filter_radius(filter)).ceil() + 1.0;
        let mags: Vec<&[f32]> = ["A", "R", "G", "B"]
            .iter()
            .map(|c| deep.float(c).unwrap())
            .collect();
        let (na, nb) = (got.channel_names().len(), flat.channel_names().len());
        for name in ["R", "G", "B", "A"] {
            let (a, b) = (
                got.channel_index(name).unwrap(),
                flat.channel_index(name).unwrap(),
            );
            for p in 0..got.window().pixel_count().unwrap() {
                let range = deep.offsets()[p]..deep.offsets()[p + 1];
                let s = range
                    .clone()
                    .map(|j| mags.iter().map(|m| f64::from(m[j]).abs()).sum::<f64>())
                    .sum::<f64>()
                    .max(1.0);
                let n = densest * taps * taps;
                let bound = 2f64.powi(-24) * 2.0 * s * (range.len() as f64 + n + 3.0);
                let (u, v) = (got.data()[p * na + a], flat.data()[p * nb + b]);
                let diff = (f64::from(u) - f64::from(v)).abs();
                assert!(diff <= bound, "{name} ({dx}, {dy}) {filter:?}: {u} vs {v}");
                worst = worst.max(diff);
                ratio = ratio.max(diff / bound);
                checked += 1;
            }
        }
    }
    let took = started.elapsed().as_secs_f64();
    println!(
        "[figures] sub-pixel translate of a 160 x 96 corner of Balls.exr (4 moves, triangle, \
         gaussian, box): {samples} samples made in {took:.3} s; flatten vs moved flatten at \
         {checked} values: largest difference {worst:.2e}, {:.3} of the rounding bound",
        ratio
    );
}

/// The reach of a filter at unit scale, in input pixels.
fn filter_radius(f: Filter) -> f64 {
    match f {
        Filter::Box => 0.5,
        Filter::Triangle => 1.0,
        Filter::Gaussian => 1.5,
        Filter::CatmullRom | Filter::Mitchell => 2.0,
        Filter::Lanczos3 => 3.0,
    }
}

#[test]
fn the_sub_pixel_file_call_writes_the_moved_image() {
    let Some(balls) = balls() else { return };
    let t = Tmp::new("translate-sub");
    let small = t.file("small.exr");
    let fo = FileOptions::default();
    let w = Window::new(419, 538, 482, 569);
    files::crop(&balls, w, &small, &fo, &mut files::quiet()).unwrap();
    let out = t.file("moved.exr");
    files::translate(
        &small,
        0.5,
        -0.25,
        Filter::Gaussian,
        &out,
        &fo,
        &mut files::quiet(),
    )
    .unwrap();
    let want = translate_filtered(
        &read(&small),
        0.5,
        -0.25,
        Filter::Gaussian,
        &Options::default(),
    )
    .unwrap();
    let got = read(&out);
    assert_eq!(got.window(), want.window());
    assert!(got.offsets() == want.offsets());
    // Each channel as the input stores it: HALF colour rounded to half, FLOAT depths kept.
    for c in want.channels() {
        let stored = got.channel(&c.name).unwrap();
        assert_eq!(stored.sample_type, c.sample_type, "{}", c.name);
        let (a, b) = (stored.data.as_float().unwrap(), c.data.as_float().unwrap());
        let bad = a.iter().zip(b).position(|(&x, &y)| {
            let y = match c.sample_type {
                deepcut::SampleType::Half => half::f16::from_f32(y).to_f32(),
                _ => y,
            };
            x.to_bits() != y.to_bits()
        });
        assert_eq!(bad, None, "{}", c.name);
    }
    // Negative lobes and moves that are no number are refused, nothing written.
    for (dx, filter) in [
        (0.5, Filter::Lanczos3),
        (f64::NAN, Filter::Box),
        (f64::INFINITY, Filter::Box),
    ] {
        let never = t.file("never.exr");
        let r = files::translate(&small, dx, 0.0, filter, &never, &fo, &mut files::quiet());
        assert!(r.is_err(), "{dx} {filter:?}");
        assert!(!std::path::Path::new(&never).exists());
    }
}

#[test]
fn depth_transforms_leave_the_flatten_as_it_was_but_its_depth() {
    let Some(balls) = balls() else { return };
    let t = Tmp::new("depth-transform");
    let out = t.file("deeper.exr");
    let fo = FileOptions::default();
    let started = Instant::now();
    // z · 2 + 10: exact in f32 at Balls' depths (doubling is exact, and 2z + 10 keeps the
    // bits of 2z), so the samples keep their order and their coincidences.
    let s = files::depth_transform(&balls, 2.0, 10.0, &out, &fo, &mut files::quiet()).unwrap();
    let took = started.elapsed().as_secs_f64();
    let o = Options::default();
    let (a, b) = (
        deepcut::flatten(&read(&balls), &o).unwrap(),
        deepcut::flatten(&read(&out), &o).unwrap(),
    );
    let n = a.channel_names().len();
    let z = a.channel_index("Z").unwrap();
    let mut moved = 0;
    for (p, q) in a.data().chunks(n).zip(b.data().chunks(n)) {
        for c in 0..n {
            if c == z {
                let want = (f64::from(p[c]) * 2.0 + 10.0) as f32;
                assert_eq!(q[c].to_bits(), want.to_bits(), "{} -> {}", p[c], q[c]);
                moved += usize::from(p[c].is_finite());
            } else {
                assert_eq!(p[c].to_bits(), q[c].to_bits(), "channel {c}");
            }
        }
    }
    for (scale, offset) in [
        (0.0, 0.0),
        (-1.0, 0.0),
        (f64::NAN, 0.0),
        (1.0, f64::INFINITY),
    ] {
        let never = t.file("never.exr");
        let e = files::depth_transform(&balls, scale, offset, &never, &fo, &mut files::quiet())
            .unwrap_err();
        assert!(e.message().contains("above 0"), "{e}");
        assert!(!std::path::Path::new(&never).exists());
    }
    println!(
        "[figures] depth transform z * 2 + 10 of Balls.exr: {} samples in {took:.3} s; \
         flatten: 0 bits changed but Z, {moved} depths moved exactly",
        s.output_samples
    );
}
