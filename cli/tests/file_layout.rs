//! Files as pipelines write them: deep outputs keep the first input's layout (tiled in, tiled
//! out, at its tile size) unless `--tiles` says otherwise, every output carries the first
//! input's header attributes (custom ones of any type, the part name, the screen attributes),
//! and what deepcut writes is read back by deepcut and by OpenImageIO (`oiiotool --info`) as
//! written. The samples of a tiled output are those of the scanline one, bit for bit.

#[path = "../../tests/common/mod.rs"]
mod common;

use common::data::data_dir;
use common::tmp::Tmp;
use deepcut::exr::{read_deep_part, read_headers, PartSelector, Storage};
use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_deepcut");

fn deepcut(args: &[&str]) {
    let out = Command::new(BIN).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "deepcut {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `oiiotool --info -v` of `path`, or `None` when oiiotool is missing.
fn oiio_info(path: &str) -> Option<String> {
    let out = Command::new("oiiotool")
        .args(["--info", "-v", path])
        .output()
        .ok()?;
    assert!(out.status.success(), "oiiotool reads {path}");
    Some(String::from_utf8_lossy(&out.stdout).into_owned())
}

fn header(path: &str) -> deepcut::exr::PartHeader {
    read_headers(&std::fs::read(path).unwrap())
        .unwrap()
        .remove(0)
}

/// The same window, offsets and channel values (bit for bit) in two files' first deep parts.
fn same_samples(a: &str, b: &str) {
    let (pa, pb) = (
        read_deep_part(a, PartSelector::FirstDeep).unwrap(),
        read_deep_part(b, PartSelector::FirstDeep).unwrap(),
    );
    assert_eq!(pa.window(), pb.window());
    assert_eq!(pa.offsets(), pb.offsets());
    assert_eq!(pa.channels().len(), pb.channels().len());
    for (x, y) in pa.channels().iter().zip(pb.channels()) {
        assert_eq!(x.name, y.name);
        assert_eq!(x.sample_type, y.sample_type);
        let bits = |c: &deepcut::Channel| match &c.data {
            deepcut::ChannelData::Float(v) => v.iter().map(|f| f.to_bits()).collect::<Vec<_>>(),
            deepcut::ChannelData::Uint(v) => v.clone(),
        };
        assert!(bits(x) == bits(y), "channel {}", x.name);
    }
}

fn lowres(d: &Path, f: &str) -> String {
    d.join("openexr-images/v2/LowResLeftView")
        .join(f)
        .to_string_lossy()
        .into_owned()
}

#[test]
fn tiled_outputs_hold_the_scanline_outputs_samples_and_keep_their_layout() {
    let Some(d) = data_dir() else { return };
    let tmp = Tmp::new("layout-tiles");
    let (balls, leaves) = (lowres(&d, "Balls.exr"), lowres(&d, "Leaves.exr"));
    let (scan, tiled) = (tmp.file("scan.exr"), tmp.file("tiled.exr"));
    deepcut(&["tidy", &balls, "-o", &scan, "-q"]);
    for compression in ["none", "rle", "zips"] {
        for tiles in ["64x32", "7x5", "2000x1000"] {
            deepcut(&[
                "tidy",
                &balls,
                "-o",
                &tiled,
                "-q",
                "--tiles",
                tiles,
                "--compression",
                compression,
            ]);
            let Storage::DeepTiled(t) = header(&tiled).storage else {
                panic!("{tiles}: not tiled")
            };
            let (w, h) = tiles.split_once('x').unwrap();
            assert_eq!(
                (t.x_size.to_string(), t.y_size.to_string()),
                (w.into(), h.into())
            );
            same_samples(&scan, &tiled);
            if let Some(info) = oiio_info(&tiled) {
                assert!(
                    info.contains(&format!("tile size: {w} x {h}")),
                    "OpenImageIO sees the tiles: {info}"
                );
            }
        }
    }
    // A tiled first input makes tiled outputs; --tiles none makes scanlines.
    let (merged, merged_scan) = (tmp.file("m.exr"), tmp.file("ms.exr"));
    deepcut(&["tidy", &balls, "-o", &tiled, "-q", "--tiles", "32x16"]);
    deepcut(&["merge", &tiled, &leaves, "-o", &merged, "-q"]);
    assert!(
        matches!(header(&merged).storage, Storage::DeepTiled(t) if (t.x_size, t.y_size) == (32, 16))
    );
    deepcut(&[
        "merge",
        &tiled,
        &leaves,
        "-o",
        &merged_scan,
        "-q",
        "--tiles",
        "none",
    ]);
    assert_eq!(header(&merged_scan).storage, Storage::DeepScanline);
    same_samples(&merged, &merged_scan);
}

#[test]
fn outputs_carry_the_first_inputs_attributes() {
    let Some(d) = data_dir() else { return };
    let tmp = Tmp::new("layout-attributes");
    let (balls, leaves) = (lowres(&d, "Balls.exr"), lowres(&d, "Leaves.exr"));
    let ids = d
        .join("openexr-test-images/objectid.deep.exr")
        .to_string_lossy()
        .into_owned();
    let (m, f) = (tmp.file("m.exr"), tmp.file("f.exr"));
    deepcut(&[
        "merge", &balls, &leaves, "-o", &m, "--flat", &f, "-q", "--tiles", "16x16",
    ]);
    let input = header(&balls);
    let h = header(&m);
    assert_eq!(h.name, input.name, "the part name");
    assert_eq!(h.display_window, input.display_window);
    for a in &input.attributes {
        assert!(h.attributes.contains(a), "{} carried", a.name);
    }
    // The flat output (deepcut reads deep files only) through OpenImageIO.
    for out in [&m, &f] {
        if let Some(info) = oiio_info(out) {
            assert!(info.contains("name: \"rgba.left\""), "{info}");
            assert!(
                info.contains("Copyright: \"Copyright 2012 Weta Digital Ltd\""),
                "{info}"
            );
            assert!(info.contains("view: \"left\""), "{info}");
        }
    }
    // OpenImageIO shows `owner` as Copyright.
    assert!(input.attributes.iter().any(|a| a.name == "owner"));
    // A string vector (the file's object names), through flatten and tidy.
    let (flat, tidy) = (tmp.file("ids-flat.exr"), tmp.file("ids-tidy.exr"));
    deepcut(&["flatten", &ids, "-o", &flat, "-q"]);
    deepcut(&["tidy", &ids, "-o", &tidy, "-q"]);
    let names = header(&ids)
        .attributes
        .into_iter()
        .find(|a| a.name == "objectID")
        .expect("objectid.deep.exr names its objects");
    assert_eq!(names.type_name, "stringvector");
    assert!(header(&tidy).attributes.contains(&names));
    for out in [&flat, &tidy] {
        if let Some(info) = oiio_info(out) {
            assert!(
                info.contains("objectID: \"circle/small,green,3182339638\""),
                "{info}"
            );
        }
    }
}

/// A two-part deep file of `parts` (name, source file), written through the library's
/// multipart writer from the sources' samples.
fn stereo(path: &str, parts: &[(&str, &str)]) {
    use deepcut::exr::{Carried, ChannelInfo, DeepPartSpec, DeepWriter, WriteOptions};
    let images: Vec<deepcut::DeepImage> = parts
        .iter()
        .map(|(_, f)| {
            read_deep_part(f, PartSelector::FirstDeep)
                .unwrap()
                .to_image()
                .unwrap()
        })
        .collect();
    let specs: Vec<DeepPartSpec> = parts
        .iter()
        .zip(&images)
        .map(|((name, _), img)| DeepPartSpec {
            window: img.window(),
            channels: img
                .channels()
                .iter()
                .map(|c| ChannelInfo {
                    name: c.name.clone(),
                    sample_type: c.sample_type,
                })
                .collect(),
            options: WriteOptions {
                // The parts of a multipart file share their display window.
                display_window: Some(deepcut::Window::new(0, 0, 1023, 575)),
                carried: Carried {
                    name: Some(name.to_string()),
                    ..Carried::default()
                },
                ..WriteOptions::default()
            },
        })
        .collect();
    let mut w = DeepWriter::create_multipart(path, &specs).unwrap();
    // Rows of the parts interleaved, as a renderer might write them.
    for (k, img) in images.iter().enumerate().rev() {
        w.write_part_rows(k, img).unwrap();
    }
    w.finish().unwrap().commit().unwrap();
}

/// "Total deep samples in all pixels" per subimage, as OpenImageIO counts them.
fn oiio_totals(path: &str) -> Option<Vec<u64>> {
    let out = Command::new("oiiotool")
        .args(["-a", "--stats", "--info", path])
        .output()
        .ok()?;
    assert!(
        out.status.success(),
        "oiiotool reads {path}: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    Some(
        text.lines()
            .filter_map(|l| l.trim().strip_prefix("Total deep samples in all pixels:"))
            .map(|n| n.trim().parse().unwrap())
            .collect(),
    )
}

fn total(path: &str, part: &str) -> usize {
    read_deep_part(path, PartSelector::Name(part.into()))
        .unwrap()
        .total_samples()
}

#[test]
fn multipart_inputs_give_multipart_outputs_part_by_part() {
    let Some(d) = data_dir() else { return };
    let tmp = Tmp::new("layout-multipart");
    let (balls, leaves, trunks) = (
        lowres(&d, "Balls.exr"),
        lowres(&d, "Leaves.exr"),
        lowres(&d, "Trunks.exr"),
    );
    let (a, b) = (tmp.file("a.exr"), tmp.file("b.exr"));
    stereo(&a, &[("left", &balls), ("right", &leaves)]);
    stereo(&b, &[("left", &trunks), ("right", &balls)]);
    let names = |p: &str| -> Vec<Option<String>> {
        read_headers(&std::fs::read(p).unwrap())
            .unwrap()
            .into_iter()
            .map(|h| h.name)
            .collect()
    };
    let lr = vec![Some("left".to_string()), Some("right".to_string())];
    assert_eq!(names(&a), lr);
    same_samples_part(&a, "left", &balls);
    same_samples_part(&a, "right", &leaves);

    // Every part merged with the part of the same name; the outputs keep the parts.
    let (m, f) = (tmp.file("m.exr"), tmp.file("f.exr"));
    deepcut(&[
        "merge",
        &a,
        &b,
        "-o",
        &m,
        "--flat",
        &f,
        "-q",
        "--block-rows",
        "50",
    ]);
    assert_eq!(names(&m), lr);
    for (part, x, y) in [("left", &balls, &trunks), ("right", &leaves, &balls)] {
        let (one, one_flat) = (tmp.file("one.exr"), tmp.file("one-flat.exr"));
        deepcut(&["merge", x, y, "-o", &one, "--flat", &one_flat, "-q"]);
        same_samples_part(&m, part, &one);
        // --part selects one part of each input: a single-part output.
        let (sel, sel_flat) = (tmp.file("sel.exr"), tmp.file("sel-flat.exr"));
        deepcut(&[
            "merge", &a, &b, "-o", &sel, "--flat", &sel_flat, "-q", "--part", part,
        ]);
        assert_eq!(names(&sel).len(), 1);
        same_samples(&sel, &one);
        assert!(
            common::flat::bits(&sel_flat) == common::flat::bits(&one_flat),
            "{part} flat"
        );
    }
    if let Some(totals) = oiio_totals(&m) {
        assert_eq!(
            totals,
            vec![total(&m, "left") as u64, total(&m, "right") as u64]
        );
    }
    if let Some(info) = oiio_info(&f) {
        assert!(info.contains("subimages: 2"), "{info}");
    }
    // A single-part holdout cuts out every part; an input without the part is an error.
    let c = tmp.file("c.exr");
    deepcut(&["cutout", &a, "--by", &trunks, "-o", &c, "--deep", &m, "-q"]);
    assert_eq!(names(&m), lr);
    let other = tmp.file("other.exr");
    stereo(&other, &[("top", &balls), ("bottom", &leaves)]);
    let out = Command::new(BIN)
        .args(["merge", &a, &other, "-o", &tmp.file("x.exr"), "-q"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("has no part named \"left\""));
    // Parts that OpenEXR would refuse together (display windows differ) are refused.
    use deepcut::exr::{Carried, DeepPartSpec, DeepWriter, WriteOptions};
    let spec = |name: &str, w: deepcut::Window| DeepPartSpec {
        window: w,
        channels: Vec::new(),
        options: WriteOptions {
            carried: Carried {
                name: Some(name.into()),
                ..Carried::default()
            },
            ..WriteOptions::default()
        },
    };
    let parts = [
        spec("a", deepcut::Window::new(0, 0, 3, 3)),
        spec("b", deepcut::Window::new(0, 0, 4, 4)),
    ];
    let err = DeepWriter::create_multipart(tmp.file("bad.exr"), &parts).unwrap_err();
    assert!(err.message().contains("displayWindow"), "{err}");
    let unnamed = [
        spec("a", deepcut::Window::new(0, 0, 3, 3)),
        spec("a", deepcut::Window::new(0, 0, 3, 3)),
    ];
    assert!(DeepWriter::create_multipart(tmp.file("bad.exr"), &unnamed).is_err());
}

/// The part `part` of `multi` holds the samples of `single`'s first deep part.
fn same_samples_part(multi: &str, part: &str, single: &str) {
    let (pa, pb) = (
        read_deep_part(multi, PartSelector::Name(part.into())).unwrap(),
        read_deep_part(single, PartSelector::FirstDeep).unwrap(),
    );
    assert_eq!(pa.window(), pb.window(), "{part}");
    assert_eq!(pa.offsets(), pb.offsets(), "{part}");
    assert!(pa.channels() == pb.channels(), "{part}");
}
