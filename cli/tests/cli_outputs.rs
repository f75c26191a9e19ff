//! Outputs as the command writes them: by their names' extensions (deep .exr; flat .exr or
//! .png, anything else refused), flat EXR compressions, read-only outputs refused unless
//! --force, and a SIGINT or SIGTERM during a write that removes the temporary files.
#![cfg(unix)]

#[path = "../../tests/common/mod.rs"]
mod common;

use common::data::data_dir;
use common::tmp::Tmp;
use common::{image, s, S};
use deepcut::exr::{write_deep, Compression, WriteOptions};
use deepcut::output_file::TEMP_MARKER;
use deepcut::Window;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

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

/// Fails with `code` and one `deepcut: ` line, returned.
fn refused(args: &[&str], code: i32) -> String {
    let out = run(args);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "{args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
    assert!(
        err.starts_with("deepcut: ") && !err.contains("panicked"),
        "{err}"
    );
    err
}

/// A small deep image in a larger display window: its flatten has known pixels.
fn small(t: &Tmp) -> String {
    let w = Window::new(1, 1, 2, 1);
    let img = image(w, &[vec![s(1.0, 0.5, 0.25, 0.1, 0.0)], vec![]]);
    let path = t.file("small.exr");
    let opts = WriteOptions {
        display_window: Some(Window::new(0, 0, 3, 2)),
        ..WriteOptions::default()
    };
    write_deep(&path, &img, &opts).unwrap();
    path
}

