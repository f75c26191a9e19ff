//! `deepcut shadow` and `deepcut lookup` end to end: the written map read back equals the
//! library's map of the same inputs at every looked-up depth, the printed lookup is the
//! library's, and bad command lines are refused with one line and the right exit code.

#[path = "../../tests/common/mod.rs"]
mod common;

use common::data::data_dir;
use common::tmp::Tmp;
use common::volumes::{v, volume_image};
use deepcut::exr::{read_deep, write_deep, PartSelector, WriteOptions};
use deepcut::shadow::ShadowMap;
use deepcut::{Model, Options, Window};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_deepcut");

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("deepcut runs")
}

fn ok(args: &[&str]) -> String {
    let out = run(args);
    assert!(
        out.status.success(),
        "deepcut {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn refused(args: &[&str], code: i32) {
    let out = run(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "{args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
    assert!(
        err.starts_with("deepcut: ") && !err.contains("panicked"),
        "{err}"
    );
}

/// Two occluder images over overlapping windows, with colour the map drops.
fn inputs(tmp: &Tmp) -> (String, String) {
    let a = volume_image(
        Window::new(0, 0, 1, 0),
        &[
            vec![
                v(1.0, 1.0, 0.5, 0.2, 0.2, 0.2),
                v(2.0, 4.0, 0.75, 0.1, 0.1, 0.1),
            ],
            vec![v(3.0, 3.0, 1.0, 0.0, 0.0, 0.0)],
        ],
    );
    let b = volume_image(
        Window::new(1, 0, 2, 0),
        &[vec![v(0.5, 6.0, 0.4375, 0.3, 0.0, 0.0)], vec![]],
    );
    let (pa, pb) = (tmp.file("a.exr"), tmp.file("b.exr"));
    write_deep(&pa, &a, &WriteOptions::default()).unwrap();
    write_deep(&pb, &b, &WriteOptions::default()).unwrap();
    (pa, pb)
}

#[test]
fn the_written_map_is_the_librarys_map() {
    let tmp = Tmp::new("cli-shadow");
    let (pa, pb) = inputs(&tmp);
    for (m, flag) in [
        (Model::Exponential, "exponential"),
        (Model::Linear, "linear"),
    ] {
        let out = tmp.file(&format!("shadow-{flag}.exr"));
        let said = ok(&["shadow", &pa, &pb, "-o", &out, "--model", flag]);
        assert!(
            said.contains("shadow map of 2 images (4 samples)"),
            "{said}"
        );
        let o = Options {
            model: m,
            ..Options::default()
        };
        let maps = [&pa, &pb].map(|p| {
            ShadowMap::from_image(&read_deep(p, PartSelector::FirstDeep).unwrap(), &o).unwrap()
        });
        let want = ShadowMap::merge(&[&maps[0], &maps[1]], &o).unwrap();
        let back = read_deep(&out, PartSelector::FirstDeep).unwrap();
        assert!(back.channel("R").is_none(), "colour is dropped");
        let got = ShadowMap::from_visibility(back, &o).unwrap();
        assert_eq!(got.window(), Window::new(0, 0, 2, 0));
        for x in -1..=3 {
            for k in 0..=32 {
                let z = k as f32 * 0.25;
                assert_eq!(
                    got.transmittance(x, 0, z).unwrap(),
                    want.transmittance(x, 0, z).unwrap()
                );
            }
        }
        // The printed lookup is the library's, in shortest round-trip form.
        let printed = ok(&["lookup", &out, "1", "0", "2.5", "--model", flag]);
        let vals: Vec<f64> = printed
            .split_whitespace()
            .map(|s| s.parse().unwrap())
            .collect();
        assert_eq!(vals, want.transmittance(1, 0, 2.5).unwrap().to_vec());
    }
    // A single input is its own map; -q prints nothing.
    let one = tmp.file("one.exr");
    assert_eq!(ok(&["shadow", &pa, "-o", &one, "-q"]), "");
    let printed = ok(&["lookup", &one, "--", "-1", "0", "9"]);
    assert_eq!(
        printed.trim(),
        "1 1 1",
        "outside the map nothing is in the way"
    );
}

#[test]
fn bad_command_lines_are_refused() {
    let tmp = Tmp::new("cli-shadow-bad");
    let (pa, _) = inputs(&tmp);
    let out = tmp.file("s.exr");
    refused(&["shadow", &pa], 2);
    refused(&["shadow", "-o", &out], 2);
    refused(&["shadow", &pa, "-o", &out, "--depth", "front"], 2);
    refused(&["shadow", &tmp.file("missing.exr"), "-o", &out], 1);
    refused(&["lookup", &pa, "0", "0"], 2);
    refused(&["lookup", &pa, "0", "x", "1"], 2);
    refused(&["lookup", &pa, "0", "0", "NaN"], 1);
}

#[test]
fn a_real_deep_file_gives_a_map_with_the_same_lookups() {
    let Some(d) = data_dir() else { return };
    let input = d.join("openexr-images/v2/LowResLeftView/Trunks.exr");
    let input = input.to_str().unwrap();
    let tmp = Tmp::new("cli-shadow-real");
    let out = tmp.file("trunks-shadow.exr");
    ok(&["shadow", input, "-o", &out, "-q"]);
    let o = Options::default();
    let want =
        ShadowMap::from_image(&read_deep(input, PartSelector::FirstDeep).unwrap(), &o).unwrap();
    let got =
        ShadowMap::from_visibility(read_deep(&out, PartSelector::FirstDeep).unwrap(), &o).unwrap();
    let w = want.window();
    assert_eq!(got.window(), w);
    let (mut shadowed, mut n) = (0, 0);
    for y in (w.y_min..=w.y_max).step_by(7) {
        for x in (w.x_min..=w.x_max).step_by(5) {
            for z in [0.0f32, 10.0, 100.0, 1e3, 1e4, f32::INFINITY] {
                let t = want.transmittance(x, y, z).unwrap();
                assert_eq!(got.transmittance(x, y, z).unwrap(), t);
                shadowed += usize::from(t[0] < 1.0);
                n += 1;
            }
        }
    }
    assert!(
        shadowed > 0 && shadowed < n,
        "{shadowed} of {n} lookups in shadow"
    );
}

#[test]
fn the_tolerance_compresses_the_map() {
    // Fog: 400 thin exponential slabs per pixel, and a real file's points (whose steps are
    // mostly above the tolerance, so few can go).
    let tmp = Tmp::new("cli-shadow-compress");
    let fog: Vec<_> = (0..400)
        .map(|i| v(i as f32 * 0.05, (i + 1) as f32 * 0.05, 0.004, 0.0, 0.0, 0.0))
        .collect();
    let fog_path = tmp.file("fog.exr");
    let img = volume_image(Window::new(0, 0, 1, 0), &[fog.clone(), fog[..200].to_vec()]);
    write_deep(&fog_path, &img, &WriteOptions::default()).unwrap();
    let mut inputs = vec![(fog_path, 1)];
    if let Some(d) = data_dir() {
        let p = d.join("openexr-images/v2/LowResLeftView/Trunks.exr");
        inputs.push((p.to_str().unwrap().to_string(), 7));
    }
    for (input, step) in inputs {
        let out = tmp.file("small.exr");
        let said = ok(&["shadow", &input, "-o", &out, "--tolerance", "0.01"]);
        assert!(said.contains("compressed from"), "{said}");
        let full = ShadowMap::from_image(
            &read_deep(&input, PartSelector::FirstDeep).unwrap(),
            &Options::default(),
        )
        .unwrap();
        let linear = Options {
            model: Model::Linear,
            ..Options::default()
        };
        let small =
            ShadowMap::from_visibility(read_deep(&out, PartSelector::FirstDeep).unwrap(), &linear)
                .unwrap();
        assert!(small.image().total_samples() <= full.image().total_samples());
        if step == 1 {
            assert!(small.image().total_samples() * 10 < full.image().total_samples());
        }
        let w = full.window();
        for y in (w.y_min..=w.y_max).step_by(step) {
            for x in (w.x_min..=w.x_max).step_by(step) {
                for k in 0..400 {
                    let z = k as f32 * 0.0625;
                    let (a, b) = (
                        full.transmittance(x, y, z).unwrap(),
                        small.transmittance(x, y, z).unwrap(),
                    );
                    // τ on the accumulated alpha (verified by the compressor), plus f64
                    // rounding.
                    for l in 0..3 {
                        assert!(
                            (a[l] - b[l]).abs() <= 0.01 + 1e-12,
                            "{input} ({x}, {y}) z={z}: {a:?} {b:?}"
                        );
                    }
                }
            }
        }
    }
    let out = tmp.file("never.exr");
    refused(
        &[
            "shadow",
            &tmp.file("fog.exr"),
            "-o",
            &out,
            "--tolerance",
            "0",
        ],
        2,
    );
}

#[test]
fn a_compressed_map_is_looked_up_with_the_model_it_records() {
    let tmp = Tmp::new("cli-shadow-model");
    let fog: Vec<_> = (0..200)
        .map(|i| v(i as f32 * 0.05, (i + 1) as f32 * 0.05, 0.004, 0.0, 0.0, 0.0))
        .collect();
    let (fog_path, out) = (tmp.file("fog.exr"), tmp.file("small.exr"));
    let img = volume_image(Window::new(0, 0, 0, 0), &[fog]);
    write_deep(&fog_path, &img, &WriteOptions::default()).unwrap();
    ok(&["shadow", &fog_path, "-o", &out, "--tolerance", "0.01"]);
    let mut differ = false;
    for k in 1..40 {
        let z = format!("{}", k as f32 * 0.2437);
        let recorded = ok(&["lookup", &out, "0", "0", &z]);
        assert_eq!(
            recorded,
            ok(&["lookup", &out, "0", "0", &z, "--model", "linear"])
        );
        let exponential = run(&["lookup", &out, "0", "0", &z, "--model", "exponential"]);
        differ |= String::from_utf8_lossy(&exponential.stdout) != recorded;
    }
    // Inside the compressed spans the two models differ, so the equality above can fail.
    assert!(differ);
    // Inputs recording different models need an explicit --model.
    let expo = tmp.file("expo.exr");
    let options = WriteOptions {
        volume_model: Some(Model::Exponential),
        ..WriteOptions::default()
    };
    write_deep(&expo, &img, &options).unwrap();
    // Inputs recording different models merge, each read under its own model; the result is
    // stored exponential (no recorded model). --model reads every input under one and the
    // result records it.
    let merged = tmp.file("merged.exr");
    let mixed = run(&["merge", &out, &expo, "-o", &merged]);
    assert_eq!(mixed.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&mixed.stderr).contains("different volume models"));
    let read = |p: &str| read_deep(p, PartSelector::FirstDeep).unwrap();
    assert_eq!(read(&merged).volume_model(), None);
    assert_eq!(read(&out).volume_model(), Some(Model::Linear));
    ok(&[
        "merge", &out, &expo, "-o", &merged, "--model", "linear", "-q",
    ]);
    assert_eq!(read(&merged).volume_model(), Some(Model::Linear));
}
