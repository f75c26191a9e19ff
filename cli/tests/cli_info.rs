//! `deepcut info` for scripts and for debugging: --json (the schema of docs/cli.md), header
//! attributes and the depth range in the text, --pixel X,Y with the accumulated functions,
//! the header of a truncated file before the error, --counts --float.

#[path = "../../tests/common/mod.rs"]
mod common;

use common::data::data_dir;
use common::tmp::Tmp;
use common::{image, s};
use deepcut::exr::{write_deep, WriteOptions};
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

/// Two pixels: a point at 2 over a point at 5, and an empty one; an owner attribute.
fn two_points(t: &Tmp) -> String {
    let w = Window::new(0, 0, 1, 0);
    let img = image(
        w,
        &[
            vec![s(5.0, 0.5, 0.5, 0.0, 0.0), s(2.0, 0.25, 0.0, 0.25, 0.0)],
            vec![],
        ],
    );
    let path = t.file("two.exr");
    let mut opts = WriteOptions::default();
    opts.carried.attributes.push(deepcut::exr::Attribute {
        name: "owner".into(),
        type_name: "string".into(),
        value: b"someone".to_vec(),
    });
    write_deep(&path, &img, &opts).unwrap();
    path
}

/// Whether `text` is valid JSON, checked by Python's parser where there is one.
fn python_json(text: &str) -> Option<bool> {
    use std::io::Write;
    let mut child = Command::new("python3")
        .args(["-c", "import json,sys; json.load(sys.stdin)"])
        .stdin(std::process::Stdio::piped())
        .spawn()
        .ok()?;
    child.stdin.take()?.write_all(text.as_bytes()).ok()?;
    Some(child.wait().ok()?.success())
}

#[test]
fn text_shows_header_attributes_and_the_depth_range() {
    let t = Tmp::new("info-text");
    let f = two_points(&t);
    let out = ok(&["info", &f]);
    assert!(out.contains("owner (string): \"someone\""), "{out}");
    assert!(
        out.contains("attributes: lineOrder increasingY, pixelAspectRatio 1"),
        "{out}"
    );
    assert!(
        out.contains("depth: 2 (nearest Z) to 5 (farthest ZBack)"),
        "{out}"
    );
}

#[test]
fn json_holds_the_schema_of_the_docs() {
    let t = Tmp::new("info-json");
    let f = two_points(&t);
    let out = ok(&["info", &f, "--json"]);
    if let Some(valid) = python_json(&out) {
        assert!(valid, "not JSON: {out}");
    }
    for key in [
        "\"files\": [",
        "\"path\":",
        "\"deep\": true",
        "\"part_count\": 1",
        "\"type\": \"deepscanline\"",
        "\"compression\": \"zips\"",
        "\"data_window\": {",
        "\"display_window\": {",
        "\"channels\": [",
        "\"name\": \"Z\",",
        "\"type\": \"float\"",
        "\"total\": 2",
        "\"max_per_pixel\": 2",
        "\"volumes\": 0",
        "\"min\": 2",
        "\"max\": 5",
        "\"unsorted_pixels\": 1",
        "\"tidy\": false",
        "\"volume_model\": null",
        "\"deep_image_state\":",
        "\"name\": \"owner\"",
        "\"value\": \"someone\"",
        "\"error\": null",
    ] {
        assert!(out.contains(key), "{key} missing: {out}");
    }
    // A missing file: its entry says why, the status is 1, the document still whole.
    let both = run(&["info", &f, &t.file("missing.exr"), "--json"]);
    assert_eq!(both.status.code(), Some(1));
    let out = text(&both.stdout);
    assert!(
        out.contains("missing.exr") && out.matches("\"error\": \"").count() == 1,
        "{out}"
    );
    if let Some(valid) = python_json(&out) {
        assert!(valid, "not JSON: {out}");
    }
}

