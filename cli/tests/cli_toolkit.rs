//! The toolkit's commands (crop, select, slice, recolour, resize) against the library's file
//! calls they stand for: the same bytes for the same settings, their reports on stdout, and
//! bad command lines refused with one line and the right exit code (2 usage, 1 failure).

#[path = "../../tests/common/mod.rs"]
mod common;

use common::data::data_dir;
use common::tmp::Tmp;
use deepcut::exr::FlatType;
use deepcut::files::{self, FileOptions, Outputs, ResizeTo, Selection};
use deepcut::ops::Filter;
use deepcut::Window;
use std::path::PathBuf;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_deepcut");

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("deepcut runs")
}

/// Runs and requires success; stdout.
fn ok(args: &[&str]) -> String {
    let out = run(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The exit status and the lines of stderr of a failing run.
fn fails(args: &[&str]) -> (Option<i32>, String) {
    let out = run(args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(err.lines().count(), 1, "{args:?}: one line, got {err:?}");
    (out.status.code(), err)
}

fn same_bytes(a: &str, b: &str) {
    assert!(
        std::fs::read(a).unwrap() == std::fs::read(b).unwrap(),
        "{a} and {b} differ"
    );
}

fn file(d: &std::path::Path, rel: &str) -> String {
    d.join(rel).to_string_lossy().into_owned()
}

fn shared() -> Option<PathBuf> {
    data_dir()
}

#[test]
fn crop_is_the_file_call_and_refuses_bad_windows() {
    let Some(d) = shared() else { return };
    let balls = file(&d, "openexr-images/v2/LowResLeftView/Balls.exr");
    let tmp = Tmp::new("cli-crop");
    let (cli, lib) = (tmp.file("cli.exr"), tmp.file("lib.exr"));
    ok(&[
        "crop",
        &balls,
        "--window",
        "500x300+450+320",
        "-o",
        &cli,
        "-q",
    ]);
    let window = Window::new(450, 320, 949, 619);
    let fo = FileOptions::default();
    files::crop(&balls, window, &lib, &fo, &mut files::quiet()).unwrap();
    same_bytes(&cli, &lib);
    assert_eq!(fails(&["crop", &balls, "-o", &cli]).0, Some(2));
    assert_eq!(
        fails(&["crop", &balls, "-o", &cli, "--window", "3,2,1"]).0,
        Some(2)
    );
    let missing = [
        "crop",
        "/nonexistent.exr",
        "-o",
        &cli,
        "--window",
        "0,0,1,1",
    ];
    assert_eq!(fails(&missing).0, Some(1));
}

#[test]
fn select_is_the_file_call_and_info_lists_the_manifest() {
    let Some(d) = shared() else { return };
    let input = file(&d, "openexr-test-images/objectid.deep.exr");
    let tmp = Tmp::new("cli-select");
    let (cli, lib) = (tmp.file("cli.exr"), tmp.file("lib.exr"));
    let said = ok(&["select", &input, "--name", "blob/*", "-o", &cli, "--float"]);
    assert!(said.contains("selected by id ("), "{said}");
    let fo = FileOptions {
        flat_type: Some(FlatType::Float),
        ..FileOptions::default()
    };
    let blobs = Selection {
        names: vec!["blob/*".into()],
        ..Selection::default()
    };
    let none: [&str; 0] = [];
    files::select(
        &input,
        &blobs,
        &none,
        &Outputs::flat(&lib),
        &fo,
        &mut files::quiet(),
    )
    .unwrap();
    same_bytes(&cli, &lib);
    assert_eq!(fails(&["select", &input, "-o", &cli]).0, Some(2));
    let (code, err) = fails(&["select", &input, "--name", "teapot*", "-o", &cli]);
    assert_eq!(code, Some(1));
    assert!(err.contains("no object of the manifest"), "{err}");
    let info = ok(&["info", &input]);
    // The manifest lists 100 entries of 39 objects: each object once.
    assert!(
        info.contains("objects (objectID manifest): 39 (100 entries, 61 repeated)"),
        "{info}"
    );
}

#[test]
fn slice_and_recolour_are_the_file_calls() {
    let Some(d) = shared() else { return };
    let balls = file(&d, "openexr-images/v2/LowResLeftView/Balls.exr");
    let leaves = file(&d, "openexr-images/v2/LowResLeftView/Leaves.exr");
    let tmp = Tmp::new("cli-slice");
    let (cli, lib) = (tmp.file("cli.exr"), tmp.file("lib.exr"));
    let fo = FileOptions::default();
    let quiet = &mut files::quiet();
    ok(&[
        "slice",
        &balls,
        "--far",
        "40",
        "-o",
        &cli,
        "-q",
        "--block-rows",
        "7",
    ]);
    files::slice(
        &balls,
        f32::NEG_INFINITY,
        40.0,
        &Outputs::deep(&lib),
        &fo,
        quiet,
    )
    .unwrap();
    same_bytes(&cli, &lib);
    let bad = ["slice", &balls, "--near", "5", "--far", "5", "-o", &cli];
    assert_eq!(fails(&bad).0, Some(2));

    let target = tmp.file("target.exr");
    ok(&["flatten", &leaves, "-o", &target, "--float", "-q"]);
    let said = ok(&[
        "recolour",
        &balls,
        "--from",
        &target,
        "-o",
        &cli,
        "--match-alpha",
    ]);
    let r = files::recolour(&balls, &target, true, &lib, &fo, quiet).unwrap();
    same_bytes(&cli, &lib);
    let line = format!("({} pixels could not be matched)", r.unmatched);
    assert!(r.unmatched > 0 && said.contains(&line), "{said}");
}

#[test]
fn resize_is_the_file_call_and_reports_what_it_clamped_and_compressed() {
    let Some(d) = shared() else { return };
    let balls = file(&d, "openexr-images/v2/LowResLeftView/Balls.exr");
    let tmp = Tmp::new("cli-resize");
    let (cli, lib) = (tmp.file("cli.exr"), tmp.file("lib.exr"));
    let fo = FileOptions::default();
    let quiet = &mut files::quiet();
    let said = ok(&[
        "resize",
        &balls,
        "-o",
        &cli,
        "--width",
        "382",
        "--height",
        "203",
        "--filter",
        "lanczos3",
        "--tolerance",
        "0",
    ]);
    let to = ResizeTo::Size(382, 203);
    let r = files::resize(&balls, to, Filter::Lanczos3, None, &lib, &fo, quiet).unwrap();
    same_bytes(&cli, &lib);
    let line = format!("negative lobes clamped: max error {:.3e}", r.clamp_error);
    assert!(said.contains(&line), "{said}");
    let said = ok(&[
        "resize",
        &balls,
        "-o",
        &cli,
        "--scale",
        "0.25",
        "--tolerance",
        "1e-3",
    ]);
    let r = files::resize(
        &balls,
        ResizeTo::Scale(0.25),
        Filter::Triangle,
        Some(1e-3),
        &lib,
        &fo,
        quiet,
    )
    .unwrap();
    same_bytes(&cli, &lib);
    let (before, _) = r.compressed.unwrap();
    assert!(
        said.contains(&format!("compressed from {before}")),
        "{said}"
    );
    assert_eq!(
        fails(&["resize", &balls, "-o", &cli, "--width", "10"]).0,
        Some(2)
    );
}
