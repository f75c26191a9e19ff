//! The command as compositors and pipeline scripts use it: help generated from the options
//! and true, completions and a man page, the spellings kept; resize lined up with plates as
//! oiiotool --resize, its sample growth reported and compressed by default; select --id
//! matching nothing refused; merge --tolerance for inputs of different models; compress
//! that grows warns; -v stage times; the share done and time left on a terminal.

#[path = "../../tests/common/mod.rs"]
mod common;

use common::data::data_dir;
use common::tmp::Tmp;
use common::{image, s};
use deepcut::exr::{read_deep_part, write_deep, PartSelector, WriteOptions};
use deepcut::files::{self, FileOptions, ResizeTo};
use deepcut::ops::Filter;
use deepcut::Window;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_deepcut");

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("deepcut runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn ok(args: &[&str]) -> String {
    let out = run(args);
    assert!(out.status.success(), "{args:?}: {}", text(&out.stderr));
    text(&out.stdout)
}

fn balls() -> Option<String> {
    let d = data_dir()?;
    Some(
        d.join("openexr-images/v2/LowResLeftView/Balls.exr")
            .to_string_lossy()
            .into_owned(),
    )
}

/// The help says what is so: --tolerance is required of compress only, every option that
/// names a file is listed, `ordered` is what oiiotool and Nuke compute.
#[test]
fn help_is_generated_from_the_options_and_true() {
    for cmd in ["resize", "shadow"] {
        let h = ok(&[cmd, "--help"]);
        assert!(!h.contains("(required)"), "{cmd}: {h}");
        let usage = h.lines().next().unwrap();
        assert!(
            !usage.contains("--tolerance"),
            "{cmd} does not need it: {usage}"
        );
    }
    let usage = ok(&["compress", "--help"]);
    assert!(
        usage.lines().next().unwrap().contains("--tolerance <T>"),
        "{usage}"
    );
    let merge = ok(&["merge", "--help"]);
    assert!(merge.contains("-o <OUT.exr>") && merge.contains("--flat <FLAT.exr>"));
    let cutout = ok(&["cutout", "--help"]);
    for o in ["-o <OUT.exr>", "--by <HOLDOUT.exr>", "--deep <DEEP.exr>"] {
        assert!(cutout.contains(o), "{o}: {cutout}");
    }
    let h = ok(&["flatten", "--help"]);
    assert!(
        h.contains("ordered") && h.contains("what oiiotool and Nuke compute"),
        "{h}"
    );
    // The old spellings and aliases.
    let t = Tmp::new("conv-aliases");
    let input = t.file("in.exr");
    let img = image(Window::new(0, 0, 0, 0), &[vec![s(1.0, 0.5, 0.5, 0.0, 0.0)]]);
    write_deep(&input, &img, &WriteOptions::default()).unwrap();
    let out = t.file("out.exr");
    assert!(ok(&["tidy", &input, "--output", &out, "--sanitize", "-q"]).is_empty());
    let equals = format!("--output={out}");
    assert!(ok(&["tidy", &input, &equals, "-q"]).is_empty());
    ok(&[
        "flatten",
        &input,
        "-o",
        &t.file("f.exr"),
        "--sanitise",
        "--quiet",
    ]);
}

/// Completion scripts and manual pages, from the same definitions.
#[test]
fn completions_and_a_man_page() {
    let bash = ok(&["completions", "bash"]);
    assert!(
        bash.contains("deepcut") && bash.contains("--flat-compression"),
        "bash"
    );
    assert!(bash.contains("merge") && bash.contains("--frames"));
    let zsh = ok(&["completions", "zsh"]);
    assert!(zsh.contains("cutout") && zsh.contains("--by"), "zsh");
    let fish = ok(&["completions", "fish"]);
    assert!(fish.contains("cutout") && fish.contains("-l by"), "fish");
    let page = ok(&["man"]);
    assert!(page.starts_with(".ie") || page.contains(".TH"), "{page}");
    assert!(page.contains("deepcut") && page.contains("merge"));
    let merge = ok(&["man", "merge"]);
    assert!(
        merge.contains("deepcut\\-merge") && merge.contains("\\-\\-flat"),
        "{merge}"
    );
    let bad = run(&["man", "frobnicate"]);
    assert_eq!(bad.status.code(), Some(2));
    let bad = run(&["completions", "tcsh"]);
    assert_eq!(bad.status.code(), Some(2));
}