/// --pixel: the samples as stored and the accumulated alpha and colour at each depth,
/// front to back, the last the flattened pixel.
#[test]
fn a_pixel_and_its_accumulated_functions() {
    let t = Tmp::new("info-pixel");
    let f = two_points(&t);
    let out = ok(&["info", &f, "--pixel", "0,0"]);
    assert!(out.contains("pixel 0,0: 2 samples"), "{out}");
    let rows: Vec<Vec<String>> = out
        .lines()
        .skip_while(|l| !l.contains("accumulated"))
        .skip(2)
        .map(|l| l.split_whitespace().map(String::from).collect())
        .collect();
    assert_eq!(rows.len(), 2, "{out}");
    // Channels B, G, R, A, Z after the depth. At 2: the front point alone.
    let value = |r: &[String], i: usize| r[i].parse::<f64>().unwrap();
    assert_eq!(rows[0][0], "2");
    assert_eq!((value(&rows[0], 2), value(&rows[0], 4)), (0.25, 0.25));
    // At 5: A = 0.25 + 0.75 * 0.5, R = 0.75 * 0.5 (seed: over, front to back).
    assert_eq!(rows[1][0], "5");
    assert!((value(&rows[1], 4) - 0.625).abs() < 1e-9, "{out}");
    assert!((value(&rows[1], 3) - 0.375).abs() < 1e-9, "{out}");
    let empty = ok(&["info", &f, "--pixel", "1,0"]);
    assert!(
        empty.contains("0 samples") && !empty.contains("accumulated"),
        "{empty}"
    );
    let outside = ok(&["info", &f, "--pixel", "7,7"]);
    assert!(outside.contains("outside the data window"), "{outside}");
    let bad = run(&["info", &f, "--pixel", "1"]);
    assert_eq!(bad.status.code(), Some(2));
}

/// A truncated file: its header is described on stdout before the error, status 1.
#[test]
fn a_truncated_file_shows_its_header_then_the_error() {
    let Some(d) = data_dir() else { return };
    let balls = d.join("openexr-images/v2/LowResLeftView/Balls.exr");
    let t = Tmp::new("info-truncated");
    let cut = t.file("cut.exr");
    let bytes = std::fs::read(balls).unwrap();
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let out = run(&["info", &cut]);
    assert_eq!(out.status.code(), Some(1));
    let said = text(&out.stdout);
    assert!(
        said.contains("part 0 \"rgba.left\": deepscanline, zips"),
        "{said}"
    );
    assert!(said.contains("channels: A (half)") && said.contains("view (string): \"left\""));
    let err = text(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("deepcut: ") && err.contains("cut.exr"),
        "{err}"
    );
    let json = text(&run(&["info", &cut, "--json"]).stdout);
    assert!(json.contains("\"name\": \"rgba.left\"") && json.contains("\"error\": \""));
}

/// --counts writes UINT channels, which viewers such as oiiotool show black; --float writes
/// them as FLOAT.
#[test]
fn counts_can_be_floats() {
    use exr::meta::attribute::SampleType::{F32, U32};
    let t = Tmp::new("info-counts");
    let f = two_points(&t);
    let types = |p: &str| -> Vec<_> {
        let meta = exr::meta::MetaData::read_from_file(p, false).unwrap();
        meta.headers[0]
            .channels
            .list
            .iter()
            .map(|c| c.sample_type)
            .collect()
    };
    let (uint, float) = (t.file("u.exr"), t.file("f.exr"));
    ok(&["info", &f, "--counts", &uint, "-q"]);
    ok(&["info", &f, "--counts", &float, "--float", "-q"]);
    assert!(types(&uint).iter().all(|&t| t == U32));
    assert!(types(&float).iter().all(|&t| t == F32));
    let img = exr::prelude::read_first_flat_layer_from_file(&float).unwrap();
    let samples = img
        .layer_data
        .channel_data
        .list
        .iter()
        .find(|c| c.name.to_string() == "samples")
        .unwrap();
    assert_eq!(samples.sample_data.value_by_flat_index(0).to_f32(), 2.0);
    let no_counts = run(&["info", &f, "--float"]);
    assert_eq!(no_counts.status.code(), Some(2));
}
