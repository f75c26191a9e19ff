//! OpenEXR's idManifest, written by OpenEXR itself: `cpp_tests/id_manifest_writer.cpp`,
//! compiled here against the installed OpenEXR (skipped without a C++ compiler or OpenEXR),
//! writes a deep file with a manifest of two channel groups and prints what it wrote;
//! `deepcut info` lists those entries and `deepcut select --name` picks exactly the samples
//! whose id the matching entries carry, in the channel of their group.

#[path = "../../tests/common/mod.rs"]
mod common;

use common::tmp::Tmp;
use deepcut::exr::{read_deep_part, IdManifest, PartSelector, ID_MANIFEST_ATTRIBUTE};
use deepcut::ChannelData;
use std::collections::BTreeSet;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_deepcut");

/// What the writer printed: its entries (channel, id, names) and every sample's (id,
/// particleid).
struct Written {
    entries: Vec<(String, u64, String)>,
    samples: Vec<(u32, u32)>,
}

/// Builds and runs the writer into `dir`, or `None` (with a line saying why) when it cannot.
fn write_manifest_file(dir: &Tmp) -> Option<(String, Written)> {
    let flags = Command::new("pkg-config")
        .args(["--cflags", "--libs", "OpenEXR"])
        .output()
        .ok()
        .filter(|o| o.status.success());
    let Some(flags) = flags else {
        println!("OpenEXR (pkg-config OpenEXR) not found: skipped");
        return None;
    };
    let source = common::data::repository().join("cpp_tests/id_manifest_writer.cpp");
    let exe = dir.file("id_manifest_writer");
    let flags = String::from_utf8(flags.stdout).unwrap();
    let built = Command::new("c++")
        .args(["-std=c++17", "-O1", "-o", &exe, source.to_str().unwrap()])
        .args(flags.split_whitespace())
        .output();
    match built {
        Ok(o) if o.status.success() => {}
        Ok(o) => panic!(
            "the writer does not build: {}",
            String::from_utf8_lossy(&o.stderr)
        ),
        Err(_) => {
            println!("no C++ compiler: skipped");
            return None;
        }
    }
    let path = dir.file("ids.exr");
    let out = Command::new(&exe).arg(&path).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let mut w = Written {
        entries: Vec::new(),
        samples: Vec::new(),
    };
    for line in text.lines() {
        let f: Vec<&str> = line.split('\t').collect();
        match f[..] {
            ["PIXEL", _, _, id, pid] => w.samples.push((id.parse().unwrap(), pid.parse().unwrap())),
            [channel, id, names] => {
                w.entries
                    .push((channel.to_string(), id.parse().unwrap(), names.to_string()))
            }
            _ => panic!("unexpected line {line:?}"),
        }
    }
    Some((path, w))
}

fn uints(img: &deepcut::DeepImage, name: &str) -> Vec<u32> {
    match &img.channel(name).unwrap().data {
        ChannelData::Uint(v) => v.clone(),
        _ => panic!("{name} is not UINT"),
    }
}