/// oiiotool --resize's windows: the display window scaled (its origin kept), the data
/// window's origin scaled and rounded down, its size scaled and rounded up. Figures checked
/// against oiiotool 2.4 and 3.2 on flattened Balls; compared with the installed oiiotool when
/// there is one.
#[test]
fn resize_lines_up_with_plates_as_oiiotool_does() {
    let Some(balls) = balls() else { return };
    let t = Tmp::new("conv-resize-frame");
    // (argument, deepcut's options, display size, data origin, data size)
    type Case<'a> = (
        &'a str,
        &'a [&'a str],
        (usize, usize),
        (i32, i32),
        (usize, usize),
    );
    let cases: [Case; 4] = [
        ("50%", &["--scale", "0.5"], (512, 288), (65, 85), (382, 203)),
        (
            "0.37",
            &["--scale", "0.37"],
            (379, 213),
            (48, 62),
            (283, 151),
        ),
        (
            "300x200",
            &["--width", "300", "--height", "200"],
            (300, 200),
            (38, 59),
            (224, 141),
        ),
        (
            "777x333",
            &["--width", "777", "--height", "333"],
            (777, 333),
            (99, 98),
            (580, 235),
        ),
    ];
    let flat = t.file("flat.exr");
    let oiio = Command::new("oiiotool").arg("--version").output().is_ok();
    if oiio {
        ok(&["flatten", &balls, "-o", &flat, "-q"]);
    }
    for (arg, opts, display, origin, size) in cases {
        let out = t.file("r.exr");
        let mut args = vec!["resize", &balls, "-o", &out, "-q"];
        args.extend_from_slice(opts);
        ok(&args);
        let part = read_deep_part(&out, PartSelector::FirstDeep).unwrap();
        let h = part.header();
        let d = h.data_window;
        assert_eq!(
            (h.display_window.width(), h.display_window.height()),
            display,
            "{arg}"
        );
        assert_eq!(
            (h.display_window.x_min, h.display_window.y_min),
            (0, 0),
            "{arg}"
        );
        assert_eq!((d.x_min, d.y_min), origin, "{arg}");
        assert_eq!((d.width(), d.height()), size, "{arg}");
        if oiio {
            let theirs = t.file("theirs.exr");
            let status = Command::new("oiiotool")
                .args([&flat, "--resize", arg, "-o", &theirs])
                .status()
                .unwrap();
            assert!(status.success());
            let info = text(
                &Command::new("oiiotool")
                    .args(["--info", "-v", &theirs])
                    .output()
                    .unwrap()
                    .stdout,
            );
            assert!(
                info.contains(&format!(
                    "pixel data origin: x={}, y={}",
                    origin.0, origin.1
                )),
                "{arg}: {info}"
            );
            assert!(
                info.contains(&format!("full/display size: {} x {}", display.0, display.1)),
                "{arg}"
            );
            assert!(
                info.contains(&format!("{:>4} x {:>4}", size.0, size.1)),
                "{arg}: {info}"
            );
        }
    }
}

