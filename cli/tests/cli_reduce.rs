//! `deepcut reduce` end to end: a small file whose sample counts and errors are worked out by
//! hand goes through cull, drop and consolidate in that order; culling real files at 1 leaves
//! their flattened image bit for bit the same; bad settings are refused with one line.

#[path = "../../tests/common/mod.rs"]
mod common;

use common::data::data_dir;
use common::tmp::Tmp;
use common::{image, pixel, s, samples_of};
use deepcut::exr::{read_deep, read_headers, write_deep, Compression, PartSelector, WriteOptions};
use deepcut::Window;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_deepcut");

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("deepcut runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Runs and requires success, returning stdout.
fn ok(args: &[&str]) -> String {
    let out = run(args);
    assert!(
        out.status.success(),
        "deepcut {args:?} failed: {}",
        text(&out.stderr)
    );
    text(&out.stdout)
}

/// The line of the summary that starts with `step`.
fn line<'a>(said: &'a str, step: &str) -> &'a str {
    said.lines()
        .find(|l| l.starts_with(step))
        .unwrap_or_else(|| panic!("no {step:?} line in {said}"))
}

/// The number printed after "max error " on `line`.
fn max_error(line: &str) -> f64 {
    let (_, rest) = line.split_once("max error ").expect("an error figure");
    rest.split_whitespace().next().unwrap().parse().unwrap()
}

/// Three pixels, one for each step:
/// - (0, 0): an opaque point in front of two others; culling at 1 keeps it alone, and the flat
///   pixel does not change (the others are seen through a transmittance of exactly 0).
/// - (1, 0): a colourless point of alpha 1e-4 in front of one of alpha 0.5 and colour 0.25;
///   dropping below 1e-3 removes it, changing the flat alpha by 0.5 · 1e-4 (the transmittance
///   behind it) and the colour by 1e-4 · 0.25.
/// - (2, 0): two points 0.001 apart, each of alpha 0.5 and colour 0.25; consolidating within
///   0.01 makes one point at the front: alpha 0.5 + 0.5 · 0.5 = 0.75, colour
///   0.25 + 0.5 · 0.25 = 0.375.
///
/// No step touches another's pixel: (0, 0) and (2, 0) have no alpha below 1e-3, (1, 0) and
/// (2, 0) never reach alpha 1, and only (2, 0) has points closer than 0.01.
fn three_steps() -> deepcut::DeepImage {
    image(
        Window::new(0, 0, 2, 0),
        &[
            vec![
                s(1.0, 1.0, 0.5, 0.25, 0.125),
                s(2.0, 0.5, 0.25, 0.25, 0.25),
                s(3.0, 0.5, 0.25, 0.25, 0.25),
            ],
            vec![s(1.0, 1e-4, 0.0, 0.0, 0.0), s(2.0, 0.5, 0.25, 0.25, 0.25)],
            vec![
                s(5.0, 0.5, 0.25, 0.25, 0.25),
                s(5.001, 0.5, 0.25, 0.25, 0.25),
            ],
        ],
    )
}

#[test]
fn each_step_removes_the_samples_worked_out_by_hand() {
    let tmp = Tmp::new("cli-reduce");
    let (inp, out) = (tmp.file("in.exr"), tmp.file("out.exr"));
    write_deep(&inp, &three_steps(), &WriteOptions::default()).unwrap();
    let said = ok(&[
        "reduce",
        &inp,
        "-o",
        &out,
        "--cull",
        "1",
        "--drop",
        "1e-3",
        "--consolidate",
        "0.01",
        "--threads",
        "1",
    ]);
    let cull = line(&said, "cull 1:");
    let drop = line(&said, "drop 0.001:");
    let consolidate = line(&said, "consolidate 0.01:1:");
    let total = line(&said, "total:");
    assert!(cull.contains("7 -> 5 samples (71.4% kept)"), "{said}");
    assert!(drop.contains("5 -> 4 samples (80.0% kept)"), "{said}");
    assert!(
        consolidate.contains("4 -> 3 samples (75.0% kept)"),
        "{said}"
    );
    assert!(total.contains("7 -> 3 samples (42.9% kept)"), "{said}");
    assert!(
        said.contains("largest change of a flattened pixel"),
        "{said}"
    );
    // Behind an opaque point the transmittance is exactly 0: nothing changes.
    assert_eq!(max_error(cull), 0.0, "{said}");
    // The alpha change 0.5 · α (α = 1e-4 as stored in f32) is the largest of the pixel's and
    // is what drop reports exactly; the summary prints four significant digits.
    let dropped = 0.5 * f64::from(1e-4f32);
    assert!(
        (max_error(drop) - dropped).abs() <= 5e-4 * dropped,
        "{said}"
    );
    // 0.75 and 0.375 are exact in f32, so storing the composite changes nothing; any bound on
    // that storage is at most half an ulp of 1 (2^-24) for values below 1.
    let stored = max_error(consolidate);
    assert!((0.0..=2f64.powi(-24)).contains(&stored), "{said}");
    // The steps change the image in turn: the total is their sum.
    let sum = max_error(cull) + max_error(drop) + stored;
    assert!((max_error(total) - sum).abs() <= 5e-4 * sum, "{said}");

    let small = read_deep(&out, PartSelector::FirstDeep).unwrap();
    assert_eq!(small.total_samples(), 3);
    assert_eq!(samples_of(&small, "Z", 0, 0), [1.0]);
    assert_eq!(samples_of(&small, "A", 0, 0), [1.0]);
    assert_eq!(samples_of(&small, "Z", 1, 0), [2.0]);
    assert_eq!(samples_of(&small, "A", 1, 0), [0.5]);
    assert_eq!(samples_of(&small, "Z", 2, 0), [5.0]);
    assert_eq!(samples_of(&small, "A", 2, 0), [0.75]);
    assert_eq!(samples_of(&small, "R", 2, 0), [0.375]);
}

