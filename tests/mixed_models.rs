//! Inputs recording different volume models in one call: each sample is read under its own
//! input's model. The one-pixel answers are checked against the mpmath oracle in
//! `tests/conformance.rs` (the `models_*` vectors); here, whole images: the ADD identity,
//! the interior of mixed deep results against their reported bound, the recorded model
//! through files, and `--model` overriding what files record.

mod common;

use common::tmp::Tmp;
use common::volumes::{read_pixel, truncate, v, volume_image, V};
use deepcut::exr::{read_deep, write_deep, PartSelector, WriteOptions};
use deepcut::files::{self, Event, FileOptions, Flow, Outputs};
use deepcut::ops::{composite_deep_bounded, cutout, merge, merge_flat};
use deepcut::{DeepImage, FlatImage, Model, Options, Part, Window};

const W: i32 = 12;
const H: i32 = 8;

fn window() -> Window {
    Window::new(0, 0, W - 1, H - 1)
}

/// Per pixel 0–5 samples: fogs of every thickness (α 0, tiny, 1, and 1 - 2^-24 when
/// `near_one`), points inside and at the ends of them, coincident depths; from a fixed
/// xorshift stream.
fn scene_with(seed: u64, near_one: bool) -> Vec<Vec<V>> {
    let mut next = common::rng::uniform_f64(seed);
    let all = [0.0, 1e-6, 0.25, 0.5, 0.9, 1.0, 1.0 - 2f64.powi(-24)];
    let alphas = &all[..all.len() - usize::from(!near_one)];
    (0..W * H)
        .map(|_| {
            let n = (next() * 6.0) as usize;
            (0..n)
                .map(|_| {
                    let z = (next() * 8.0).round() as f32 * 0.5;
                    let len = [0.0, 0.5, 1.0, 2.5][(next() * 4.0) as usize] as f32;
                    let a = alphas[(next() * alphas.len() as f64) as usize] as f32;
                    let mut c = |k: f64| (next() * k) as f32;
                    v(z, z + len, a, c(a as f64), c(0.5), c(1.0))
                })
                .collect()
        })
        .collect()
}

fn scene(seed: u64) -> Vec<Vec<V>> {
    scene_with(seed, true)
}

fn with_model(pixels: &[Vec<V>], model: Option<Model>) -> DeepImage {
    volume_image(window(), pixels).with_volume_model(model)
}

fn value(f: &FlatImage, x: i32, y: i32, c: &str) -> f64 {
    f64::from(f.value(x, y, c).unwrap_or(0.0))
}

/// Offsets and every channel's bits by name: what a file round trip keeps.
fn content(img: &DeepImage) -> (Vec<usize>, Vec<(String, Vec<u32>)>) {
    let mut channels: Vec<(String, Vec<u32>)> = img
        .channels()
        .iter()
        .map(|c| {
            let bits = img
                .float(&c.name)
                .map_or_else(Vec::new, |v| v.iter().map(|x| x.to_bits()).collect());
            (c.name.clone(), bits)
        })
        .collect();
    channels.sort();
    (img.offsets().to_vec(), channels)
}

const CHANNELS: [&str; 4] = ["R", "G", "B", "A"];

#[test]
fn the_cutouts_of_a_linear_and_an_exponential_image_add_up_to_their_merge() {
    let o = Options::default();
    for seed in 1..6 {
        let lin = with_model(&scene(seed), Some(Model::Linear));
        let exp = with_model(&scene(seed + 100), None);
        let a = cutout(&lin, &[&exp], &o).unwrap();
        let b = cutout(&exp, &[&lin], &o).unwrap();
        let m = merge_flat(&[&lin, &exp], &o).unwrap();
        for y in 0..H {
            for x in 0..W {
                for c in CHANNELS {
                    let (a, b, m) = (value(&a, x, y, c), value(&b, x, y, c), value(&m, x, y, c));
                    // Each f32 result is its f64 composite rounded (2^-24 relative); the f64
                    // composites add up to a few f64 roundings.
                    let allowed = 2f64.powi(-24) * (a.abs() + b.abs() + m.abs()) + 1e-12;
                    assert!(
                        (a + b - m).abs() <= allowed,
                        "seed {seed} ({x}, {y}) {c}: {a} + {b} vs {m}"
                    );
                }
            }
        }
    }
}