/// A wide filter multiplies the samples: the command says by how much, and by default
/// compresses the result within 1e-3 (the file call with that tolerance, byte for byte);
/// --tolerance 0 keeps it exact (the file call without one).
#[test]
fn resize_reports_the_growth_and_compresses_it_by_default() {
    let Some(balls) = balls() else { return };
    let t = Tmp::new("conv-resize-growth");
    let (cli, lib) = (t.file("cli.exr"), t.file("lib.exr"));
    let fo = FileOptions::default();
    let said = ok(&[
        "resize", &balls, "-o", &cli, "--scale", "0.5", "--filter", "gaussian",
    ]);
    let r = files::resize(
        &balls,
        ResizeTo::Scale(0.5),
        Filter::Gaussian,
        Some(1e-3),
        &lib,
        &fo,
        &mut files::quiet(),
    )
    .unwrap();
    assert!(std::fs::read(&cli).unwrap() == std::fs::read(&lib).unwrap());
    let times = r.resized_samples as f64 / r.input.2 as f64;
    assert!(times > 8.0, "{times}");
    assert!(
        said.contains(&format!(
            "the filter made {} samples, {times:.2} times the input's",
            r.resized_samples
        )),
        "{said}"
    );
    assert!(said.contains(&format!(
        "compressed from {} to {}",
        r.resized_samples, r.output.2
    )));
    assert!(r.output.2 < r.resized_samples);
    let exact = ok(&[
        "resize",
        &balls,
        "-o",
        &cli,
        "--scale",
        "0.5",
        "--filter",
        "gaussian",
        "--tolerance",
        "0",
    ]);
    assert!(exact.contains("not compressed (--tolerance 0)"), "{exact}");
    let r = files::resize(
        &balls,
        ResizeTo::Scale(0.5),
        Filter::Gaussian,
        None,
        &lib,
        &fo,
        &mut files::quiet(),
    )
    .unwrap();
    assert!(std::fs::read(&cli).unwrap() == std::fs::read(&lib).unwrap());
    assert_eq!(r.output.2, r.resized_samples);
}

/// An --id that no sample has is an error, as a --name that no object matches; names count
/// distinct ids.
#[test]
fn select_ids_that_match_nothing_are_refused() {
    let Some(d) = data_dir() else { return };
    let input = d
        .join("openexr-test-images/objectid.deep.exr")
        .to_string_lossy()
        .into_owned();
    let t = Tmp::new("conv-select");
    let out = t.file("m.exr");
    let res = run(&["select", &input, "--id", "5", "-o", &out]);
    let err = text(&res.stderr);
    assert_eq!(res.status.code(), Some(1), "{err}");
    assert!(err.contains("no sample has id 5 (channel id)"), "{err}");
    assert!(!t.0.join("m.exr").exists(), "nothing written");
    let res = run(&[
        "select",
        &input,
        "--id",
        "3182339638",
        "--id",
        "7-9",
        "-o",
        &out,
    ]);
    assert!(
        text(&res.stderr).contains("no sample has an id in 7-9"),
        "{}",
        text(&res.stderr)
    );
    let said = ok(&["select", &input, "--name", "blob/*", "-o", &out]);
    assert!(said.contains("(19 named in the manifest)"), "{said}");
}

/// Inputs recording different models: the note names the tolerance, which merge takes.
#[test]
fn merge_takes_the_tolerance_the_mixed_model_note_names() {
    let t = Tmp::new("conv-mixed");
    let fog = t.file("fog.exr");
    let lin = t.file("lin.exr");
    ok(&[
        "demo",
        "--out",
        &t.file("demo"),
        "--size",
        "8",
        "--threads",
        "1",
    ]);
    std::fs::copy(t.file("demo/fog.exr"), &fog).unwrap();
    ok(&["compress", &fog, "-o", &lin, "--tolerance", "0.01", "-q"]);
    let out = t.file("m.exr");
    let res = run(&["merge", &fog, &lin, "-o", &out, "--tolerance", "0.002"]);
    let err = text(&res.stderr);
    assert!(res.status.success(), "{err}");
    assert!(
        err.contains("different volume models") && err.contains("within the tolerance 2e-3"),
        "{err}"
    );
    for cmd in [&["cutout", &fog, "--by", &lin][..], &["tidy", &fog]] {
        let mut args = cmd.to_vec();
        args.extend_from_slice(&["-o", &out, "--tolerance", "0", "-q"]);
        ok(&args);
    }
    let res = run(&["merge", &fog, &lin, "-o", &out, "--tolerance", "-1"]);
    assert_eq!(res.status.code(), Some(2));
}

