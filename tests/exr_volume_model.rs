//! The `deepcutVolumeModel` attribute: written when asked, read back on the part, refused
//! when its value names no model, and ignored by OpenEXR readers (checked with `oiiotool`).

mod common;

use common::tmp::Tmp;
use common::volumes::{v, volume_image};
use deepcut::exr::{read_deep_part_bytes, write_deep_to_vec, PartSelector, WriteOptions};
use deepcut::{Model, Window};
use std::process::Command;

fn image() -> deepcut::DeepImage {
    let px = vec![v(1.0, 2.0, 0.5, 0.1, 0.2, 0.3)];
    volume_image(Window::new(0, 0, 0, 0), &[px])
}

fn written(model: Option<Model>) -> Vec<u8> {
    let options = WriteOptions {
        volume_model: model,
        ..WriteOptions::default()
    };
    write_deep_to_vec(&image(), &options).unwrap()
}

#[test]
fn the_model_round_trips() {
    for model in [None, Some(Model::Linear), Some(Model::Exponential)] {
        let bytes = written(model);
        let part = read_deep_part_bytes(&bytes, &PartSelector::FirstDeep, 1).unwrap();
        assert_eq!(part.volume_model(), model);
        assert_eq!(part.header().volume_model, model);
    }
    // Unrecorded files carry no attribute at all: their bytes do not mention it.
    let plain = written(None);
    assert!(!plain.windows(18).any(|w| w == b"deepcutVolumeModel"));
}

#[test]
fn an_unknown_model_is_an_error() {
    let mut bytes = written(Some(Model::Linear));
    // Same length, so the attribute size still matches: only the value is wrong.
    let at = bytes.windows(6).position(|w| w == b"linear").unwrap();
    bytes[at..at + 6].copy_from_slice(b"cubic!");
    let e = read_deep_part_bytes(&bytes, &PartSelector::FirstDeep, 1).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("deepcutVolumeModel") && text.contains("cubic!"),
        "{text}"
    );
}

#[test]
fn openexr_readers_accept_the_attribute() {
    let Ok(v) = Command::new("oiiotool").arg("--version").output() else {
        println!("skipped: oiiotool not found (Debian: openimageio-tools)");
        return;
    };
    assert!(v.status.success());
    let tmp = Tmp::new("volume-model-oiio");
    let path = tmp.file("linear.exr");
    std::fs::write(&path, written(Some(Model::Linear))).unwrap();
    let out = Command::new("oiiotool")
        .args(["--info", "-v", &path])
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{said}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // OpenEXR keeps unknown string attributes as metadata.
    assert!(
        said.contains("deepcutVolumeModel") && said.contains("linear"),
        "{said}"
    );
}
