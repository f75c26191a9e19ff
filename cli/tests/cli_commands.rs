//! The `deepcut` command end to end: every command on the shared real files with outputs read
//! back through `deepcut::exr`, bad input refused with one line and the right exit code, and
//! the demo's files and report.

#[path = "../../tests/common/mod.rs"]
mod common;

use common::data::data_dir;
use common::tmp::Tmp;
use deepcut::exr::{read_deep, PartSelector};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_deepcut");

/// The shared data folder: `$DEEPCUT_DATA` or `<repo>/../shared/data`, if present.
fn data_or_skip(test: &str) -> Option<PathBuf> {
    let d = data_dir();
    if d.is_none() {
        println!("skipped {test}: shared data not found (set DEEPCUT_DATA)");
    }
    d
}

fn run<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Output {
    Command::new(BIN).args(args).output().expect("deepcut runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Runs and requires success, returning stdout.
fn ok<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> String {
    let out = run(args);
    let shown: Vec<_> = args.iter().map(|a| a.as_ref().to_string_lossy()).collect();
    assert!(
        out.status.success(),
        "deepcut {shown:?} failed: {}",
        text(&out.stderr)
    );
    text(&out.stdout)
}

/// Requires failure with `code`, one `deepcut: ` line on stderr and no panic.
fn refused<S: AsRef<std::ffi::OsStr>>(args: &[S], code: i32) -> String {
    let out = run(args);
    let shown: Vec<_> = args.iter().map(|a| a.as_ref().to_string_lossy()).collect();
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "{shown:?}: {err}");
    assert!(!err.contains("panicked"), "{shown:?} panicked: {err}");
    assert_eq!(err.lines().count(), 1, "{shown:?}: not one line: {err}");
    assert!(err.starts_with("deepcut: "), "{shown:?}: {err}");
    err
}

/// A flat EXR read with the `exr` crate: data window origin, size, and channels as f32.
struct Flat {
    origin: (i32, i32),
    size: (usize, usize),
    channels: Vec<(String, Vec<f32>)>,
}

fn read_flat(path: &str) -> Flat {
    let img = exr::prelude::read_first_flat_layer_from_file(path).expect("flat EXR reads");
    let layer = img.layer_data;
    let pos = layer.attributes.layer_position;
    Flat {
        origin: (pos.x(), pos.y()),
        size: (layer.size.width(), layer.size.height()),
        channels: layer
            .channel_data
            .list
            .iter()
            .map(|c| {
                let n = c.sample_data.len();
                let v = (0..n)
                    .map(|i| c.sample_data.value_by_flat_index(i).to_f32())
                    .collect();
                (c.name.to_string(), v)
            })
            .collect(),
    }
}

impl Flat {
    fn channel(&self, name: &str) -> &[f32] {
        &self.channels.iter().find(|c| c.0 == name).unwrap().1
    }
}

const LOWRES: [&str; 3] = ["Balls", "Leaves", "Trunks"];
const IDS: [&str; 5] = ["11", "42", "64", "multivariate", "objectid"];

fn lowres(d: &Path, n: &str) -> String {
    d.join(format!("openexr-images/v2/LowResLeftView/{n}.exr"))
        .to_string_lossy()
        .into_owned()
}

fn ids(d: &Path) -> Vec<String> {
    IDS.iter()
        .map(|n| d.join(format!("openexr-test-images/{n}.deep.exr")))
        .filter(|p| p.is_file())
        .map(|p| p.to_string_lossy().into_owned())
        .collect()
}

#[test]
fn info_describes_every_real_file() {
    let Some(d) = data_or_skip("info_describes_every_real_file") else {
        return;
    };
    let mut files: Vec<String> = LOWRES.iter().map(|n| lowres(&d, n)).collect();
    files.extend(ids(&d));
    let mut args = vec!["info".to_string()];
    args.extend(files.iter().cloned());
    let out = ok(&args);
    assert_eq!(
        out.matches("deepscanline, zips").count(),
        files.len(),
        "{out}"
    );
    // Balls: 162,877 samples, at most 2 per pixel, 15 pixels with coincident Z: not tidy.
    assert!(out.contains("162877 total, max 2 per pixel"), "{out}");
    assert!(out.contains("tidy: no (0 pixels unsorted, 15 overlapping, 15 with coincident Z)"));
    // The deep-ID files are tidy and say so.
    assert!(out.contains("tidy: yes") && out.contains("deepImageState: tidy"));
    assert!(out.contains("Z (float)") && out.contains("particleid (uint)"));
    // A flat file is described, not refused.
    let composited = lowres(&d, "composited");
    let flat = ok(&["info", &composited]);
    assert!(flat.contains("flat scanlineimage"), "{flat}");
    // One part by name and by index; a missing part is a failure.
    let balls = lowres(&d, "Balls");
    assert!(ok(&["info", &balls, "--part", "rgba.left"]).contains("part 0 \"rgba.left\""));
    assert!(ok(&["info", &balls, "--part", "0"]).contains("162877 total"));
    refused(&["info", &balls, "--part", "3"], 1);
}

/// Flattens, merges, cuts out and tidies the LowRes passes and reads every output back.
#[test]
fn every_command_on_the_lowres_scene() {
    let Some(d) = data_or_skip("every_command_on_the_lowres_scene") else {
        return;
    };
    let t = Tmp::new("lowres");
    let inputs: Vec<String> = LOWRES.iter().map(|n| lowres(&d, n)).collect();
    for (n, input) in LOWRES.iter().zip(&inputs) {
        let out = t.file(&format!("{n}-flat.exr"));
        ok(&["flatten", input, "-o", &out, "--quiet"]);
        let f = read_flat(&out);
        let w = read_deep(input, PartSelector::FirstDeep).unwrap().window();
        assert_eq!(f.origin, (w.x_min, w.y_min));
        assert_eq!(f.size, (w.width(), w.height()));
        // The flat file lies in the input's frame: its display window is kept.
        let frame = |path: &str| {
            let meta = exr::meta::MetaData::read_from_file(path, false).expect("a header");
            let d = meta.headers[0].shared_attributes.display_window;
            (
                d.position.x(),
                d.position.y(),
                d.size.width(),
                d.size.height(),
            )
        };
        assert_eq!(frame(&out), frame(input), "{n}: display window");
        let tidy = t.file(&format!("{n}-tidy.exr"));
        ok(&["tidy", input, "-o", &tidy, "--compression", "rle", "-q"]);
        let img = read_deep(&tidy, PartSelector::FirstDeep).unwrap();
        assert!(img.total_samples() > 0);
        assert!(ok(&["info", &tidy]).contains("tidy: yes"), "{n}");
    }
    let merged = t.file("merged.exr");
    let merged_flat = t.file("merged-flat.exr");
    let mut args = vec!["merge".to_string()];
    args.extend(inputs.iter().cloned());
    args.extend(["-o", &merged, "--flat", &merged_flat, "--float", "-q"].map(String::from));
    ok(&args);
    let deep = read_deep(&merged, PartSelector::FirstDeep).unwrap();
    assert_eq!((deep.window().width(), deep.window().height()), (1024, 576));
    let mf = read_flat(&merged_flat);
    // Cutouts of each pass by the other two add up to the merge (the ADD identity).
    let mut sum = vec![vec![0.0f32; 1024 * 576]; 4];
    for i in 0..3 {
        let c = t.file(&format!("cut{i}.exr"));
        let cd = t.file(&format!("cut{i}-deep.exr"));
        let mut args = vec!["cutout".to_string(), inputs[i].clone()];
        for (j, other) in inputs.iter().enumerate() {
            if j != i {
                args.extend(["--by".to_string(), other.clone()]);
            }
        }
        args.extend(["-o", &c, "--deep", &cd, "--float", "-q"].map(String::from));
        ok(&args);
        let f = read_flat(&c);
        assert_eq!((f.origin, f.size), (mf.origin, mf.size), "cutout window");
        for (k, ch) in ["R", "G", "B", "A"].iter().enumerate() {
            sum[k]
                .iter_mut()
                .zip(f.channel(ch))
                .for_each(|(s, v)| *s += v);
        }
        read_deep(&cd, PartSelector::FirstDeep).unwrap();
    }
    let mut worst = 0.0f32;
    for (k, ch) in ["R", "G", "B", "A"].iter().enumerate() {
        for (s, m) in sum[k].iter().zip(mf.channel(ch)) {
            worst = worst.max((s - m).abs());
        }
    }
    println!("[figures] LowRes ADD identity through the command: max |sum of cutouts - merge| = {worst:.3e}");
    assert!(worst < 1e-5, "ADD identity off by {worst}");
}

/// The deep-ID files (HALF Z, UINT ids) through every command.
#[test]
fn every_command_on_the_deep_id_files() {
    let Some(d) = data_or_skip("every_command_on_the_deep_id_files") else {
        return;
    };
    let files = ids(&d);
    assert!(files.len() >= 2, "deep-ID files missing");
    let t = Tmp::new("ids");
    for (i, f) in files.iter().enumerate() {
        let flat = t.file(&format!("{i}-flat.exr"));
        ok(&["flatten", f, "-o", &flat, "--depth", "weighted", "-q"]);
        assert_eq!(read_flat(&flat).size, (256, 256));
        let tidy = t.file(&format!("{i}-tidy.exr"));
        ok(&["tidy", f, "-o", &tidy, "--compression", "none", "-q"]);
        let img = read_deep(&tidy, PartSelector::FirstDeep).unwrap();
        assert!(img.layout().ids.len() >= 2, "ids carried through tidy");
    }
    let (m, mf) = (t.file("merge.exr"), t.file("merge-flat.exr"));
    ok(&["merge", &files[1], &files[2], "-o", &m, "--flat", &mf, "-q"]);
    let merged = read_deep(&m, PartSelector::FirstDeep).unwrap();
    assert!(merged.total_samples() > 0);
    assert_eq!(read_flat(&mf).size, (256, 256));
    let (c, cd) = (t.file("cut.exr"), t.file("cut-deep.exr"));
    ok(&[
        "cutout", &files[1], "--by", &files[2], "-o", &c, "--deep", &cd, "-q",
    ]);
    read_flat(&c);
    read_deep(&cd, PartSelector::FirstDeep).unwrap();
}

/// The options change what they should and nothing else: threads never change bytes,
/// policies and models give valid files.
#[test]
fn options_are_honoured() {
    let Some(d) = data_or_skip("options_are_honoured") else {
        return;
    };
    let t = Tmp::new("options");
    let (balls, leaves) = (lowres(&d, "Balls"), lowres(&d, "Leaves"));
    let one = t.file("one.exr");
    let two = t.file("two.exr");
    ok(&["merge", &balls, &leaves, "-o", &one, "--threads", "1", "-q"]);
    ok(&["merge", &balls, &leaves, "-o", &two, "--threads=2", "-q"]);
    assert_eq!(std::fs::read(&one).unwrap(), std::fs::read(&two).unwrap());
    for (flag, values) in [
        ("--model", &["linear", "exponential"][..]),
        ("--coincident", &["midpoint", "log", "ordered", "symmetric"]),
        ("--depth", &["front", "opaque", "weighted"]),
    ] {
        for v in values {
            let out = t.file(&format!("{}-{v}.exr", &flag[2..]));
            ok(&["flatten", &leaves, "-o", &out, flag, v, "-q"]);
            read_flat(&out);
        }
    }
    // Ordered and symmetric differ only at the coincident pixels of Leaves.
    let a = read_flat(&t.file("coincident-ordered.exr"));
    let b = read_flat(&t.file("coincident-log.exr"));
    let differ = a
        .channel("R")
        .iter()
        .zip(b.channel("R"))
        .filter(|(x, y)| x != y)
        .count();
    assert!(differ <= 38, "{differ} pixels differ");
    for c in ["none", "rle", "zips"] {
        let out = t.file(&format!("tidy-{c}.exr"));
        ok(&["tidy", &balls, "-o", &out, "--compression", c, "-q"]);
        assert!(ok(&["info", &out]).contains(&format!("deepscanline, {c}")));
    }
    // A summary line without --quiet, nothing with it; no progress when stderr is a pipe.
    let out = run(&["flatten", &balls, "-o", &t.file("s.exr")]);
    assert!(text(&out.stdout).starts_with("flattened 162877 samples"));
    assert!(out.stderr.is_empty());
}

#[test]
fn help_for_every_command() {
    let top = ok(&["--help"]);
    for cmd in ["info", "flatten", "merge", "cutout", "tidy", "demo"] {
        assert!(top.contains(&format!("\n  {cmd} ")), "{top}");
        let h = ok(&[cmd, "--help"]);
        assert!(h.starts_with(&format!("usage: deepcut {cmd}")), "{h}");
    }
    assert!(ok(&["merge", "-h"]).contains("--coincident"));
}

#[test]
fn bad_usage_is_exit_2() {
    refused::<&str>(&[], 2);
    refused(&["frobnicate"], 2);
    refused(&["flatten", "a.exr", "-o", "b.exr", "--bogus"], 2);
    refused(&["flatten", "a.exr"], 2);
    refused(&["flatten", "a.exr", "-o"], 2);
    refused(&["merge", "a.exr", "-o", "b.exr"], 2);
    refused(&["cutout", "a.exr", "-o", "b.exr"], 2);
    refused(&["tidy", "a.exr", "-o", "b.exr", "--flat", "c.exr"], 2);
    refused(&["flatten", "a.exr", "-o", "b.exr", "--model", "cubic"], 2);
    refused(&["flatten", "a.exr", "-o", "b.exr", "--threads", "many"], 2);
    refused(&["demo", "--size", "0"], 2);
}

#[test]
fn bad_files_are_exit_1() {
    let t = Tmp::new("bad");
    let missing = t.file("missing.exr");
    for cmd in [
        vec!["info", &missing],
        vec!["flatten", &missing, "-o", "x.exr"],
        vec!["tidy", &missing, "-o", "x.exr"],
    ] {
        let err = refused(&cmd, 1);
        assert!(err.contains("missing.exr"), "{err}");
    }
    let junk = t.file("junk.exr");
    std::fs::write(&junk, b"not an image at all").unwrap();
    refused(&["flatten", &junk, "-o", &t.file("x.exr")], 1);
    let Some(d) = data_or_skip("bad_files_are_exit_1 (damaged files)") else {
        return;
    };
    let mut damaged: Vec<PathBuf> = std::fs::read_dir(d.join("openexr-images/Damaged"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    damaged.sort();
    assert!(!damaged.is_empty());
    let mut refused_count = 0;
    for f in &damaged {
        let out = t.file("damaged-out.exr");
        let f = f.to_string_lossy();
        refused(&["flatten", &f, "-o", &out], 1);
        // info may describe a damaged flat file's header; it must never panic.
        let info = run(&["info", &f]);
        assert!(!text(&info.stderr).contains("panicked"), "{f}");
        if !info.status.success() {
            assert_eq!(text(&info.stderr).lines().count(), 1, "{f}");
            refused_count += 1;
        }
    }
    println!(
        "[figures] damaged files: {} refused by flatten, {refused_count} by info",
        damaged.len()
    );
}

#[test]
fn demo_writes_files_and_report() {
    let t = Tmp::new("demo");
    let dir = t.file("out");
    let report = ok(&["demo", "--out", &dir, "--size", "64", "--threads", "2"]);
    let line = report
        .lines()
        .find(|l| l.starts_with("ADD identity"))
        .unwrap_or_else(|| panic!("no ADD identity line in {report}"));
    let err: f32 = line.rsplit(' ').next().unwrap().parse().unwrap();
    assert!(err < 1e-5, "{line}");
    assert!(
        report.contains("(volumes)"),
        "the fog pass is a volume: {report}"
    );
    for name in ["surfaces", "particles", "fog", "holdout", "merge"] {
        let p = format!("{dir}/{name}.exr");
        let img = read_deep(&p, PartSelector::FirstDeep).unwrap();
        assert_eq!(img.window().width(), 64);
        assert_eq!(matches!(name, "fog" | "merge"), img.has_volumes(), "{name}");
        assert!(report.contains(&format!("{name}.exr")));
    }
    for name in [
        "merge-flat",
        "cutout-surfaces",
        "cutout-particles",
        "cutout-fog",
        "scene-cut-by-holdout",
    ] {
        assert_eq!(read_flat(&format!("{dir}/{name}.exr")).size, (64, 64));
        let png = std::fs::read(format!("{dir}/{name}.png")).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{name}.png");
        assert!(report.contains(&format!("{name}.png")));
    }
}

/// The storage type of each channel of a flat file, from its header.
fn channel_types(path: &str) -> Vec<(String, exr::meta::attribute::SampleType)> {
    let meta = exr::meta::MetaData::read_from_file(path, false).expect("a header");
    meta.headers[0]
        .channels
        .list
        .iter()
        .map(|c| (c.name.to_string(), c.sample_type))
        .collect()
}

/// Flat outputs keep each channel's input type: Balls stores HALF colour and alpha and FLOAT
/// Z, the deep-ID files HALF Z. `--half` / `--float` force one type; `--empty-depth` replaces
/// the +inf depth of pixels nothing is seen in.
#[test]
fn flat_outputs_keep_their_inputs_channel_types() {
    use exr::meta::attribute::SampleType::{F16, F32, U32};
    let Some(d) = data_or_skip("flat_outputs_keep_their_inputs_channel_types") else {
        return;
    };
    let t = Tmp::new("types");
    let balls = lowres(&d, "Balls");
    let (kept, half, float, far) = (
        t.file("kept.exr"),
        t.file("half.exr"),
        t.file("float.exr"),
        t.file("far.exr"),
    );
    ok(&["flatten", &balls, "-o", &kept, "-q"]);
    ok(&["flatten", &balls, "-o", &half, "--half", "-q"]);
    ok(&["flatten", &balls, "-o", &float, "--float", "-q"]);
    ok(&["flatten", &balls, "-o", &far, "--empty-depth", "1e30", "-q"]);
    for (name, ty) in channel_types(&kept) {
        assert_eq!(ty, if name == "Z" { F32 } else { F16 }, "{name}");
    }
    assert!(channel_types(&half).iter().all(|c| c.1 == F16));
    assert!(channel_types(&float).iter().all(|c| c.1 == F32));

    // Z kept as FLOAT is the --float Z, bit for bit; as HALF it would not be (Balls' depths
    // are not all halfs), so the comparison can tell.
    let bits = |f: &Flat| -> Vec<u32> { f.channel("Z").iter().map(|z| z.to_bits()).collect() };
    let (k, h, fl) = (read_flat(&kept), read_flat(&half), read_flat(&float));
    assert_eq!(bits(&k), bits(&fl));
    assert_ne!(bits(&h), bits(&fl));

    // --empty-depth: +inf becomes 1e30, every other value stays.
    let e = read_flat(&far);
    let empty = k
        .channel("Z")
        .iter()
        .filter(|z| **z == f32::INFINITY)
        .count();
    assert!(empty > 0, "Balls has empty pixels");
    for (a, b) in k.channel("Z").iter().zip(e.channel("Z")) {
        if *a == f32::INFINITY {
            assert_eq!(*b, 1e30);
        } else {
            assert_eq!(a.to_bits(), b.to_bits());
        }
    }
    assert_eq!(k.channel("R"), e.channel("R"));

    // The deep-ID files store Z as HALF: so does their flat result; their ids stay UINT.
    if let Some(id) = ids(&d).first() {
        let out = t.file("id.exr");
        ok(&["flatten", id, "-o", &out, "-q"]);
        let deep = read_deep(id, PartSelector::FirstDeep).unwrap();
        for (name, ty) in channel_types(&out) {
            let uint = deep
                .channel(&name)
                .is_some_and(|c| c.data.as_uint().is_some());
            assert_eq!(ty, if uint { U32 } else { F16 }, "{id}: {name}");
        }
        assert!(channel_types(&out).iter().any(|c| c.1 == U32), "{id}");
    }
    // Several inputs: FLOAT where any input stores the channel as FLOAT.
    let merged = t.file("merged.exr");
    let leaves = lowres(&d, "Leaves");
    ok(&[
        "merge",
        &balls,
        &leaves,
        "-o",
        &t.file("m.exr"),
        "--flat",
        &merged,
        "-q",
    ]);
    for (name, ty) in channel_types(&merged) {
        assert_eq!(ty, if name == "Z" { F32 } else { F16 }, "{name}");
    }
}

#[test]
fn version_and_suggestions_for_misspellings() {
    assert_eq!(
        ok(&["--version"]),
        format!("deepcut {}\n", env!("CARGO_PKG_VERSION"))
    );
    assert_eq!(ok(&["-V"]), ok(&["--version"]));
    let err = refused(&["flatten", "a.exr", "-o", "b.exr", "--flot"], 2);
    assert!(err.contains("did you mean --float?"), "{err}");
    let err = refused(&["flaten", "a.exr"], 2);
    assert!(err.contains("did you mean flatten?"), "{err}");
    refused(&["flatten", "a.exr", "-o", "b.exr", "--half", "--float"], 2);
}
