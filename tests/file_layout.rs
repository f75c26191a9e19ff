//! Files as pipelines write them: deep outputs keep the first input's layout (tiled in, tiled
//! out, at its tile size) unless `--tiles` says otherwise, every output carries the first
//! input's header attributes (custom ones of any type, the part name, the screen attributes),
//! and what deepcut writes is read back by deepcut and by OpenImageIO (`oiiotool --info`) as
//! written. The samples of a tiled output are those of the scanline one, bit for bit.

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