/// compress that grows the samples (exponential volumes become several linear pieces) warns
/// and says why.
#[test]
fn compress_that_grows_warns_and_says_why() {
    let t = Tmp::new("conv-compress-grows");
    ok(&[
        "demo",
        "--out",
        &t.file("demo"),
        "--size",
        "16",
        "--threads",
        "1",
    ]);
    let res = run(&[
        "compress",
        &t.file("demo/fog.exr"),
        "-o",
        &t.file("c.exr"),
        "--tolerance",
        "0.001",
        "-q",
    ]);
    let err = text(&res.stderr);
    assert!(res.status.success(), "{err}");
    assert!(
        err.contains("warning") && err.contains("more samples than the input"),
        "{err}"
    );
    assert!(
        err.contains("exponential volumes are stored as linear pieces"),
        "{err}"
    );
    let res = run(&[
        "compress",
        &t.file("demo/particles.exr"),
        "-o",
        &t.file("p.exr"),
        "--tolerance",
        "0.001",
        "-q",
    ]);
    assert!(text(&res.stderr).is_empty(), "{}", text(&res.stderr));
}

/// -v: each stage's time and the samples per second.
#[test]
fn verbose_prints_the_stages_and_the_rate() {
    let t = Tmp::new("conv-verbose");
    let input = t.file("in.exr");
    let img = image(
        Window::new(0, 0, 1, 0),
        &[vec![s(1.0, 0.5, 0.5, 0.0, 0.0)], vec![]],
    );
    write_deep(&input, &img, &WriteOptions::default()).unwrap();
    let said = ok(&["flatten", &input, "-o", &t.file("f.exr"), "-v"]);
    let line = said
        .lines()
        .find(|l| l.starts_with("stages: "))
        .expect(&said);
    for part in [
        "read ",
        "composite ",
        "write ",
        "1 samples in",
        "samples per second",
    ] {
        assert!(line.contains(part), "{line}");
    }
    let res = run(&["flatten", &input, "-o", &t.file("f.exr"), "-v", "-q"]);
    assert_eq!(res.status.code(), Some(2), "-v and -q exclude each other");
}

/// On a terminal, a long single run shows the share done and the time left (a pseudo-terminal
/// through script(1), where it is installed).
#[test]
fn a_long_run_shows_the_share_done_and_the_time_left_on_a_terminal() {
    if Command::new("script").arg("--version").output().is_err() {
        println!("skipped: script(1) not installed");
        return;
    }
    let t = Tmp::new("conv-progress");
    // 8M samples, tidied a row at a time on one thread: about 0.4 s here, so that the line,
    // redrawn every 200 ms, is drawn with rows done (at 0.2 s it was drawn in some runs only).
    let (w, h, k) = (512, 2048, 8usize);
    let pixels: Vec<Vec<common::S>> = (0..w * h)
        .map(|i| {
            (0..k)
                .map(|j| s(1.0 + j as f32 + (i % 7) as f32 * 0.01, 0.25, 0.1, 0.1, 0.1))
                .collect()
        })
        .collect();
    let input = t.file("in.exr");
    write_deep(
        &input,
        &image(Window::new(0, 0, w - 1, h - 1), &pixels),
        &WriteOptions::default(),
    )
    .unwrap();
    let out = t.file("m.exr");
    let cmd = format!("{BIN} tidy {input} -o {out} --block-rows 1 --threads 1");
    let res = Command::new("script")
        .args(["-qec", &cmd, "/dev/null"])
        .output()
        .unwrap();
    let said = text(&res.stdout);
    assert!(res.status.success(), "{said}");
    assert!(
        said.contains("rows ") && said.contains("%, about ") && said.contains(" left"),
        "{said}"
    );
}
