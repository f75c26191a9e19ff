//! Deep EXR reading and round trips on real files that deepcut did not write.

mod common;

use common::data::data_dir;
use deepcut::exr::{
    read_deep_file_bytes, read_deep_part_bytes, write_deep_part_to_vec, write_deep_to_vec,
    write_flat_to_vec, write_flat_to_vec_with, Compression, DeepPart, FlatType, FlatWriteOptions,
    PartSelector, Storage, WriteOptions,
};
use deepcut::{ChannelData, ErrorKind, SampleType};
use std::path::PathBuf;

/// The deep files of the data set, with the folder they come from.
fn deep_files(dir: &std::path::Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    for sub in ["openexr-images/v2/LowResLeftView", "openexr-test-images"] {
        for e in std::fs::read_dir(dir.join(sub)).unwrap() {
            let p = e.unwrap().path();
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            if name.ends_with(".exr") && name != "composited.exr" {
                files.push(p);
            }
        }
    }
    files.sort();
    files
}

/// Every sample of every channel, bit for bit, and the counts.
fn assert_same(a: &DeepPart, b: &DeepPart, what: &str) {
    assert_eq!(a.window(), b.window(), "{what}: window");
    assert_eq!(a.offsets(), b.offsets(), "{what}: counts");
    assert_eq!(
        a.channels().len(),
        b.channels().len(),
        "{what}: channel count"
    );
    for (x, y) in a.channels().iter().zip(b.channels()) {
        assert_eq!(x.name, y.name, "{what}");
        assert_eq!(x.sample_type, y.sample_type, "{what}: {}", x.name);
        match (&x.data, &y.data) {
            (ChannelData::Float(u), ChannelData::Float(v)) => {
                let bits = |s: &[f32]| s.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
                assert!(bits(u) == bits(v), "{what}: channel {} differs", x.name);
            }
            (ChannelData::Uint(u), ChannelData::Uint(v)) => {
                assert!(u == v, "{what}: channel {} differs", x.name)
            }
            _ => panic!("{what}: channel {} changed kind", x.name),
        }
    }
}

#[test]
fn every_real_deep_file_reads_sanely() {
    let Some(dir) = data_dir() else { return };
    let files = deep_files(&dir);
    assert!(
        files.len() >= 8,
        "expected the 3 LowRes and 5 test-image files"
    );
    for path in files {
        let bytes = std::fs::read(&path).unwrap();
        let file = read_deep_file_bytes(&bytes, 0).unwrap_or_else(|e| panic!("{path:?}: {e}"));
        assert_eq!(file.parts.len(), 1, "{path:?}");
        let part = &file.parts[0];
        let h = part.header();
        assert_eq!(h.storage, Storage::DeepScanline);
        assert_eq!(h.compression, Compression::Zips);
        let w = part.window();
        assert_eq!(part.offsets().len(), w.width() * w.height() + 1);
        let max = part.counts().max().unwrap();
        assert_eq!(part.counts().sum::<usize>(), part.total_samples());
        assert!(part.total_samples() > 0, "{path:?}");
        let names: Vec<&str> = part.channels().iter().map(|c| c.name.as_str()).collect();
        let mut sorted = names.clone();
        sorted.sort();
        assert_eq!(names, sorted, "{path:?}: channels in name order");
        let ty = |n: &str| {
            part.channels()
                .iter()
                .find(|c| c.name == n)
                .map(|c| c.sample_type)
        };
        let lowres = path.to_string_lossy().contains("LowResLeftView");
        if lowres {
            assert_eq!(names, ["A", "B", "G", "R", "Z"], "{path:?}");
            assert_eq!(ty("Z"), Some(SampleType::Float));
            assert_eq!(ty("A"), Some(SampleType::Half));
            assert_eq!(h.display_window.width(), 1024);
            assert_eq!(h.display_window.height(), 576);
            assert!(
                max <= 2,
                "{path:?}: at most 2 samples per pixel, found {max}"
            );
        } else {
            assert_eq!((w.width(), w.height()), (256, 256), "{path:?}");
            assert_eq!(ty("Z"), Some(SampleType::Half), "{path:?}");
            let uints = part
                .channels()
                .iter()
                .filter(|c| c.sample_type == SampleType::Uint);
            assert!(uints.count() >= 1, "{path:?}: UINT id channels");
        }
        for c in part.channels() {
            if let ChannelData::Float(v) = &c.data {
                if c.name == "Z" || c.name == "A" {
                    assert!(v.iter().all(|x| x.is_finite()), "{path:?}: {}", c.name);
                }
            }
        }
        println!(
            "{}: window {:?}, {} samples (max {max}/pixel), channels {}",
            path.file_name().unwrap().to_string_lossy(),
            w,
            part.total_samples(),
            part.channels()
                .iter()
                .map(|c| format!("{}:{:?}", c.name, c.sample_type))
                .collect::<Vec<_>>()
                .join(" ")
        );
        if lowres {
            let img = file.parts[0].clone().to_image().unwrap();
            assert_eq!(img.total_samples(), part.total_samples());
        }
    }
}

