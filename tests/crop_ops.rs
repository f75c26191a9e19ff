//! Crops: against a per-pixel copy written here (every window relation: inside, larger,
//! straddling, disjoint, one pixel, empty), against `oiiotool --crop` on a real file sample
//! for sample, and `files::crop` writing the library's crop with the display window kept.
//! No tolerance anywhere: a crop copies values, so every comparison is of bit patterns.

mod common;

use common::data::data_dir;
use common::tmp::Tmp;
use deepcut::exr::{read_deep_part, PartSelector};
use deepcut::files::{self, FileOptions};
use deepcut::ops::{crop, crop_flat};
use deepcut::{Channel, ChannelData, DeepImage, FlatImage, Window};
use std::process::Command;

/// A Z, ZBack, A, R, id image over `w` with 0 to 3 samples per pixel (points and volumes),
/// values from a fixed linear congruential sequence.
fn sample_image(w: Window) -> DeepImage {
    let mut seed = 12345u64;
    let mut next = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 33) as u32
    };
    let counts: Vec<u32> = (0..w.width() * w.height()).map(|_| next() % 4).collect();
    let n: usize = counts.iter().map(|&c| c as usize).sum();
    let (mut z, mut zb, mut a, mut r, mut id) = (vec![], vec![], vec![], vec![], vec![]);
    for _ in 0..n {
        let front = (next() % 1000) as f32 / 10.0;
        z.push(front);
        zb.push(front + if next() % 2 == 0 { 0.0 } else { 1.5 });
        a.push((next() % 1001) as f32 / 1000.0);
        r.push((next() % 500) as f32 / 1000.0);
        id.push(next());
    }
    DeepImage::new(
        w,
        &counts,
        vec![
            Channel::float("Z", z),
            Channel::float("ZBack", zb),
            Channel::float("A", a),
            Channel::float("R", r),
            Channel::uint("id", id),
        ],
    )
    .unwrap()
}

/// Every channel's values of pixel (x, y) as bit patterns (none outside the image).
fn pixel_bits(img: &DeepImage, x: i32, y: i32) -> Vec<Vec<u32>> {
    let range = if img.window().contains(x, y) {
        img.samples_at(x, y)
    } else {
        0..0
    };
    img.channels()
        .iter()
        .map(|c| match &c.data {
            ChannelData::Float(v) => v[range.clone()].iter().map(|f| f.to_bits()).collect(),
            ChannelData::Uint(v) => v[range.clone()].to_vec(),
        })
        .collect()
}

/// `got` holds, pixel by pixel over `window`, the samples `input` holds there, bit for bit.
fn assert_is_crop(got: &DeepImage, input: &DeepImage, window: Window) {
    assert_eq!(got.window(), window);
    let names = |i: &DeepImage| -> Vec<(String, deepcut::SampleType)> {
        i.channels()
            .iter()
            .map(|c| (c.name.clone(), c.sample_type))
            .collect()
    };
    assert_eq!(names(got), names(input));
    let mut total = 0;
    for y in window.y_min..=window.y_max {
        for x in window.x_min..=window.x_max {
            let want = pixel_bits(input, x, y);
            assert_eq!(pixel_bits(got, x, y), want, "pixel ({x}, {y})");
            total += want[0].len();
        }
    }
    assert_eq!(got.total_samples(), total);
}

#[test]
fn crops_copy_every_pixel_of_the_new_window() {
    let w = Window::new(-2, 1, 5, 6);
    let img = sample_image(w);
    assert!(img.has_volumes());
    for window in [
        Window::new(-2, 1, 5, 6),    // the same
        Window::new(0, 2, 3, 4),     // inside
        Window::new(-5, -3, 9, 10),  // larger on every side
        Window::new(3, -1, 12, 2),   // straddling a corner
        Window::new(20, 20, 24, 21), // disjoint
        Window::new(1, 3, 1, 3),     // one pixel
        Window::new(-2, 6, 5, 6),    // the last row
    ] {
        let got = crop(&img, window).unwrap();
        assert_is_crop(&got, &img, window);
        // Volumes are found again from what is kept.
        let kept_volume = {
            let (z, zb) = (got.float("Z").unwrap(), got.float("ZBack").unwrap());
            z.iter().zip(zb).any(|(a, b)| b > a)
        };
        assert_eq!(got.has_volumes(), kept_volume, "{window:?}");
    }
    // A window of more pixels than memory holds is one error, not an abort.
    let huge = Window::new(-2_000_000_000, -2_000_000_000, 2_000_000_000, 2_000_000_000);
    let e = crop(&img, huge).unwrap_err();
    assert_eq!(e.kind(), deepcut::ErrorKind::OutOfMemory, "{e}");
    let empty = crop(&img, Window::EMPTY).unwrap();
    assert_eq!(empty.total_samples(), 0);
    assert!(empty.window().is_empty());
    // Cropping the crop back to the original window loses only what lay outside.
    let inner = Window::new(0, 2, 3, 4);
    let back = crop(&crop(&img, inner).unwrap(), w).unwrap();
    for y in w.y_min..=w.y_max {
        for x in w.x_min..=w.x_max {
            let want = if inner.contains(x, y) {
                pixel_bits(&img, x, y)
            } else {
                vec![vec![]; 5]
            };
            assert_eq!(pixel_bits(&back, x, y), want);
        }
    }
}

