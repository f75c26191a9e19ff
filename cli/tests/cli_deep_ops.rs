//! deepen, transform, grade, keymix and points on the command line: each command's identity
//! through the command itself (on the shared LowRes scene and the demo scene), and bad input
//! (parameters out of range or NaN, masks of another frame or window, a missing channel, a
//! file without a camera) refused with one line, the right exit status, and nothing written.

#[path = "../../tests/common/mod.rs"]
mod common;

#[path = "../src/scene.rs"]
#[allow(dead_code)]
mod scene;

use common::data::data_dir;
use common::tmp::Tmp;
use deepcut::exr::{write_flat_with, FlatType, FlatWriteOptions};
use deepcut::files::{self, FileOptions};
use deepcut::{ChannelData, DeepImage, FlatImage, Options, Window};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Instant;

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

/// A failing run: its exit status and its one line on stderr, nothing on stdout, no panic,
/// and `output` not written.
fn refused(args: &[&str], output: &str) -> (i32, String) {
    let out = run(args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{args:?}: one line, got {err:?}");
    assert!(err.starts_with("deepcut: "), "{err}");
    assert!(out.stdout.is_empty(), "{args:?}");
    assert!(!Path::new(output).exists(), "{args:?} wrote {output}");
    (out.status.code().unwrap(), err)
}

fn scene_file(name: &str) -> Option<String> {
    let d: PathBuf = data_dir()?;
    let p = d.join(format!("openexr-images/v2/LowResLeftView/{name}.exr"));
    Some(p.to_string_lossy().into_owned())
}

fn read(path: &str) -> DeepImage {
    let fo = FileOptions::default();
    files::read_image(path, &fo, &mut files::quiet()).unwrap().0
}

/// An image as bits: its window, its offsets, and every channel's values by name.
type Bits = (Window, Vec<usize>, Vec<(String, Vec<u32>)>);

/// Every channel's values as bits, by name, with the window and offsets.
fn bits(img: &DeepImage) -> Bits {
    let mut v: Vec<(String, Vec<u32>)> = img
        .channels()
        .iter()
        .map(|c| {
            let b = match &c.data {
                ChannelData::Float(v) => v.iter().map(|x| x.to_bits()).collect(),
                ChannelData::Uint(v) => v.clone(),
            };
            (c.name.clone(), b)
        })
        .collect();
    v.sort();
    (img.window(), img.offsets().to_vec(), v)
}

/// A flat mask file of channel `m` over `window` in the frame `display`.
fn mask_file(path: &str, window: Window, display: Window, value: impl Fn(i32, i32) -> f32) {
    let mut data = Vec::new();
    for y in window.y_min..=window.y_max {
        for x in window.x_min..=window.x_max {
            data.push(value(x, y));
        }
    }
    let img = FlatImage::new(window, vec!["m".into()], data).unwrap();
    let o = FlatWriteOptions {
        ty: FlatType::Float,
        display_window: Some(display),
        ..FlatWriteOptions::default()
    };
    write_flat_with(path, &img, &o).unwrap();
}

fn frame() -> Window {
    Window::new(0, 0, 1023, 575)
}

#[test]
fn deepen_then_flatten_gives_the_flat_image_back() {
    let Some(balls) = scene_file("Balls") else {
        return;
    };
    let t = Tmp::new("cli-deepen");
    let (flat, deep, back) = (t.file("f.exr"), t.file("d.exr"), t.file("b.exr"));
    ok(&["flatten", &balls, "-o", &flat, "-q"]);
    let started = Instant::now();
    let said = ok(&["deepen", &flat, "-o", &deep]);
    let took = started.elapsed().as_secs_f64();
    assert!(
        said.contains("deepened") && said.contains("117256 samples"),
        "{said}"
    );
    ok(&["flatten", &deep, "-o", &back, "-q"]);
    assert!(common::flat::bits(&flat) == common::flat::bits(&back));
    // Volumes at a constant depth: alpha and colour back bit for bit, Z the constant.
    let (vol, vback) = (t.file("v.exr"), t.file("vb.exr"));
    ok(&[
        "deepen",
        &flat,
        "-o",
        &vol,
        "--z",
        "42",
        "--thickness",
        "3",
        "--model",
        "linear",
        "-q",
    ]);
    ok(&["flatten", &vol, "-o", &vback, "-q"]);
    let (a, b) = (common::flat::bits(&flat), common::flat::bits(&vback));
    for ((n, x), (m, y)) in a.iter().zip(&b) {
        assert_eq!(n, m);
        if n != "Z" {
            assert!(x == y, "{n}");
        }
    }
    println!(
        "[figures] deepcut deepen of the flatten of Balls.exr in {took:.3} s (the whole \
         process), flattened back: every value bit for bit; volumes 3 deep at 42: alpha and \
         colour bit for bit"
    );
}

#[test]
fn transform_moves_samples_and_depths_exactly() {
    let Some(balls) = scene_file("Balls") else {
        return;
    };
    let t = Tmp::new("cli-transform");
    let (there, back) = (t.file("there.exr"), t.file("back.exr"));
    ok(&[
        "transform",
        &balls,
        "-o",
        &there,
        "--translate",
        "13,-7",
        "-q",
    ]);
    ok(&[
        "transform",
        &there,
        "-o",
        &back,
        "--translate",
        "-13,7",
        "-q",
    ]);
    assert!(bits(&read(&back)) == bits(&read(&balls)), "there and back");
    let moved = read(&there);
    let w = read(&balls).window();
    assert_eq!(
        moved.window(),
        Window::new(w.x_min + 13, w.y_min - 7, w.x_max + 13, w.y_max - 7)
    );
    // In depth: the flatten changes in Z only (z * 2 + 10 is exact at these depths).
    let deeper = t.file("deeper.exr");
    ok(&[
        "transform",
        &balls,
        "-o",
        &deeper,
        "--depth-scale",
        "2",
        "--depth-offset",
        "10",
        "-q",
    ]);
    let (fa, fb) = (t.file("fa.exr"), t.file("fb.exr"));
    ok(&["flatten", &balls, "-o", &fa, "-q"]);
    ok(&["flatten", &deeper, "-o", &fb, "-q"]);
    let (a, b) = (common::flat::channels(&fa), common::flat::channels(&fb));
    for ((n, x), (_, y)) in a.iter().zip(&b) {
        for (u, v) in x.iter().zip(y) {
            let want = if n == "Z" { u * 2.0 + 10.0 } else { *u };
            assert_eq!(v.to_bits(), want.to_bits(), "{n}");
        }
    }
    // A sub-pixel move is the library's.
    let (cli, lib) = (t.file("cli.exr"), t.file("lib.exr"));
    ok(&[
        "transform",
        &balls,
        "-o",
        &cli,
        "--translate",
        "0.5,-0.25",
        "--filter",
        "gaussian",
        "-q",
    ]);
    let fo = FileOptions::default();
    let f = deepcut::ops::Filter::Gaussian;
    files::translate(&balls, 0.5, -0.25, f, &lib, &fo, &mut files::quiet()).unwrap();
    assert!(std::fs::read(&cli).unwrap() == std::fs::read(&lib).unwrap());
}

#[test]
fn grade_identities_through_the_command() {
    let Some(balls) = scene_file("Balls") else {
        return;
    };
    let t = Tmp::new("cli-grade");
    let same = t.file("same.exr");
    ok(&["grade", &balls, "-o", &same, "-q"]);
    assert!(bits(&read(&same)) == bits(&read(&balls)), "the identity");
    let zeros = t.file("zeros.exr");
    mask_file(&zeros, frame(), frame(), |_, _| 0.0);
    let masked = t.file("masked.exr");
    let mask = format!("{zeros}:m");
    ok(&[
        "grade", &balls, "-o", &masked, "--gain", "2,0.5,1", "--gamma", "2.2", "--mask", &mask,
        "-q",
    ]);
    assert!(bits(&read(&masked)) == bits(&read(&balls)), "a mask of 0");
    // [a, b): the slices at a and b, the middle graded, merged back: one flatten.
    let tidy = t.file("tidy.exr");
    ok(&["tidy", &balls, "-o", &tidy, "-q"]);
    let g = [
        "--gain",
        "1.7,0.4,1.1",
        "--saturation",
        "0.6",
        "--gamma",
        "1.8,1,0.7",
    ];
    let graded = t.file("graded.exr");
    let mut args = vec![
        "grade", &tidy, "-o", &graded, "--near", "300", "--far", "500", "-q",
    ];
    args.extend(g);
    ok(&args);
    let (front, middle, back) = (t.file("s0.exr"), t.file("s1.exr"), t.file("s2.exr"));
    ok(&["slice", &tidy, "--far", "300", "-o", &front, "-q"]);
    ok(&[
        "slice", &tidy, "--near", "300", "--far", "500", "-o", &middle, "-q",
    ]);
    ok(&["slice", &tidy, "--near", "500", "-o", &back, "-q"]);
    let middle_graded = t.file("s1g.exr");
    let mut args = vec!["grade", &middle, "-o", &middle_graded, "-q"];
    args.extend(g);
    ok(&args);
    let (one, other) = (t.file("one.exr"), t.file("other.exr"));
    ok(&["flatten", &graded, "-o", &one, "--float", "-q"]);
    let merged = t.file("merged.exr");
    ok(&[
        "merge",
        &front,
        &middle_graded,
        &back,
        "-o",
        &merged,
        "--flat",
        &other,
        "--float",
        "-q",
    ]);
    let (a, b) = (common::flat::bits(&one), common::flat::bits(&other));
    let differ: usize = a
        .iter()
        .zip(&b)
        .map(|((_, x), (_, y))| x.iter().zip(y).filter(|(u, v)| u != v).count())
        .sum();
    let values: usize = a.iter().map(|(_, v)| v.len()).sum();
    println!(
        "[figures] deepcut grade of [300, 500) on the tidied Balls.exr against slice, grade \
         and merge --flat (FLOAT outputs): {differ} of {values} values differ"
    );
    assert_eq!(differ, 0);
}

#[test]
fn keymix_through_the_command() {
    let (Some(balls), Some(leaves)) = (scene_file("Balls"), scene_file("Leaves")) else {
        return;
    };
    let t = Tmp::new("cli-keymix");
    let mask = t.file("mask.exr");
    let m = |x: i32, _y: i32| {
        if x < 400 {
            1.0
        } else if x < 700 {
            0.0
        } else {
            0.5
        }
    };
    mask_file(&mask, frame(), frame(), m);
    let out = t.file("mixed.exr");
    let spec = format!("{mask}:m");
    let said = ok(&["keymix", &balls, &leaves, "--mask", &spec, "-o", &out]);
    assert!(said.contains("mixed"), "{said}");
    let o = Options::default();
    let (a, b, k) = (read(&balls), read(&leaves), read(&out));
    let (fa, fb, fk) = (
        deepcut::flatten(&a, &o).unwrap(),
        deepcut::flatten(&b, &o).unwrap(),
        deepcut::flatten(&k, &o).unwrap(),
    );
    let at = |f: &FlatImage, x, y| -> Vec<u32> {
        match f.window().contains(x, y) {
            true => f.pixel(x, y).iter().map(|v| v.to_bits()).collect(),
            false => {
                let n = f.channel_names();
                n.iter()
                    .map(|c| if c == "Z" { f32::INFINITY } else { 0.0 }.to_bits())
                    .collect()
            }
        }
    };
    let w = k.window();
    for y in w.y_min..=w.y_max {
        for x in w.x_min..=w.x_max {
            match m(x, y) {
                1.0 => assert_eq!(at(&fk, x, y), at(&fa, x, y), "({x}, {y})"),
                0.0 => assert_eq!(at(&fk, x, y), at(&fb, x, y), "({x}, {y})"),
                _ => {}
            }
        }
    }
}

/// Reads the points the `points` command wrote.
fn vertices(path: &str) -> Vec<common::ply::Vertex> {
    common::ply::read(path).1
}

#[test]
fn the_demo_scenes_surface_samples_land_on_their_spheres() {
    let t = Tmp::new("cli-points");
    let dir = t.file("demo");
    // A power of two: the camera's matrices are exact in f32 (see scene.rs).
    let size = 128u32;
    ok(&["demo", "--out", &dir, "--size", &size.to_string()]);
    let surfaces = format!("{dir}/surfaces.exr");
    let ply = t.file("surfaces.ply");
    let started = Instant::now();
    let said = ok(&["points", &surfaces, "-o", &ply]);
    let took = started.elapsed().as_secs_f64();
    assert!(said.contains("the header's camera"), "{said}");
    let img = read(&surfaces);
    let points = vertices(&ply);
    assert_eq!(points.len(), img.total_samples(), "every sample a point");
    let spheres = scene::spheres(size);
    // The scene computes each sample in f32 (u = 2^-24): d² = dx² + dy² from the pixel's
    // centre (exact) and the centre (as given), h = sqrt(r² - d²), z = cz - h. Its squares
    // and differences carry at most 7u r² of error into h², so h is off by at most
    // 7u r² / (2h) + u h (the square root), and z by that plus u |z| (its rounding); the
    // point's position is computed through exact matrices and rounded to f32, another u |z|.
    // |p - c| - r is at most the error of the depth h, so the tolerance is
    // u (3.5 r² / h + h + 2 |z|), with h >= sqrt(r - 1/4) where alpha is 1 (the edge's
    // distance at least 1/2 pixel).
    let u = 2f64.powi(-24);
    let alpha = img.float("A").unwrap();
    let (mut checked, mut worst, mut ratio) = (0usize, 0f64, 0f64);
    for (k, p) in points.iter().enumerate() {
        if alpha[k] != 1.0 {
            continue;
        }
        let p = p.p.map(f64::from);
        let (off, tol) = spheres
            .iter()
            .map(|(c, r)| {
                let c = c.map(f64::from);
                let r = f64::from(*r);
                let d =
                    ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) + (p[2] - c[2]).powi(2)).sqrt();
                let h = (c[2] - p[2]).max((r - 0.25).sqrt());
                ((d - r).abs(), u * (3.5 * r * r / h + h + 2.0 * p[2].abs()))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .unwrap();
        assert!(
            off <= tol,
            "point {k} at {p:?}: {off:e} off its sphere (tolerance {tol:e})"
        );
        worst = worst.max(off);
        ratio = ratio.max(off / tol);
        checked += 1;
    }
    assert!(checked > 1000, "{checked} opaque samples");
    println!(
        "[figures] deepcut points of the demo's surfaces at {size}x{size}: {} points in \
         {took:.3} s; {checked} opaque samples on their spheres within {worst:.2e} (radius \
         {:.1}), {ratio:.3} of the f32 tolerance",
        points.len(),
        spheres[0].1
    );
}

#[test]
fn bad_input_is_refused_with_one_line_and_nothing_written() {
    let Some(balls) = scene_file("Balls") else {
        return;
    };
    let Some(leaves) = scene_file("Leaves") else {
        return;
    };
    let t = Tmp::new("cli-bad");
    let out = t.file("never.exr");
    let ply = t.file("never.ply");
    let flat = t.file("flat.exr");
    ok(&["flatten", &balls, "-o", &flat, "-q"]);
    let good = t.file("good.exr");
    mask_file(&good, frame(), frame(), |_, _| 0.5);
    let half = t.file("half.exr");
    let small = Window::new(0, 0, 511, 287);
    mask_file(&half, small, small, |_, _| 0.5);
    let corner = t.file("corner.exr");
    mask_file(&corner, Window::new(0, 0, 300, 300), frame(), |_, _| 0.5);
    let nan = t.file("nan.exr");
    mask_file(&nan, frame(), frame(), |x, y| {
        if (x, y) == (500, 400) {
            f32::NAN
        } else {
            0.5
        }
    });
    let two = t.file("two.exr");
    mask_file(
        &two,
        frame(),
        frame(),
        |x, _| if x == 200 { 2.0 } else { 0.5 },
    );
    let (g, h, c, n, w) = (
        format!("{good}:m"),
        format!("{half}:m"),
        format!("{corner}:m"),
        format!("{nan}:m"),
        format!("{two}:m"),
    );
    let no_channel = format!("{good}:Q");
    // (arguments, exit status, what the line says)
    let cases: Vec<(Vec<&str>, i32, &str)> = vec![
        (
            vec!["deepen", &flat, "-o", &out, "--thickness", "-1"],
            2,
            "--thickness",
        ),
        (
            vec!["deepen", &flat, "-o", &out, "--thickness", "nan"],
            2,
            "--thickness",
        ),
        (vec!["deepen", &flat, "-o", &out, "--z", "inf"], 2, "--z"),
        (vec!["deepen", &balls, "-o", &out], 1, "Balls.exr"),
        (
            vec!["transform", &balls, "-o", &out, "--depth-scale", "0"],
            2,
            "above 0",
        ),
        (
            vec!["transform", &balls, "-o", &out, "--depth-scale", "-1"],
            2,
            "above 0",
        ),
        (
            vec!["transform", &balls, "-o", &out, "--depth-scale", "nan"],
            2,
            "above 0",
        ),
        (
            vec!["transform", &balls, "-o", &out, "--depth-offset", "inf"],
            2,
            "--depth-offset",
        ),
        (
            vec!["transform", &balls, "-o", &out, "--translate", "nan,0"],
            2,
            "--translate",
        ),
        (
            vec![
                "transform",
                &balls,
                "-o",
                &out,
                "--translate",
                "0.5,0",
                "--filter",
                "lanczos3",
            ],
            2,
            "--filter",
        ),
        (vec!["transform", &balls, "-o", &out], 2, "give --translate"),
        (
            vec!["grade", &balls, "-o", &out, "--gamma", "0"],
            2,
            "--gamma",
        ),
        (
            vec!["grade", &balls, "-o", &out, "--gain", "nan"],
            2,
            "--gain",
        ),
        (
            vec!["grade", &balls, "-o", &out, "--mix", "1.5"],
            2,
            "--mix",
        ),
        (
            vec!["grade", &balls, "-o", &out, "--near", "5", "--far", "5"],
            2,
            "below --far",
        ),
        (
            vec!["grade", &balls, "-o", &out, "--far-ramp", "-2"],
            2,
            "--far-ramp",
        ),
        (vec!["grade", &balls, "-o", &out, "--mask", &h], 1, "frame"),
        (
            vec!["grade", &balls, "-o", &out, "--mask", &c],
            1,
            "does not cover",
        ),
        (
            vec!["grade", &balls, "-o", &out, "--mask", &no_channel],
            1,
            "no channel Q",
        ),
        (
            vec!["grade", &balls, "-o", &out, "--mask", &n, "--gain", "2"],
            1,
            "NaN",
        ),
        (
            vec!["grade", &balls, "-o", &out, "--mask", &w],
            1,
            "within 0 to 1",
        ),
        (
            vec!["keymix", &balls, &leaves, "--mask", &h, "-o", &out],
            1,
            "frame",
        ),
        (
            vec!["keymix", &balls, &leaves, "--mask", &c, "-o", &out],
            1,
            "does not cover",
        ),
        (
            vec!["keymix", &balls, &leaves, "--mask", &no_channel, "-o", &out],
            1,
            "no channel Q",
        ),
        (
            vec!["keymix", &balls, &leaves, "--mask", &w, "-o", &out],
            1,
            "within 0 to 1",
        ),
        (
            vec!["keymix", &balls, &flat, "--mask", &g, "-o", &out],
            1,
            "flat.exr",
        ),
        (vec!["keymix", &balls, "--mask", &g, "-o", &out], 2, "B.exr"),
        (
            vec!["points", &balls, "-o", &ply],
            1,
            "worldToCamera and worldToNDC",
        ),
        (vec!["points", &balls, "-o", &out], 2, ".ply"),
        (
            vec!["points", &balls, "-o", &ply, "--world-to-camera", "1,2,3"],
            2,
            "--world-to-camera",
        ),
        (
            vec![
                "points",
                &balls,
                "-o",
                &ply,
                "--world-to-camera",
                "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1",
            ],
            2,
            "--world-to-ndc",
        ),
    ];
    for (args, status, says) in &cases {
        let written = if args[0] == "points" { &ply } else { &out };
        let (code, err) = refused(args, written);
        assert_eq!(code, *status, "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err} (expected {says:?})");
    }
}