#[test]
fn real_files_round_trip_bit_exactly_in_every_compression() {
    let Some(dir) = data_dir() else { return };
    for path in deep_files(&dir) {
        let bytes = std::fs::read(&path).unwrap();
        let part = read_deep_part_bytes(&bytes, &PartSelector::FirstDeep, 0).unwrap();
        let one_thread = read_deep_part_bytes(&bytes, &PartSelector::Index(0), 1).unwrap();
        assert_same(&part, &one_thread, "1 thread vs all");
        for compression in [Compression::None, Compression::Rle, Compression::Zips] {
            let options = WriteOptions {
                compression,
                ..WriteOptions::default()
            };
            let written = write_deep_part_to_vec(&part, &options).unwrap();
            let back = read_deep_part_bytes(&written, &PartSelector::FirstDeep, 0)
                .unwrap_or_else(|e| panic!("{path:?} {compression:?}: {e}"));
            assert_eq!(back.header().compression, compression);
            assert_same(&part, &back, &format!("{path:?} {compression:?}"));
            let serial = WriteOptions {
                threads: 1,
                ..options.clone()
            };
            assert!(written == write_deep_part_to_vec(&part, &serial).unwrap());
        }
        if let Ok(img) = part.clone().to_image() {
            let written = write_deep_to_vec(&img, &WriteOptions::default()).unwrap();
            let back = read_deep_part_bytes(&written, &PartSelector::FirstDeep, 0).unwrap();
            assert_same(&part, &back, &format!("{path:?} via DeepImage"));
        }
    }
}

/// The flat results of the real files: the same bytes whatever the thread count.
#[test]
fn flat_files_of_real_scenes_have_the_same_bytes_on_any_thread_count() {
    let Some(dir) = data_dir() else { return };
    let mut written = 0;
    for path in deep_files(&dir) {
        let bytes = std::fs::read(&path).unwrap();
        let part = read_deep_part_bytes(&bytes, &PartSelector::FirstDeep, 0).unwrap();
        let Ok(img) = part.to_image() else { continue };
        let flat = deepcut::flatten(&img, &deepcut::Options::default()).unwrap();
        for ty in [FlatType::Half, FlatType::Float] {
            let on = |threads| FlatWriteOptions {
                ty,
                display_window: None,
                threads,
                ..Default::default()
            };
            let one = write_flat_to_vec_with(&flat, &on(1)).unwrap();
            for threads in [2, 3] {
                let other = write_flat_to_vec_with(&flat, &on(threads)).unwrap();
                assert!(
                    one == other,
                    "{path:?} {ty:?}: 1 and {threads} threads differ"
                );
            }
            assert!(
                one == write_flat_to_vec(&flat, ty).unwrap(),
                "{path:?} {ty:?}"
            );
            written += 1;
        }
    }
    assert!(written >= 6, "only {written} flat files written");
}

#[test]
fn a_flat_file_is_refused_clearly() {
    let Some(dir) = data_dir() else { return };
    let path = dir.join("openexr-images/v2/LowResLeftView/composited.exr");
    let bytes = std::fs::read(path).unwrap();
    let e = read_deep_part_bytes(&bytes, &PartSelector::FirstDeep, 0).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Unsupported);
    assert!(e.message().contains("flat"), "{e}");
}