#[test]
fn openexrs_manifest_is_listed_and_selects_by_name() {
    let tmp = Tmp::new("id-manifest");
    let Some((path, written)) = write_manifest_file(&tmp) else {
        return;
    };
    // The library's reading is what OpenEXR wrote, entry for entry.
    let part = read_deep_part(&path, PartSelector::FirstDeep).unwrap();
    let attr = part
        .header()
        .attributes
        .iter()
        .find(|a| a.name == ID_MANIFEST_ATTRIBUTE)
        .expect("the header carries the idManifest");
    let m = IdManifest::from_attribute(&attr.value).unwrap();
    let read: Vec<(String, u64, String)> = m
        .groups
        .iter()
        .flat_map(|g| {
            g.entries
                .iter()
                .map(|e| (g.channels[0].clone(), e.id, e.text()))
        })
        .collect();
    assert_eq!(read, written.entries);
    assert_eq!(m.groups[0].components, ["model", "material"]);
    assert_eq!(m.groups[0].hash_scheme, "MurmurHash3_32");
    assert_eq!(m.groups[1].hash_scheme, "none");
    assert_eq!(m.groups[0].lifetime, 1, "LIFETIME_SHOT");

    // `info` lists every entry: its id and its names.
    let info = Command::new(BIN).args(["info", &path]).output().unwrap();
    assert!(
        info.status.success(),
        "{}",
        String::from_utf8_lossy(&info.stderr)
    );
    let info = String::from_utf8(info.stdout).unwrap();
    for (_, id, names) in &written.entries {
        assert!(
            info.lines()
                .any(|l| l.split_whitespace().collect::<Vec<_>>() == [&id.to_string(), &names[..]]),
            "info lacks {id} {names}:\n{info}"
        );
    }
    assert!(info.contains("MurmurHash3_32"), "{info}");

    // `select --name`: the deep matte holds exactly the samples of the matching entries.
    let select = |args: &[&str]| -> BTreeSet<(u32, u32)> {
        let (flat, deep) = (tmp.file("matte.exr"), tmp.file("matte-deep.exr"));
        let out = Command::new(BIN)
            .args(["select", &path, "-o", &flat, "--deep", &deep, "-q"])
            .args(args)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let img = read_deep_part(&deep, PartSelector::FirstDeep)
            .unwrap()
            .to_image()
            .unwrap();
        uints(&img, "id")
            .into_iter()
            .zip(uints(&img, "particleid"))
            .collect()
    };
    let expect = |channel: &str, matches: &dyn Fn(&str) -> bool| -> BTreeSet<(u32, u32)> {
        let ids: BTreeSet<u64> = written
            .entries
            .iter()
            .filter(|(c, _, n)| c == channel && matches(n))
            .map(|e| e.1)
            .collect();
        assert!(!ids.is_empty());
        let pick = |s: &(u32, u32)| u64::from(if channel == "id" { s.0 } else { s.1 });
        written
            .samples
            .iter()
            .filter(|s| ids.contains(&pick(s)))
            .copied()
            .collect()
    };
    // Every sample of a chair (a wildcard on the text), then of wood (a component's name).
    assert_eq!(
        select(&["--name", "/set/chair*"]),
        expect("id", &|n| n.starts_with("/set/chair"))
    );
    assert_eq!(
        select(&["--name", "wood"]),
        expect("id", &|n| n.ends_with(",wood"))
    );
    // The particles' group by its channel.
    assert_eq!(
        select(&["--name", "s*", "--id-channel", "particleid"]),
        expect("particleid", &|n| n.starts_with('s'))
    );
    // A name nothing matches is one clear error.
    let out = Command::new(BIN)
        .args([
            "select",
            &path,
            "--name",
            "nobody",
            "-o",
            &tmp.file("n.exr"),
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no object of the manifest matches"), "{err}");

    // A corrupt manifest (a byte of its zlib stream flipped): `select --name` fails with one
    // line naming it, `info` still describes the file and says the manifest is unreadable.
    let mut bytes = std::fs::read(&path).unwrap();
    let key = b"idManifest\0idmanifest\0";
    let at = bytes.windows(key.len()).position(|w| w == key).unwrap() + key.len();
    let size = i32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
    bytes[at + 4 + 8 + size / 2] ^= 0x5a;
    let bad = tmp.file("bad.exr");
    std::fs::write(&bad, &bytes).unwrap();
    let out = Command::new(BIN)
        .args(["select", &bad, "--name", "wood", "-o", &tmp.file("b.exr")])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("idManifest"), "{err}");
    let info = Command::new(BIN).args(["info", &bad]).output().unwrap();
    assert!(info.status.success());
    assert!(String::from_utf8_lossy(&info.stdout).contains("idManifest: unreadable"));
}
