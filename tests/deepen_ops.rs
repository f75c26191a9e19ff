//! Deepen (flat to deep, one sample per pixel) on a real flat image, the flatten of the shared
//! LowRes Balls: a point image flattens back to it bit for bit, through the file calls and in
//! memory; a volume image (a thickness, either model) to its alpha and colour bit for bit; the
//! file call writes the same bytes for any block size, keeps the channels' types and carries
//! the display window and attributes.

mod common;

use common::data::data_dir;
use common::tmp::Tmp;
use deepcut::exr::{read_flat, read_flat_header, read_part_headers};
use deepcut::files::{self, FileOptions};
use deepcut::ops::{Deepen, DepthFrom};
use deepcut::{DepthMode, FlatImage, Model, Options, SampleType};
use std::path::PathBuf;
use std::time::Instant;

fn balls() -> Option<PathBuf> {
    data_dir().map(|d| d.join("openexr-images/v2/LowResLeftView/Balls.exr"))
}

/// The values of channel `name`, pixel by pixel, as bits.
fn bits(f: &FlatImage, name: &str) -> Vec<u32> {
    let (c, n) = (f.channel_index(name).unwrap(), f.channel_names().len());
    f.data()
        .iter()
        .skip(c)
        .step_by(n)
        .map(|v| v.to_bits())
        .collect()
}

/// The flatten of Balls as a file (HALF colour and alpha, FLOAT Z, +inf where nothing is
/// seen), in `t`.
fn flat_balls(t: &Tmp) -> Option<String> {
    let balls = balls()?;
    let flat = t.file("balls-flat.exr");
    files::flatten(&balls, &flat, &FileOptions::default(), &mut files::quiet()).unwrap();
    Some(flat)
}

#[test]
fn a_deepened_flat_image_flattens_back_to_it_bit_for_bit() {
    let t = Tmp::new("deepen-balls");
    let Some(flat) = flat_balls(&t) else { return };
    let fo = FileOptions::default();
    let deep = t.file("deep.exr");
    let started = Instant::now();
    let s = files::deepen(&flat, &deep, &Deepen::default(), &fo, &mut files::quiet()).unwrap();
    let took = started.elapsed().as_secs_f64();
    let back = t.file("back.exr");
    files::flatten(&deep, &back, &fo, &mut files::quiet()).unwrap();
    // Every channel, every pixel, the same bits: one sample flattens to its own values, and
    // the empty pixels (no sample) to what a flatten writes where nothing is seen.
    let (a, b) = (common::flat::bits(&flat), common::flat::bits(&back));
    assert_eq!(a, b);
    let values: usize = a.iter().map(|(_, v)| v.len()).sum();
    // The types the flat file stores its channels in, kept (HALF colour, FLOAT Z).
    let types = |p: &str| {
        let h = read_flat_header(p).unwrap();
        h.channels
            .iter()
            .map(|c| (c.name.clone(), c.sample_type))
            .collect::<Vec<_>>()
    };
    let deep_types: Vec<_> = read_part_headers(&deep).unwrap()[0]
        .channels
        .iter()
        .map(|c| (c.name.clone(), c.sample_type))
        .collect();
    assert_eq!(deep_types, types(&flat));
    assert!(deep_types.contains(&("R".to_string(), SampleType::Half)));
    // The display window and the part's other attributes carried.
    let (fh, dh) = (
        read_flat_header(&flat).unwrap(),
        &read_part_headers(&deep).unwrap()[0],
    );
    assert_eq!(dh.display_window, fh.display_window);
    assert_eq!(dh.data_window, fh.data_window);
    // The same bytes for any block size.
    let whole = std::fs::read(&deep).unwrap();
    for rows in [Some(0), Some(1), Some(37)] {
        let other = t.file("other.exr");
        let fo = FileOptions {
            block_rows: rows,
            ..FileOptions::default()
        };
        files::deepen(&flat, &other, &Deepen::default(), &fo, &mut files::quiet()).unwrap();
        assert!(
            std::fs::read(&other).unwrap() == whole,
            "block rows {rows:?}"
        );
    }
    println!(
        "[figures] deepen: the flatten of Balls.exr ({} pixels) deepened in {took:.3} s to {} \
         point samples and flattened back: 0 of {values} values differ",
        s.input_samples[0], s.output_samples
    );
}

