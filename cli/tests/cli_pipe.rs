//! The `deepcut` command writing to a pipe nobody reads (`deepcut info a.exr | head -1`): no
//! panic and status 0, commands that write files still write them, `info` stops reading, and
//! any other error writing stdout is a one-line failure with status 1.

#[path = "../../tests/common/mod.rs"]
mod common;

use common::tmp::Tmp;
use common::{image, s};
use deepcut::exr::{read_deep, write_deep, PartSelector, WriteOptions};
use deepcut::Window;
use std::io::{ErrorKind, Write};
use std::process::{Command, Output, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_deepcut");

/// The writing end of a pipe whose reading end is closed for good: the stdin of a process
/// that has exited. A probe write proves no reader is left (nothing can gain one later), so
/// the command's first write fails whatever the timing.
fn closed_pipe() -> Stdio {
    let mut reader = Command::new(BIN)
        .arg("--help")
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .expect("deepcut runs");
    let mut writer = reader.stdin.take().expect("piped stdin");
    assert!(reader.wait().expect("reader exits").success());
    // A process that another test thread forks in the same instant holds a copy of the read
    // end until it execs (the pipe is close-on-exec): probe until none is left.
    for _ in 0..500 {
        let probe = writer.write_all(b"x").and_then(|()| writer.flush());
        match probe.map_err(|e| e.kind()) {
            Err(ErrorKind::BrokenPipe) => return Stdio::from(writer),
            _ => std::thread::sleep(std::time::Duration::from_millis(10)),
        }
    }
    panic!("the pipe still has a reader after 5 s");
}

/// Runs with stdout a closed pipe and requires status 0 and nothing on stderr (no panic
/// message, no error line).
fn quiet_into_closed_pipe(args: &[&str]) -> Output {
    let out = Command::new(BIN)
        .args(args)
        .stdout(closed_pipe())
        .output()
        .expect("deepcut runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
    assert!(err.is_empty(), "{args:?} wrote to stderr: {err}");
    out
}

/// A small deep file: 2x2 pixels, one to three point samples each.
fn deep_file(t: &Tmp, name: &str) -> String {
    let img = image(
        Window::new(0, 0, 1, 1),
        &[
            vec![s(1.0, 0.5, 0.5, 0.25, 0.0)],
            vec![s(1.0, 0.25, 0.1, 0.1, 0.1), s(2.0, 0.5, 0.2, 0.3, 0.4)],
            vec![],
            vec![
                s(3.0, 0.1, 0.0, 0.1, 0.0),
                s(2.0, 1.0, 1.0, 1.0, 1.0),
                s(1.5, 0.2, 0.2, 0.0, 0.0),
            ],
        ],
    );
    let path = t.file(name);
    write_deep(&path, &img, &WriteOptions::default()).expect("test file written");
    path
}

#[test]
fn help_into_a_closed_pipe_is_quiet() {
    quiet_into_closed_pipe(&["--help"]);
    quiet_into_closed_pipe(&["info", "--help"]);
}

#[test]
fn info_into_a_closed_pipe_stops_quietly() {
    let t = Tmp::new("pipe-info");
    let files: Vec<String> = (0..4).map(|i| deep_file(&t, &format!("{i}.exr"))).collect();
    let mut args = vec!["info"];
    args.extend(files.iter().map(String::as_str));
    quiet_into_closed_pipe(&args);
    // Once the first file's description met the closed pipe, `info` reads no further file:
    // a missing second file would otherwise be reported and fail the command (status 1).
    let missing = t.file("missing.exr");
    quiet_into_closed_pipe(&["info", &files[0], &missing]);
}

#[test]
fn file_commands_into_a_closed_pipe_still_write_their_files() {
    let t = Tmp::new("pipe-files");
    let input = deep_file(&t, "in.exr");
    let flat = t.file("flat.exr");
    quiet_into_closed_pipe(&["flatten", &input, "-o", &flat]);
    let img = exr::prelude::read_first_flat_layer_from_file(&flat).expect("flat EXR reads");
    assert_eq!(img.layer_data.size.width(), 2);
    // `reduce` prints a line per step, then the summary; culling at 1 drops only the sample
    // at depth 3, behind the opaque one at depth 2.
    let reduced = t.file("reduced.exr");
    quiet_into_closed_pipe(&["reduce", &input, "-o", &reduced, "--cull", "1"]);
    let img = read_deep(&reduced, PartSelector::FirstDeep).expect("reduced file reads");
    assert_eq!(img.total_samples(), 5);
}

#[test]
fn demo_into_a_closed_pipe_still_writes_its_files() {
    let t = Tmp::new("pipe-demo");
    let dir = t.file("out");
    quiet_into_closed_pipe(&["demo", "--out", &dir, "--size", "16", "--threads", "1"]);
    for name in ["surfaces", "particles", "fog", "holdout", "merge"] {
        let img = read_deep(format!("{dir}/{name}.exr"), PartSelector::FirstDeep)
            .unwrap_or_else(|e| panic!("{name}.exr: {e}"));
        assert_eq!(img.window().width(), 16, "{name}");
    }
    assert!(std::path::Path::new(&format!("{dir}/scene-cut-by-holdout.png")).exists());
}

#[test]
fn lookup_into_a_closed_pipe_is_quiet() {
    let t = Tmp::new("pipe-lookup");
    let input = deep_file(&t, "in.exr");
    let map = t.file("shadow.exr");
    quiet_into_closed_pipe(&["shadow", &input, "-o", &map]);
    quiet_into_closed_pipe(&["lookup", &map, "0", "0", "5"]);
}

/// A full device is not a reader that left: the command fails with one line, status 1.
#[cfg(target_os = "linux")]
#[test]
fn a_full_stdout_is_a_failure() {
    let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
        println!("skipped a_full_stdout_is_a_failure: no /dev/full");
        return;
    };
    let out = Command::new(BIN)
        .arg("--help")
        .stdout(full)
        .output()
        .expect("deepcut runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "not one line: {err}");
    assert!(
        err.starts_with("deepcut: writing to standard output: "),
        "{err}"
    );
}