#[test]
fn flat_crops_fill_new_pixels_as_a_flatten_of_nothing() {
    let w = Window::new(1, 1, 2, 2);
    let flat = FlatImage::new(
        w,
        vec!["R".into(), "A".into(), "Z".into()],
        (0..12).map(|v| v as f32).collect(),
    )
    .unwrap();
    let out = Window::new(0, 0, 2, 1);
    let got = crop_flat(&flat, out).unwrap();
    assert_eq!(got.window(), out);
    let inf = f32::INFINITY;
    // Row 0 and column 0 lie outside: 0 and Z +inf; (1, 1) and (2, 1) are pixels 0 and 1.
    #[rustfmt::skip]
    let want = [
        0.0, 0.0, inf,  0.0, 0.0, inf,  0.0, 0.0, inf,
        0.0, 0.0, inf,  0.0, 1.0, 2.0,  3.0, 4.0, 5.0,
    ];
    assert_eq!(got.data(), want);
}

/// The deep image of the first deep part of `path`.
fn read(path: impl AsRef<std::path::Path>) -> DeepImage {
    read_deep_part(path, PartSelector::FirstDeep)
        .unwrap()
        .to_image()
        .unwrap()
}

#[test]
fn crops_are_oiiotools_and_the_file_calls() {
    let Some(d) = data_dir() else { return };
    if Command::new("oiiotool").arg("--version").output().is_err() {
        println!("oiiotool not found: skipped");
        return;
    }
    let input = d.join("openexr-images/v2/LowResLeftView/Balls.exr");
    let input = input.to_str().unwrap();
    let img = read(input);
    let input_header = read_deep_part(input, PartSelector::FirstDeep)
        .unwrap()
        .header()
        .clone();
    let tmp = Tmp::new("crop");
    // Inside the data window, and past its right and bottom edges (empty pixels there).
    for (geometry, window) in [
        ("100x80+300+200", Window::new(300, 200, 399, 279)),
        ("500x300+450+320", Window::new(450, 320, 949, 619)),
    ] {
        let theirs = tmp.file("oiio.exr");
        let out = Command::new("oiiotool")
            .args([input, "--crop", geometry, "-o", &theirs])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let oiio = read(&theirs);
        assert!(oiio.total_samples() > 0, "{geometry} keeps samples");
        let lib = crop(&img, window).unwrap();
        assert_is_crop(&lib, &img, window);
        assert_eq!(lib.window(), oiio.window(), "{geometry}");
        assert_eq!(lib.offsets(), oiio.offsets(), "{geometry}");
        assert!(lib.channels() == oiio.channels(), "{geometry}");
        // The file call, whole and in blocks of 7 rows.
        for rows in [None, Some(7)] {
            let ours = tmp.file("ours.exr");
            let options = FileOptions {
                block_rows: rows,
                ..FileOptions::default()
            };
            files::crop(input, window, &ours, &options, &mut files::quiet()).unwrap();
            let part = read_deep_part(&ours, PartSelector::FirstDeep).unwrap();
            assert_eq!(part.header().display_window, Window::new(0, 0, 1023, 575));
            // Carried attributes (Balls' owner and view) are kept as they were.
            for name in ["owner", "view"] {
                let of = |h: &deepcut::exr::PartHeader| {
                    h.attributes.iter().find(|a| a.name == name).cloned()
                };
                let want = of(&input_header);
                assert!(want.is_some(), "Balls has {name}");
                assert_eq!(of(part.header()), want, "{name}");
            }
            let got = part.to_image().unwrap();
            assert_eq!(got.offsets(), lib.offsets(), "{rows:?}");
            assert!(got.channels() == lib.channels(), "{rows:?}");
        }
    }
}