#[test]
fn volumes_and_constant_depths_flatten_to_their_alpha_and_colour() {
    let t = Tmp::new("deepen-volumes");
    let Some(flat) = flat_balls(&t) else { return };
    let f = read_flat(&flat).unwrap();
    let shown = |p: &[f32], names: &[String]| {
        names
            .iter()
            .zip(p)
            .any(|(n, v)| n != "Z" && n != "ZBack" && *v != 0.0)
    };
    let shows: Vec<bool> = f
        .data()
        .chunks(f.channel_names().len())
        .map(|p| shown(p, f.channel_names()))
        .collect();
    // A volume alone in its pixel is one span taken whole: its piece's alpha is its alpha and
    // its colour's scale 1, under either model, so its flatten is its own alpha and colour
    // exactly (the bound is 0); the front depth is the volume's front.
    let mut volumes = 0usize;
    for model in [Model::Linear, Model::Exponential] {
        for depth in [DepthFrom::Channels, DepthFrom::Constant(12.5)] {
            let how = Deepen {
                depth,
                thickness: 0.75,
                model,
                keep_empty: false,
            };
            let deep = deepcut::ops::deepen(&f, &how).unwrap();
            assert_eq!(deep.volume_model(), Some(model));
            volumes = volumes.max(deep.total_samples());
            let o = Options {
                model,
                depth: DepthMode::Front,
                ..Options::default()
            };
            let back = deepcut::flatten(&deep, &o).unwrap();
            for c in ["R", "G", "B", "A"] {
                assert_eq!(bits(&back, c), bits(&f, c), "{c}, {model:?}, {depth:?}");
            }
            let alphas = bits(&f, "A");
            let (z, zf) = (bits(&back, "Z"), bits(&f, "Z"));
            for p in 0..z.len() {
                let want = match (depth, f32::from_bits(alphas[p]) > 0.0 && shows[p]) {
                    (_, false) => f32::INFINITY.to_bits(),
                    (DepthFrom::Channels, true) => zf[p],
                    (DepthFrom::Constant(c), true) => c.to_bits(),
                };
                assert_eq!(z[p], want, "Z of pixel {p}, {model:?}, {depth:?}");
            }
        }
    }
    println!(
        "[figures] deepen: the flatten of Balls.exr as {volumes} volumes 0.75 thick \
         (linear and exponential, at its Z and at 12.5): flattened alpha and colour equal bit \
         for bit (bound 0)"
    );
}

#[test]
fn points_flatten_back_under_every_depth_mode_in_memory() {
    let t = Tmp::new("deepen-modes");
    let Some(flat) = flat_balls(&t) else { return };
    let f = read_flat(&flat).unwrap();
    let deep = deepcut::ops::deepen(&f, &Deepen::default()).unwrap();
    for depth in [DepthMode::Front, DepthMode::Opaque, DepthMode::Weighted] {
        let o = Options {
            depth,
            ..Options::default()
        };
        let back = deepcut::flatten(&deep, &o).unwrap();
        for c in ["R", "G", "B", "A"] {
            assert_eq!(bits(&back, c), bits(&f, c), "{c}, {depth:?}");
        }
    }
}

#[test]
fn bad_settings_and_inputs_are_refused_before_anything_is_written() {
    let t = Tmp::new("deepen-bad");
    let Some(flat) = flat_balls(&t) else { return };
    let out = t.file("never.exr");
    let fo = FileOptions::default();
    for how in [
        Deepen {
            thickness: -1.0,
            ..Deepen::default()
        },
        Deepen {
            thickness: f32::NAN,
            ..Deepen::default()
        },
        Deepen {
            depth: DepthFrom::Constant(f32::INFINITY),
            ..Deepen::default()
        },
    ] {
        let e = files::deepen(&flat, &out, &how, &fo, &mut files::quiet()).unwrap_err();
        assert!(e.message().contains("deepen"), "{e}");
        assert!(!std::path::Path::new(&out).exists());
    }
    // A deep file is not a flat input.
    let Some(balls) = balls() else { return };
    let e = files::deepen(&balls, &out, &Deepen::default(), &fo, &mut files::quiet()).unwrap_err();
    assert!(e.message().contains("Balls.exr"), "{e}");
    assert!(!std::path::Path::new(&out).exists());
}