#[test]
fn each_input_is_read_under_its_own_model() {
    // A linear fog and an exponential fog of the same samples, apart in depth: the merge is
    // the linear fog's flatten over the exponential one's, whatever the options' model.
    let o = Options::default();
    let fog = |z: f32| vec![vec![v(z, z + 2.0, 0.6, 0.3, 0.2, 0.1)]];
    let lin =
        volume_image(Window::new(0, 0, 0, 0), &fog(1.0)).with_volume_model(Some(Model::Linear));
    let exp = volume_image(Window::new(0, 0, 0, 0), &fog(4.0));
    for options in [
        o,
        Options {
            model: Model::Linear,
            ..o
        },
    ] {
        // Exponential and linear alike: a lone volume flattens to its stored values, so the
        // merge of two apart is over: 0.3 + 0.4·0.3 = 0.42 red, 0.6 + 0.4·0.6 = 0.84 alpha.
        let m = merge_flat(
            &[
                &lin,
                &exp.clone().with_volume_model(Some(Model::Exponential)),
            ],
            &options,
        )
        .unwrap();
        assert!((value(&m, 0, 0, "R") - 0.42).abs() <= 2e-7);
        assert!((value(&m, 0, 0, "A") - 0.84).abs() <= 2e-7);
    }
    // Overlapping, with colours not in proportion to alpha, the models give different
    // answers: the recorded ones are used.
    let over = volume_image(
        Window::new(0, 0, 0, 0),
        &[vec![v(2.0, 4.0, 0.6, 0.05, 0.2, 0.1)]],
    );
    let both_lin = merge_flat(
        &[&lin, &over.clone().with_volume_model(Some(Model::Linear))],
        &o,
    )
    .unwrap();
    let mixed = merge_flat(&[&lin, &over], &o).unwrap();
    let unrecorded_lin = merge_flat(
        &[&volume_image(Window::new(0, 0, 0, 0), &fog(1.0)), &over],
        &Options {
            model: Model::Linear,
            ..o
        },
    )
    .unwrap();
    assert_eq!(
        both_lin, unrecorded_lin,
        "recorded and options' linear agree bit for bit"
    );
    assert_ne!(value(&mixed, 0, 0, "R"), value(&both_lin, 0, 0, "R"));
}