/// The sRGB encoding of a linear value in [0, 1].
fn srgb(x: f64) -> f64 {
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

/// The PNG's size, colour type and bit depth, and its samples.
fn read_png(path: &str) -> ((u32, u32), png::ColorType, png::BitDepth, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    (
        (info.width, info.height),
        info.color_type,
        info.bit_depth,
        buf,
    )
}

/// Flat outputs named .png are PNGs of the display window: colour un-premultiplied and
/// sRGB-encoded, alpha kept, transparent outside the data window; 8 bits, or 16.
#[test]
fn flat_outputs_named_png_are_pngs_of_the_display_window() {
    let t = Tmp::new("out-png");
    let input = small(&t);
    let png8 = t.file("f.png");
    ok(&["flatten", &input, "-o", &png8, "-q"]);
    let (size, colour, depth, px) = read_png(&png8);
    assert_eq!(size, (4, 3), "the display window");
    assert_eq!(colour, png::ColorType::Rgba);
    assert_eq!(depth, png::BitDepth::Eight);
    // Pixel (1, 1): premultiplied 0.25, 0.1, 0 at alpha 0.5, straight 0.5, 0.2, 0.
    let at = |x: usize, y: usize| &px[(y * 4 + x) * 4..][..4];
    let q = |v: f64| (v * 255.0).round() as u8;
    assert_eq!(at(1, 1), [q(srgb(0.5)), q(srgb(0.2)), 0, 128]);
    assert_eq!(
        at(0, 0),
        [0, 0, 0, 0],
        "outside the data window: transparent"
    );
    assert_eq!(at(2, 1), [0, 0, 0, 0], "nothing seen: transparent");
    let png16 = t.file("f16.PNG");
    ok(&["flatten", &input, "-o", &png16, "--png-bits", "16", "-q"]);
    let (_, _, depth, px) = read_png(&png16);
    assert_eq!(depth, png::BitDepth::Sixteen);
    let r = u16::from_be_bytes([px[(4 + 1) * 8], px[(4 + 1) * 8 + 1]]);
    assert_eq!(r, (srgb(0.5) * 65535.0).round() as u16);
    // merge --flat, cutout -o, select -o, slice --flat write PNGs the same way.
    let m = t.file("m.exr");
    let mf = t.file("m.png");
    ok(&["merge", &input, &input, "-o", &m, "--flat", &mf, "-q"]);
    assert_eq!(read_png(&mf).0, (4, 3));
}

/// Deep outputs are OpenEXR; flat outputs OpenEXR or PNG; anything else is refused before
/// any work, naming what is written.
#[test]
fn outputs_named_for_another_format_are_refused() {
    let t = Tmp::new("out-names");
    let input = small(&t);
    let err = refused(&["tidy", &input, "-o", &t.file("t.png")], 2);
    assert!(
        err.contains("a deep output is written as OpenEXR: name it .exr"),
        "{err}"
    );
    for name in ["f.tif", "f.jpg", "f"] {
        let err = refused(&["flatten", &input, "-o", &t.file(name)], 2);
        assert!(err.contains("OpenEXR (.exr) or PNG (.png)"), "{err}");
    }
    let err = refused(
        &[
            "merge",
            &input,
            &input,
            "-o",
            &t.file("m.exr"),
            "--flat",
            &t.file("m.tiff"),
        ],
        2,
    );
    assert!(err.contains("m.tiff"), "{err}");
    let err = refused(
        &[
            "cutout",
            &input,
            "--by",
            &input,
            "-o",
            &t.file("c.exr"),
            "--deep",
            &t.file("d.png"),
        ],
        2,
    );
    assert!(err.contains("deep output"), "{err}");
    // Nothing was written.
    let names: Vec<_> = std::fs::read_dir(&t.0)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");
}

/// The compression a flat EXR output is written with: every one reads back to the same
/// values (they are all lossless), and the header says which.
#[test]
fn flat_outputs_take_a_compression() {
    let Some(d) = data_dir() else { return };
    let balls = d
        .join("openexr-images/v2/LowResLeftView/Balls.exr")
        .to_string_lossy()
        .into_owned();
    let t = Tmp::new("out-flat-compression");
    let reference = t.file("zip.exr");
    ok(&["flatten", &balls, "-o", &reference, "-q"]);
    let read = |p: &str| {
        let img = exr::prelude::read_all_flat_layers_from_file(p).unwrap();
        let layer = &img.layer_data[0];
        let values: Vec<(String, Vec<f32>)> = layer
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
            .collect();
        (layer.encoding.compression, values)
    };
    let (compression, want) = read(&reference);
    assert_eq!(compression, exr::compression::Compression::ZIP16);
    use exr::compression::Compression as C;
    for (name, c) in [
        ("none", C::Uncompressed),
        ("rle", C::RLE),
        ("zips", C::ZIP1),
        ("zip", C::ZIP16),
        ("piz", C::PIZ),
    ] {
        let out = t.file(&format!("{name}.exr"));
        ok(&["flatten", &balls, "-o", &out, "--compression", name, "-q"]);
        let (got_c, got) = read(&out);
        assert_eq!(got_c, c, "{name}");
        assert!(got == want, "{name}: the values differ");
        // Beside a deep output, --flat-compression.
        let (m, f) = (
            t.file(&format!("m-{name}.exr")),
            t.file(&format!("mf-{name}.exr")),
        );
        ok(&[
            "merge",
            &balls,
            &balls,
            "-o",
            &m,
            "--flat",
            &f,
            "--flat-compression",
            name,
            "-q",
        ]);
        assert_eq!(read(&f).0, c, "merge --flat-compression {name}");
    }
    let piz = std::fs::metadata(t.file("piz.exr")).unwrap().len();
    let none = std::fs::metadata(t.file("none.exr")).unwrap().len();
    assert!(piz < none, "PIZ {piz} bytes, NONE {none}");
    let err = refused(
        &[
            "flatten",
            &balls,
            "-o",
            &t.file("x.exr"),
            "--compression",
            "b44",
        ],
        2,
    );
    assert!(err.contains("none, rle, zips, zip or piz"), "{err}");
}

/// An existing output that cannot be written (mode 444) is refused as cp refuses it, and
/// left as it was; --force replaces it.
#[test]
fn a_read_only_output_is_refused_unless_forced() {
    use std::os::unix::fs::PermissionsExt;
    let t = Tmp::new("out-read-only");
    let input = small(&t);
    let out = t.file("ro.exr");
    std::fs::write(&out, b"keep me").unwrap();
    std::fs::set_permissions(&out, std::fs::Permissions::from_mode(0o444)).unwrap();
    let err = refused(&["tidy", &input, "-o", &out], 1);
    assert!(
        err.contains("Permission denied") && err.contains("--force"),
        "{err}"
    );
    assert_eq!(std::fs::read(&out).unwrap(), b"keep me");
    ok(&["tidy", &input, "-o", &out, "--force", "-q"]);
    assert_ne!(std::fs::read(&out).unwrap(), b"keep me");
    // Every output is checked, the second of merge too.
    let flat = t.file("ro-flat.exr");
    std::fs::write(&flat, b"keep me").unwrap();
    std::fs::set_permissions(&flat, std::fs::Permissions::from_mode(0o444)).unwrap();
    refused(
        &[
            "merge",
            &input,
            &input,
            "-o",
            &t.file("m.exr"),
            "--flat",
            &flat,
        ],
        1,
    );
    assert!(!t.0.join("m.exr").exists(), "nothing written");
}

/// 1M samples: a write long enough to interrupt.
fn large() -> deepcut::DeepImage {
    let (w, h, k) = (512, 256, 8usize);
    let pixels: Vec<Vec<S>> = (0..w * h)
        .map(|i| {
            (0..k)
                .map(|j| {
                    let v = ((i as usize * k + j) % 97) as f32 / 97.0;
                    s(1.0 + j as f32 + v * 0.5, 0.25, v * 0.25, 0.1, 0.2)
                })
                .collect()
        })
        .collect();
    image(Window::new(0, 0, w - 1, h - 1), &pixels)
}

/// SIGINT and SIGTERM during a write: the temporary file goes, the old output stays, and the
/// status is 128 + the signal (130, 143), as a shell reports it.
#[test]
fn a_signal_during_a_write_removes_the_temporary_file() {
    let t = Tmp::new("out-signals");
    let input = t.file("in.exr");
    let opts = WriteOptions {
        compression: Compression::None,
        ..WriteOptions::default()
    };
    write_deep(&input, &large(), &opts).unwrap();
    let out = t.file("out.exr");
    std::fs::write(&out, b"old").unwrap();
    let temps = || {
        std::fs::read_dir(&t.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains(TEMP_MARKER))
            .count()
    };
    for (signal, code) in [("INT", 130), ("TERM", 143)] {
        let mut child = Command::new(BIN)
            .args([
                "tidy",
                &input,
                "-o",
                &out,
                "--compression",
                "none",
                "-q",
                "--block-rows",
                "1",
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let start = Instant::now();
        while temps() == 0 && start.elapsed() < Duration::from_secs(30) {
            if child.try_wait().unwrap().is_some() {
                break;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        assert!(temps() > 0, "SIG{signal}: no write to interrupt");
        let pid = child.id().to_string();
        let sent = Command::new("kill")
            .args(["-s", signal, &pid])
            .status()
            .unwrap();
        assert!(sent.success());
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(code), "SIG{signal}");
        assert_eq!(temps(), 0, "SIG{signal}: a temporary file is left");
        assert_eq!(
            std::fs::read(&out).unwrap(),
            b"old",
            "SIG{signal}: the old output"
        );
    }
}