/// Two points of alpha 6e-4, 0.001 apart: dropped below 1e-3 both go; consolidated first they
/// would make one point of alpha 1.2e-3, which dropping keeps.
#[test]
fn the_steps_run_in_their_fixed_order_whatever_the_command_line_says() {
    let tmp = Tmp::new("cli-reduce-order");
    let (inp, out) = (tmp.file("in.exr"), tmp.file("out.exr"));
    let faint = pixel(&[s(1.0, 6e-4, 0.0, 0.0, 0.0), s(1.001, 6e-4, 0.0, 0.0, 0.0)]);
    write_deep(&inp, &faint, &WriteOptions::default()).unwrap();
    let said = ok(&[
        "reduce",
        &inp,
        "-o",
        &out,
        "--consolidate",
        "0.01",
        "--drop",
        "1e-3",
    ]);
    let order: Vec<&str> = said
        .lines()
        .filter_map(|l| l.split(':').next())
        .filter(|w| w.starts_with("drop") || w.starts_with("consolidate") || *w == "cull")
        .collect();
    assert_eq!(order, ["drop 0.001", "consolidate 0.01"], "{said}");
    assert!(line(&said, "drop").contains("2 -> 0 samples"), "{said}");
    let small = read_deep(&out, PartSelector::FirstDeep).unwrap();
    assert_eq!(small.total_samples(), 0);
}

#[test]
fn the_common_options_are_honoured() {
    let tmp = Tmp::new("cli-reduce-options");
    let (inp, out) = (tmp.file("in.exr"), tmp.file("out.exr"));
    write_deep(&inp, &three_steps(), &WriteOptions::default()).unwrap();
    let quiet = run(&[
        "reduce",
        &inp,
        "-o",
        &out,
        "--cull",
        "1",
        "--model",
        "linear",
        "--coincident",
        "ordered",
        "--part",
        "0",
        "--compression",
        "none",
        "--sanitise",
        "--threads",
        "2",
        "-q",
    ]);
    assert!(quiet.status.success(), "{}", text(&quiet.stderr));
    assert!(quiet.stdout.is_empty() && quiet.stderr.is_empty());
    let headers = read_headers(&std::fs::read(&out).unwrap()).unwrap();
    assert_eq!(headers[0].compression, Compression::None);
    assert_eq!(
        read_deep(&out, PartSelector::FirstDeep)
            .unwrap()
            .total_samples(),
        5
    );
    // A part that is not there is a failure of the run, not of the command line.
    let res = run(&["reduce", &inp, "-o", &out, "--cull", "1", "--part", "3"]);
    assert_eq!(res.status.code(), Some(1), "{}", text(&res.stderr));
}

