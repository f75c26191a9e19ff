//! The command on images with OpenDCX subpixel masks: merge, flatten and cutout composite per
//! subpixel by default and as before with --no-subpixel, --subpixel-filter weighs the
//! subpixels, deep outputs store the masks as OpenDCX's FLOAT channels, crop, slice, tidy and
//! select keep every sample's mask and flags, and the commands that would lose the masks
//! refuse them by name.

#[path = "../../tests/common/mod.rs"]
mod common;

use common::tmp::Tmp;
use deepcut::exr::{
    read_deep, read_flat, read_part_headers, write_deep, PartSelector, WriteOptions,
};
use deepcut::subpixel::{FLAGS, SP1, SP2};
use deepcut::{Channel, DeepImage, SampleType, Window};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_deepcut");

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("deepcut runs")
}

fn ok(args: &[&str]) {
    let o = run(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// An opaque surface of one pixel at depth `z`, colour `rgb`, covering `mask`.
fn surface(t: &Tmp, name: &str, z: f32, rgb: [f32; 3], mask: u64) -> String {
    let img = DeepImage::new(
        Window::new(0, 0, 0, 0),
        &[1],
        vec![
            Channel::float("Z", vec![z]),
            Channel::half("A", vec![1.0]),
            Channel::half("R", vec![rgb[0]]),
            Channel::half("G", vec![rgb[1]]),
            Channel::half("B", vec![rgb[2]]),
            Channel::uint(SP1, vec![mask as u32]),
            Channel::uint(SP2, vec![(mask >> 32) as u32]),
            Channel::uint(FLAGS, vec![0]),
        ],
    )
    .unwrap();
    let path = t.file(name);
    write_deep(&path, &img, &WriteOptions::default()).unwrap();
    path
}

fn rgba(path: &str) -> Vec<f32> {
    let f = read_flat(path).unwrap();
    ["R", "G", "B", "A"]
        .iter()
        .map(|c| f.value(0, 0, c).unwrap())
        .collect()
}

const LEFT: u64 = 0x0f0f_0f0f_0f0f_0f0f;

#[test]
fn merge_flatten_and_cutout_composite_per_subpixel() {
    let t = Tmp::new("cli-subpixel");
    let a = surface(&t, "a.exr", 1.0, [1.0, 0.0, 0.0], LEFT);
    let b = surface(&t, "b.exr", 2.0, [0.0, 1.0, 0.0], !LEFT);
    let (m, f) = (t.file("m.exr"), t.file("f.exr"));
    ok(&["merge", &a, &b, "-o", &m, "--flat", &f, "-q"]);
    assert_eq!(rgba(&f), [0.5, 0.5, 0.0, 1.0]);
    // The deep merge keeps both samples with their masks, stored as OpenDCX does.
    let header = &read_part_headers(&m).unwrap()[0];
    for name in [SP1, SP2, FLAGS] {
        let c = header.channels.iter().find(|c| c.name == name).unwrap();
        assert_eq!(c.sample_type, SampleType::Float, "{name}");
    }
    assert_eq!(
        read_deep(&m, PartSelector::FirstDeep)
            .unwrap()
            .total_samples(),
        2
    );
    let g = t.file("g.exr");
    ok(&["flatten", &m, "-o", &g, "-q"]);
    assert_eq!(rgba(&g), [0.5, 0.5, 0.0, 1.0]);
    // As before without subpixels: the front surface over the whole pixel.
    ok(&[
        "merge",
        &a,
        &b,
        "-o",
        &m,
        "--flat",
        &f,
        "-q",
        "--no-subpixel",
    ]);
    assert_eq!(rgba(&f), [1.0, 0.0, 0.0, 1.0]);
    let c = t.file("c.exr");
    ok(&["cutout", &b, "--by", &a, "-o", &c, "-q"]);
    assert_eq!(rgba(&c), [0.0, 0.5, 0.0, 0.5]);
    // Left and right halves weigh the same under any symmetric filter.
    ok(&[
        "merge",
        &a,
        &b,
        "-o",
        &m,
        "--flat",
        &f,
        "-q",
        "--subpixel-filter",
        "gaussian",
    ]);
    assert_eq!(rgba(&f), [0.5, 0.5, 0.0, 1.0]);
    let conflict = run(&[
        "flatten",
        &m,
        "-o",
        &g,
        "--no-subpixel",
        "--subpixel-filter",
        "box",
    ]);
    assert!(!conflict.status.success());
}

#[test]
fn commands_that_would_lose_masks_refuse_them() {
    let t = Tmp::new("cli-subpixel-refuse");
    let a = surface(&t, "a.exr", 1.0, [1.0, 0.0, 0.0], LEFT);
    let out = t.file("c.exr");
    let o = run(&["compress", &a, "--tolerance", "0.01", "-o", &out]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("subpixel masks") && err.contains("--no-subpixel"),
        "{err}"
    );
    ok(&[
        "compress",
        &a,
        "--tolerance",
        "0.01",
        "-o",
        &out,
        "-q",
        "--no-subpixel",
    ]);
}

/// (depth, coverage, flags) of every sample of the deep file at `path`, by depth (a full mask
/// may be written as no bits or as every bit: the coverage is the same).
fn masks_by_depth(path: &str) -> Vec<(u32, u64, u32)> {
    let img = read_deep(path, PartSelector::FirstDeep).unwrap();
    let meta = deepcut::subpixel::Meta::of(&img);
    let z = img.float("Z").unwrap();
    let mut v: Vec<(u32, u64, u32)> = (0..img.total_samples())
        .map(|i| (z[i].to_bits(), meta.mask(i).coverage(), meta.flags(i).0))
        .collect();
    v.sort();
    v
}

#[test]
fn commands_that_keep_samples_keep_their_masks_and_flags() {
    let t = Tmp::new("cli-subpixel-keep");
    // One pixel: a hard surface over the left half at depth 1 (id 1), a matte over the top
    // at 2 (id 2), a volumetric sample over the whole pixel at 3 (id 3).
    let top = 0xffff_ffff_0000_0000u64;
    let img = DeepImage::new(
        Window::new(0, 0, 0, 0),
        &[3],
        vec![
            Channel::float("Z", vec![1.0, 2.0, 3.0]),
            Channel::half("A", vec![1.0, 0.5, 0.25]),
            Channel::half("R", vec![1.0, 0.0, 0.25]),
            Channel::half("G", vec![0.0; 3]),
            Channel::half("B", vec![0.0; 3]),
            Channel::uint("id", vec![1, 2, 3]),
            Channel::uint(SP1, vec![LEFT as u32, top as u32, 0]),
            Channel::uint(SP2, vec![(LEFT >> 32) as u32, (top >> 32) as u32, 0]),
            Channel::uint(FLAGS, vec![0x1, 0x2, 0]),
        ],
    )
    .unwrap();
    let input = t.file("in.exr");
    write_deep(&input, &img, &WriteOptions::default()).unwrap();
    let all = masks_by_depth(&input);
    let out = |n: &str| t.file(n);
    let (crop, slice, tidy, sel, flat) = (
        out("crop.exr"),
        out("slice.exr"),
        out("tidy.exr"),
        out("sel.exr"),
        out("sel_flat.exr"),
    );
    ok(&["crop", &input, "-o", &crop, "--window", "-1,-1,1,1", "-q"]);
    assert_eq!(masks_by_depth(&crop), all, "crop");
    ok(&["slice", &input, "--near", "1.5", "-o", &slice, "-q"]);
    assert_eq!(masks_by_depth(&slice), all[1..], "slice");
    ok(&["tidy", &input, "-o", &tidy, "-q"]);
    assert_eq!(masks_by_depth(&tidy), all, "tidy");
    // The matte of id 1 (the left half's surface, cut by nothing in front of it). A deep
    // matte is a cutout, re-expressed per class of subpixels: here the left half split by the
    // matte behind's top half, the two pieces covering the left half between them.
    ok(&[
        "select", &input, "--id", "1", "-o", &flat, "--deep", &sel, "-q",
    ]);
    let picked = masks_by_depth(&sel);
    assert!(picked
        .iter()
        .all(|&(z, m, _)| z == 1f32.to_bits() && m & !LEFT == 0));
    assert_eq!(picked.iter().fold(0, |u, &(_, m, _)| u | m), LEFT, "select");
    assert_eq!(rgba(&flat), [0.5, 0.0, 0.0, 0.5]);
    for f in [&crop, &slice, &tidy, &sel] {
        let header = &read_part_headers(f).unwrap()[0];
        for name in [SP1, SP2, FLAGS] {
            let c = header.channels.iter().find(|c| c.name == name).unwrap();
            assert_eq!(c.sample_type, SampleType::Float, "{f} {name}");
        }
    }
}
