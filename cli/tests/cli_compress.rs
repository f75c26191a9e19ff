//! `deepcut compress` end to end: a fog slab written to a file shrinks within the tolerance and
//! the summary says how to read the result; bad tolerances and missing files are refused with
//! one line and the right exit code.

#[path = "../../tests/common/mod.rs"]
mod common;

use common::accumulate::{colour_names, max_error, pixel};
use common::data::data_dir;
use common::tmp::Tmp;
use common::volumes::{v, volume_image, V};
use deepcut::exr::{read_deep, write_deep, PartSelector, WriteOptions};
use deepcut::Window;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_deepcut");

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("deepcut runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Four pixels of an exponential slab cut into 100 thin samples each.
fn fog() -> deepcut::DeepImage {
    let pixels: Vec<Vec<V>> = (0..4)
        .map(|p| {
            (0..100)
                .map(|i| {
                    let z = 5.0 + i as f32 * 0.1;
                    v(z, z + 0.1, 0.01 * (p + 1) as f32, 0.005, 0.004, 0.003)
                })
                .collect()
        })
        .collect();
    volume_image(Window::new(0, 0, 1, 1), &pixels)
}

#[test]
fn a_fog_file_shrinks_within_the_tolerance() {
    let tmp = Tmp::new("cli-compress");
    let (inp, out) = (tmp.file("fog.exr"), tmp.file("small.exr"));
    let img = fog();
    write_deep(&inp, &img, &WriteOptions::default()).unwrap();
    let res = run(&[
        "compress",
        &inp,
        "-o",
        &out,
        "--tolerance",
        "1e-3",
        "--threads",
        "1",
    ]);
    let said = text(&res.stdout);
    assert!(res.status.success(), "{}", text(&res.stderr));
    assert!(said.contains("400 samples"), "{said}");
    assert!(said.contains("--model linear"), "{said}");
    assert!(said.contains("% kept"), "{said}");
    let small = read_deep(&out, PartSelector::FirstDeep).unwrap();
    assert!(small.total_samples() < 100, "{}", small.total_samples());
    let names = colour_names(&img);
    for y in 0..2 {
        for x in 0..2 {
            let err = max_error(&pixel(&img, x, y, &names), &pixel(&small, x, y, &names), 8);
            // Both evaluations are f64 closed forms of the same f32 values: 1e-12 covers
            // their different summation orders.
            assert!(err <= 1e-3 + 1e-12, "({x}, {y}): {err}");
        }
    }
    // --quiet prints nothing.
    let q = run(&["compress", &inp, "-o", &out, "--tolerance", "1e-3", "-q"]);
    assert!(q.status.success() && q.stdout.is_empty());
}

#[test]
fn bad_arguments_are_refused_with_one_line() {
    let tmp = Tmp::new("cli-compress-bad");
    let out = tmp.file("o.exr");
    for (args, code) in [
        (vec!["compress", "x.exr", "-o", &out, "--tolerance", "0"], 2),
        (
            vec!["compress", "x.exr", "-o", &out, "--tolerance", "nan"],
            2,
        ),
        (
            vec!["compress", "x.exr", "-o", &out, "--tolerance", "-1"],
            2,
        ),
        (vec!["compress", "x.exr", "-o", &out], 2),
        (vec!["compress", "x.exr", "--tolerance", "1e-3"], 2),
        (
            vec!["compress", "missing.exr", "-o", &out, "--tolerance", "1e-3"],
            1,
        ),
    ] {
        let res = run(&args);
        let err = text(&res.stderr);
        assert_eq!(res.status.code(), Some(code), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(
            err.starts_with("deepcut: ") && !err.contains("panicked"),
            "{err}"
        );
    }
}

#[test]
fn a_real_file_compresses() {
    let Some(dir) = data_dir() else { return };
    let tmp = Tmp::new("cli-compress-real");
    let inp = dir.join("openexr-images/v2/LowResLeftView/Balls.exr");
    let out = tmp.file("balls.exr");
    let res = run(&[
        "compress",
        inp.to_str().unwrap(),
        "-o",
        &out,
        "--tolerance",
        "1e-2",
    ]);
    assert!(res.status.success(), "{}", text(&res.stderr));
    let small = read_deep(&out, PartSelector::FirstDeep).unwrap();
    let orig = read_deep(&inp, PartSelector::FirstDeep).unwrap();
    assert!(small.total_samples() <= orig.total_samples());
    assert_eq!(small.window(), orig.window());
}

#[test]
fn help_names_the_tolerance_and_the_model_to_read_with() {
    let top = run(&["--help"]);
    assert!(text(&top.stdout).contains("\n  compress "));
    let h = text(&run(&["compress", "--help"]).stdout);
    assert!(h.starts_with("usage: deepcut compress"), "{h}");
    assert!(
        h.contains("--tolerance") && h.contains("--model linear"),
        "{h}"
    );
}

#[test]
fn the_compressed_file_records_its_model_for_readers() {
    let tmp = Tmp::new("cli-compress-model");
    let (inp, small, wall) = (
        tmp.file("fog.exr"),
        tmp.file("small.exr"),
        tmp.file("wall.exr"),
    );
    write_deep(&inp, &fog(), &WriteOptions::default()).unwrap();
    // An opaque wall inside the slab: cutting by it splits the compressed spans, where the
    // two models differ (a plain flatten takes whole spans and cannot tell them apart).
    let walls: Vec<Vec<V>> = (0..4)
        .map(|_| vec![v(7.05, 7.05, 1.0, 0.0, 0.0, 0.0)])
        .collect();
    let wall_image = volume_image(Window::new(0, 0, 1, 1), &walls);
    write_deep(&wall, &wall_image, &WriteOptions::default()).unwrap();
    let res = run(&["compress", &inp, "-o", &small, "--tolerance", "1e-3"]);
    assert!(res.status.success(), "{}", text(&res.stderr));
    let flat = |cmd: &str, name: &str, model: Option<&str>| {
        let out = tmp.file(name);
        let mut args = vec![cmd, &small, "-o", &out, "--float", "--threads", "1"];
        if cmd == "cutout" {
            args.extend(["--by", &wall]);
        }
        if let Some(m) = model {
            args.extend(["--model", m]);
        }
        let res = run(&args);
        assert!(res.status.success(), "{}", text(&res.stderr));
        (std::fs::read(&out).unwrap(), text(&res.stderr))
    };
    let (recorded, said) = flat("flatten", "recorded.exr", None);
    let (linear, _) = flat("flatten", "linear.exr", Some("linear"));
    assert!(said.is_empty(), "{said}");
    // Same input, model and writer: the flat files are byte for byte the same.
    assert!(recorded == linear);
    let (recorded, _) = flat("cutout", "cut-recorded.exr", None);
    let (linear, _) = flat("cutout", "cut-linear.exr", Some("linear"));
    let (exponential, warned) = flat("cutout", "cut-exponential.exr", Some("exponential"));
    assert!(recorded == linear);
    // The two models give different pixels here, so the comparisons above can fail.
    assert!(recorded != exponential);
    // An explicit model that contradicts the file wins, with one warning line.
    assert_eq!(warned.lines().count(), 1, "{warned}");
    assert!(
        warned.contains("warning") && warned.contains("records the linear volume model"),
        "{warned}"
    );
}