#[test]
fn bad_settings_are_refused_with_one_line() {
    let tmp = Tmp::new("cli-reduce-bad");
    let out = tmp.file("o.exr");
    let bad = |extra: &[&str], code: i32, mentions: &str| {
        let mut args = vec!["reduce", "x.exr", "-o", &out];
        args.extend_from_slice(extra);
        let res = run(&args);
        let err = text(&res.stderr);
        assert_eq!(res.status.code(), Some(code), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(
            err.starts_with("deepcut: ") && !err.contains("panicked"),
            "{err}"
        );
        assert!(err.contains(mentions), "{args:?}: {err}");
    };
    bad(&[], 2, "at least one of --cull, --drop, --consolidate");
    for v in ["nan", "-0.1", "1.5", "inf", "half"] {
        bad(&["--cull", v], 2, "--cull");
        bad(&["--drop", v], 2, "--drop");
    }
    for v in [
        "nan",
        "-1",
        "0.1:",
        ":0.5",
        "0.1:2",
        "0.1:nan",
        "0.1:0.2:0.3",
        "near",
    ] {
        bad(&["--consolidate", v], 2, "--consolidate");
    }
    bad(&["--cull"], 2, "needs a value");
    bad(&["--cull", "1", "--depth", "front"], 2, "does not apply");
    bad(&["--cull", "1", "--tolerance", "1e-3"], 2, "does not apply");
    bad(&["--cull", "1", "y.exr"], 2, "one input file");
    bad(&["--cull", "1"], 1, "x.exr");
    let res = run(&["reduce", "x.exr", "--cull", "1"]);
    assert_eq!(res.status.code(), Some(2));
    assert!(text(&res.stderr).contains("-o OUT.exr is required"));
}

/// Flattens `deep` to a FLOAT flat file and returns its channels' bits by name.
fn flat_bits(deep: &str, flat: &str) -> Vec<(String, Vec<u32>)> {
    ok(&["flatten", deep, "-o", flat, "--float", "-q"]);
    let img = exr::prelude::read_first_flat_layer_from_file(flat).expect("flat EXR reads");
    img.layer_data
        .channel_data
        .list
        .iter()
        .map(|c| {
            let bits = (0..c.sample_data.len())
                .map(|i| c.sample_data.value_by_flat_index(i).to_f32().to_bits())
                .collect();
            (c.name.to_string(), bits)
        })
        .collect()
}

/// Culls `inp` at 1, requires the flattened image to be the same bits, and returns the summary.
fn cull_keeps_the_flat_image(tmp: &Tmp, inp: &str, tag: &str) -> String {
    let out = tmp.file(&format!("{tag}-culled.exr"));
    let said = ok(&["reduce", inp, "-o", &out, "--cull", "1"]);
    assert_eq!(max_error(line(&said, "cull 1:")), 0.0, "{said}");
    let before = flat_bits(inp, &tmp.file(&format!("{tag}-flat.exr")));
    let after = flat_bits(&out, &tmp.file(&format!("{tag}-culled-flat.exr")));
    assert_eq!(before.len(), after.len());
    for ((name, a), (name_b, b)) in before.iter().zip(&after) {
        assert_eq!(name, name_b);
        let differ = a.iter().zip(b).filter(|(x, y)| x != y).count();
        assert_eq!(differ, 0, "{tag}: {name} differs in {differ} pixels");
    }
    said
}

#[test]
fn culling_real_files_at_1_leaves_their_flat_image_unchanged() {
    let Some(dir) = data_dir() else { return };
    let tmp = Tmp::new("cli-reduce-real");
    let lowres = |n: &str| {
        dir.join(format!("openexr-images/v2/LowResLeftView/{n}.exr"))
            .to_string_lossy()
            .into_owned()
    };
    // Balls alone hides nothing entirely (at most two samples a pixel, none behind an opaque
    // one), so every sample stays.
    let said = cull_keeps_the_flat_image(&tmp, &lowres("Balls"), "balls");
    assert!(line(&said, "cull 1:").contains("(100.0% kept)"), "{said}");
    // Merged, the balls, leaves and trunks hide each other: culling removes samples, and the
    // flat image still does not change.
    let merged = tmp.file("merged.exr");
    ok(&[
        "merge",
        &lowres("Balls"),
        &lowres("Leaves"),
        &lowres("Trunks"),
        "-o",
        &merged,
        "-q",
    ]);
    let said = cull_keeps_the_flat_image(&tmp, &merged, "merged");
    let cull = line(&said, "cull 1:");
    let (counts, _) = cull.split_once(" samples").unwrap();
    let n: Vec<u64> = counts
        .trim_start_matches("cull 1: ")
        .split(" -> ")
        .map(|x| x.parse().unwrap())
        .collect();
    assert!(n[1] < n[0], "{said}");
    println!("[figures] merged LowRes scene, cull 1: {cull}");
}

#[test]
fn help_names_the_steps_and_their_order() {
    assert!(text(&run(&["--help"]).stdout).contains("\n  reduce "));
    let h = text(&run(&["reduce", "--help"]).stdout);
    assert!(h.starts_with("usage: deepcut reduce"), "{h}");
    for o in [
        "--cull",
        "--drop",
        "--consolidate <DZ[:DA]>",
        "in this order",
    ] {
        assert!(h.contains(o), "{h}");
    }
}