#[test]
fn a_mixed_deep_merge_is_within_its_bound_inside_every_stored_span() {
    // The deep result is stored exponential; the truncations of the inputs (each under its
    // own model) at depths inside spans give the true composite there, the truncation of the
    // result (exponential) what it reads back as. They differ by at most the reported bound,
    // plus the f32 rounding of the truncated pieces (a few 2^-24 of the values, at most 1.5).
    // That f32 reference is ill-conditioned near α = 1 (1 - α of a truncated piece keeps a few
    // percent, and overlapping near-opaque fogs share colour by their optical depths), so the
    // scenes here keep α ≤ 0.9 or exactly 1; the conformance vectors hold the near-1 cases.
    for tolerance in [1e-2, 1e-4] {
        let o = Options {
            tolerance,
            ..Options::default()
        };
        let (pl, pe) = (scene_with(7, false), scene_with(8, false));
        let lin = with_model(&pl, Some(Model::Linear));
        let exp = with_model(&pe, Some(Model::Exponential));
        let (deep, bound) =
            composite_deep_bounded(&[(&lin, Part::Element), (&exp, Part::Element)], &o).unwrap();
        assert_eq!(deep.volume_model(), Some(Model::Exponential));
        // The halvings stop at 2^12 pieces a span: the last piece of an opaque linear volume
        // (a ramp to 0, read back as a step) then holds at most 2^-12 of its front's light.
        assert!(
            bound <= tolerance.max(2f64.powi(-12)),
            "{bound} > {tolerance}"
        );
        let mut worst = 0.0f64;
        for y in 0..H {
            for x in 0..W {
                let i = (y * W + x) as usize;
                let out = read_pixel(&deep, x, y);
                for k in 1..40 {
                    let z = k as f32 * 0.125 + 0.0625 * (k % 3) as f32;
                    let one = Window::new(0, 0, 0, 0);
                    let true_l = volume_image(one, &[truncate(&pl[i], z, true)])
                        .with_volume_model(Some(Model::Linear));
                    let true_e = volume_image(one, &[truncate(&pe[i], z, false)]);
                    let want = merge_flat(&[&true_l, &true_e], &o).unwrap();
                    let stored = volume_image(one, &[truncate(&out, z, false)]);
                    let got = merge_flat(&[&stored], &o).unwrap();
                    for c in CHANNELS {
                        let err = (value(&want, 0, 0, c) - value(&got, 0, 0, c)).abs();
                        worst = worst.max(err);
                        assert!(
                            err <= bound + 16.0 * 2f64.powi(-24) * 1.5,
                            "tolerance {tolerance} ({x}, {y}) z {z} {c}: error {err} > bound {bound}"
                        );
                    }
                }
            }
        }
        println!("tolerance {tolerance}: bound {bound:.3e}, largest interior error {worst:.3e}");
    }
}

#[test]
fn files_record_the_model_and_the_file_calls_read_each_input_under_its_own() {
    let tmp = Tmp::new("mixed-models");
    let lin = with_model(&scene(21), Some(Model::Linear));
    let exp = with_model(&scene(22), None);
    let (pl, pe) = (tmp.file("lin.exr"), tmp.file("exp.exr"));
    write_deep(&pl, &lin, &WriteOptions::default()).unwrap();
    write_deep(&pe, &exp, &WriteOptions::default()).unwrap();
    let read = |p: &str| read_deep(p, PartSelector::FirstDeep).unwrap();
    assert_eq!(read(&pl).volume_model(), Some(Model::Linear));
    assert_eq!(read(&pe).volume_model(), None);
    assert_eq!(content(&read(&pl)), content(&lin));

    let (deep, flat) = (tmp.file("m.exr"), tmp.file("m_flat.exr"));
    // The notes and warnings of one merge of the two files.
    let run = |model: Option<Model>| {
        let mut notes = Vec::new();
        let fo = FileOptions {
            model,
            ..FileOptions::default()
        };
        let outputs = Outputs::deep(&deep).with_flat(&flat);
        files::merge(&[&pl, &pe], &outputs, &fo, &mut |e| {
            if let Event::Note(n) | Event::Warning(n) = e {
                notes.push(n.to_string());
            }
            Flow::Continue
        })
        .unwrap();
        notes
    };
    let notes = run(None);
    let o = Options::default();
    // The file call is the library on the files' images, bit for bit, and says the inputs'
    // models differ.
    assert!(
        notes[0].contains("inputs record different volume models"),
        "{notes:?}"
    );
    assert_eq!(
        content(&read(&deep)),
        content(&merge(&[&lin, &exp], &o).unwrap())
    );
    common::flat::assert_holds(&flat, &merge_flat(&[&lin, &exp], &o).unwrap());
    // A model given reads both under it; neither records another (one linear, one nothing),
    // so nothing is said.
    let notes = run(Some(Model::Linear));
    assert!(notes.is_empty(), "{notes:?}");
    let as_linear = |i: &DeepImage| i.clone().with_volume_model(Some(Model::Linear));
    let forced = merge(&[&as_linear(&lin), &as_linear(&exp)], &o).unwrap();
    assert_eq!(content(&read(&deep)), content(&forced));
    assert_eq!(read(&deep).volume_model(), Some(Model::Linear));
}
