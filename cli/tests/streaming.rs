//! Block-by-block files against whole ones: the streaming reader gives the rows the whole-part
//! reader gives, the streaming writers give the bytes the whole-image writers give, and every
//! file command gives the same bytes whatever its block size (`--block-rows`), on the shared
//! real files. Equality is exact: each operation treats each pixel on its own, so no
//! tolerance applies.

#[path = "../../tests/common/mod.rs"]
mod common;

use common::data::data_dir;
use common::tmp::Tmp;
use deepcut::exr::{
    plan_blocks, read_block, read_deep_part, write_deep_to_vec, write_flat_to_vec_with, Carried,
    ChannelInfo, DeepImageState, DeepReader, DeepWriter, FlatType, FlatWriteOptions, FlatWriter,
    PartSelector, WriteOptions,
};
use deepcut::{DeepImage, Options, ValuePolicy, Window};
use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_deepcut");

/// Every deep file of the shared data (the LowRes scene and the test images).
fn deep_files(d: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for dir in ["openexr-images/v2/LowResLeftView", "openexr-test-images"] {
        for e in std::fs::read_dir(d.join(dir)).unwrap() {
            let p = e.unwrap().path();
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            if name.ends_with(".exr") && name != "composited.exr" {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// Block sizes that cut files everywhere: single rows, odd sizes, and a flat block and more.
const BLOCK_ROWS: [usize; 4] = [1, 7, 16, 37];

/// Rows `start..end` of `height` in blocks of `n`.
fn blocks(height: usize, n: usize) -> Vec<std::ops::Range<usize>> {
    (0..height)
        .step_by(n)
        .map(|r| r..(r + n).min(height))
        .collect()
}

fn channel_infos(img: &DeepImage) -> Vec<ChannelInfo> {
    img.channels()
        .iter()
        .map(|c| ChannelInfo {
            name: c.name.clone(),
            sample_type: c.sample_type,
        })
        .collect()
}

#[test]
fn reading_by_rows_gives_the_whole_parts_rows() {
    let Some(d) = data_dir() else { return };
    for path in deep_files(&d) {
        let whole = read_deep_part(&path, PartSelector::FirstDeep).unwrap();
        let w = whole.window();
        let mut reader = DeepReader::open(&path, &PartSelector::FirstDeep).unwrap();
        assert_eq!(reader.header(), whole.header());
        for n in BLOCK_ROWS {
            for rows in blocks(w.height(), n) {
                let part = reader.read_rows(rows.clone(), 1).unwrap();
                let pw = part.window();
                assert_eq!(
                    (pw.y_min, pw.y_max),
                    (w.y_min + rows.start as i32, w.y_min + rows.end as i32 - 1)
                );
                let (p0, p1) = (rows.start * w.width(), rows.end * w.width());
                let base = whole.offsets()[p0];
                let want: Vec<usize> = whole.offsets()[p0..=p1].iter().map(|o| o - base).collect();
                assert_eq!(
                    part.offsets(),
                    want.as_slice(),
                    "{} rows {rows:?}",
                    path.display()
                );
                let end = whole.offsets()[p1];
                for (a, b) in part.channels().iter().zip(whole.channels()) {
                    assert_eq!(a.name, b.name);
                    let same = match (&a.data, &b.data) {
                        (deepcut::ChannelData::Float(x), deepcut::ChannelData::Float(y)) => {
                            x.iter()
                                .zip(&y[base..end])
                                .all(|(p, q)| p.to_bits() == q.to_bits())
                                && x.len() == end - base
                        }
                        (deepcut::ChannelData::Uint(x), deepcut::ChannelData::Uint(y)) => {
                            x.as_slice() == &y[base..end]
                        }
                        _ => false,
                    };
                    assert!(same, "{} channel {} rows {rows:?}", path.display(), a.name);
                }
            }
        }
        assert!(reader.read_rows(0..w.height() + 1, 1).is_err());
        assert!(reader.read_rows(3..3, 1).is_err());
    }
}

#[test]
fn writing_by_rows_gives_the_whole_images_bytes() {
    let Some(d) = data_dir() else { return };
    let tmp = Tmp::new("stream-write");
    let o = Options::default();
    for path in deep_files(&d) {
        let whole = read_deep_part(&path, PartSelector::FirstDeep)
            .unwrap()
            .to_image()
            .unwrap();
        let w = whole.window();
        let flat_whole = deepcut::flatten(&whole, &o).unwrap();
        let carried = Carried::from_header(
            read_deep_part(&path, PartSelector::FirstDeep)
                .unwrap()
                .header(),
        );
        for (k, n) in BLOCK_ROWS.into_iter().enumerate() {
            let state = [
                None,
                Some(DeepImageState::Messy),
                Some(DeepImageState::Sorted),
                Some(DeepImageState::Tidy),
            ][k];
            // Scanlines, and tiles that blocks of rows cut in every way.
            let tile_size = [None, Some((16, 8)), Some((7, 5)), Some((64, 64))][k];
            let options = WriteOptions {
                deep_image_state: state,
                display_window: Some(Window::new(-5, -6, 2000, 1000)),
                tile_size,
                carried: carried.clone(),
                ..WriteOptions::default()
            };
            let flat_options = FlatWriteOptions {
                ty: if k % 2 == 0 {
                    FlatType::Half
                } else {
                    FlatType::Float
                },
                channel_types: vec![("Z".into(), FlatType::Float)],
                display_window: None,
                threads: 0,
                carried: carried.clone(),
                ..FlatWriteOptions::default()
            };
            let (deep_path, flat_path) = (tmp.file("d.exr"), tmp.file("f.exr"));
            let mut reader = DeepReader::open(&path, &PartSelector::FirstDeep).unwrap();
            let mut deep =
                DeepWriter::create(&deep_path, w, &channel_infos(&whole), &options).unwrap();
            let mut flat = None;
            for rows in blocks(w.height(), n) {
                let block = reader.read_rows(rows, 0).unwrap().to_image().unwrap();
                deep.write_rows(&block).unwrap();
                let f = deepcut::flatten(&block, &o).unwrap();
                let writer = flat.get_or_insert_with(|| {
                    FlatWriter::create(
                        &flat_path,
                        w,
                        f.channel_names(),
                        f.id_names(),
                        &flat_options,
                    )
                    .unwrap()
                });
                writer.write_rows(&f).unwrap();
            }
            if state.is_none() {
                assert!(deep.set_deep_image_state(DeepImageState::Tidy).is_err());
            }
            deep.finish().unwrap().commit().unwrap();
            flat.unwrap().finish().unwrap().commit().unwrap();
            let want = write_deep_to_vec(&whole, &options).unwrap();
            assert!(
                std::fs::read(&deep_path).unwrap() == want,
                "{} deep, blocks of {n}",
                path.display()
            );
            let want = write_flat_to_vec_with(&flat_whole, &flat_options).unwrap();
            assert!(
                std::fs::read(&flat_path).unwrap() == want,
                "{} flat, blocks of {n}",
                path.display()
            );
        }
    }
}

#[test]
fn a_state_set_at_the_end_is_the_one_recorded() {
    let Some(d) = data_dir() else { return };
    let tmp = Tmp::new("stream-state");
    let path = d.join("openexr-images/v2/LowResLeftView/Balls.exr");
    let whole = read_deep_part(&path, PartSelector::FirstDeep)
        .unwrap()
        .to_image()
        .unwrap();
    // A carried attribute, before deepImageState in name order, whose value holds the bytes
    // of that attribute's own start: the state written is the attribute's, not these.
    let mut lookalike = b"deepImageState\0deepImageState\0".to_vec();
    lookalike.extend_from_slice(&1i32.to_le_bytes());
    lookalike.push(0);
    let carried = Carried {
        attributes: vec![deepcut::exr::Attribute {
            name: "comments".into(),
            type_name: "string".into(),
            value: lookalike.clone(),
        }],
        ..Carried::default()
    };
    let mut options = WriteOptions {
        deep_image_state: Some(DeepImageState::Messy),
        carried,
        ..WriteOptions::default()
    };
    let out = tmp.file("s.exr");
    let mut w = DeepWriter::create(&out, whole.window(), &channel_infos(&whole), &options).unwrap();
    w.write_rows(&whole).unwrap();
    w.set_deep_image_state(DeepImageState::Sorted).unwrap();
    w.finish().unwrap().commit().unwrap();
    options.deep_image_state = Some(DeepImageState::Sorted);
    assert!(std::fs::read(&out).unwrap() == write_deep_to_vec(&whole, &options).unwrap());
    let back = read_deep_part(&out, PartSelector::FirstDeep).unwrap();
    assert_eq!(back.header().deep_image_state, Some(DeepImageState::Sorted));
    assert_eq!(
        back.header().attributes[0].value,
        lookalike,
        "the lookalike is untouched"
    );
}

#[test]
fn writers_refuse_rows_out_of_order_and_unfinished_files() {
    let Some(d) = data_dir() else { return };
    let tmp = Tmp::new("stream-refuse");
    let path = d.join("openexr-images/v2/LowResLeftView/Trunks.exr");
    let mut reader = DeepReader::open(&path, &PartSelector::FirstDeep).unwrap();
    let w = reader.window();
    let first = reader.read_rows(0..4, 1).unwrap().to_image().unwrap();
    let later = reader.read_rows(8..12, 1).unwrap().to_image().unwrap();
    let out = tmp.file("r.exr");
    let mut deep =
        DeepWriter::create(&out, w, &channel_infos(&first), &WriteOptions::default()).unwrap();
    assert!(deep.write_rows(&later).is_err(), "a gap is refused");
    deep.write_rows(&first).unwrap();
    assert!(deep.write_rows(&first).is_err(), "rows again are refused");
    let err = deep.finish().unwrap_err();
    assert!(err.message().contains("were not written"), "{err}");
    assert!(
        !Path::new(&out).exists(),
        "nothing is left under the final name"
    );
    assert_eq!(
        std::fs::read_dir(&tmp.0).unwrap().count(),
        0,
        "nor a temporary file"
    );
    let flat = deepcut::flatten(&first, &Options::default()).unwrap();
    let mut fw = FlatWriter::create(
        &out,
        w,
        flat.channel_names(),
        flat.id_names(),
        &FlatWriteOptions::default(),
    )
    .unwrap();
    fw.write_rows(&flat).unwrap();
    let flat_later = deepcut::flatten(&later, &Options::default()).unwrap();
    assert!(fw.write_rows(&flat_later).is_err());
    assert!(fw.finish().is_err());
    assert_eq!(std::fs::read_dir(&tmp.0).unwrap().count(), 0);
}

#[test]
fn blocks_cover_the_window_within_the_budget() {
    let Some(d) = data_dir() else { return };
    let lowres = d.join("openexr-images/v2/LowResLeftView");
    let mut readers: Vec<DeepReader> = ["Balls.exr", "Leaves.exr", "Trunks.exr"]
        .iter()
        .map(|f| DeepReader::open(lowres.join(f), &PartSelector::FirstDeep).unwrap())
        .collect();
    let window = readers
        .iter()
        .fold(Window::EMPTY, |w, r| w.union(&r.window()));
    let mut refs: Vec<&mut DeepReader> = readers.iter_mut().collect();
    for budget in [1u64, 1 << 20, 8 << 20, u64::MAX] {
        let planned = plan_blocks(&mut refs, window, None, budget).unwrap();
        assert_eq!(planned.first().unwrap().start, window.y_min);
        assert_eq!(planned.last().unwrap().end, window.y_max + 1);
        for pair in planned.windows(2) {
            assert_eq!(pair[0].end, pair[1].start);
        }
        for b in &planned {
            // Each input's rows of the block, in its own window: samples and pixels.
            let mut bytes = 0;
            for r in refs.iter_mut() {
                let w = r.window();
                let (lo, hi) = (b.start.max(w.y_min), b.end.min(w.y_max + 1));
                if lo < hi {
                    let rows = (lo - w.y_min) as usize..(hi - w.y_min) as usize;
                    let pixels = (rows.len() * w.width()) as u64;
                    bytes += r.sample_bytes(rows).unwrap() + pixels * 24;
                }
            }
            assert!(
                b.len() == 1 || bytes <= budget,
                "block {b:?}: {bytes} > {budget}"
            );
        }
        match budget {
            1 => assert_eq!(planned.len(), window.height()),
            u64::MAX => assert_eq!(planned.len(), 1),
            _ => assert!(planned.len() > 1 && planned.len() < window.height()),
        }
    }
    let fixed = plan_blocks(&mut refs, window, Some(100), 0).unwrap();
    assert_eq!(fixed.len(), window.height().div_ceil(100));
    assert!(plan_blocks(&mut refs, window, Some(0), 0).is_err());
    // A block beyond an input's rows is empty for it, over its columns.
    let r = &mut readers[0];
    let w = r.window();
    let (img, _) = read_block(r, w.y_max + 1..w.y_max + 4, ValuePolicy::Reject, 1).unwrap();
    assert_eq!(
        img.window(),
        Window::new(w.x_min, w.y_max + 1, w.x_max, w.y_max + 3)
    );
    assert_eq!(img.total_samples(), 0);
}

/// `deepcut ARGS`, asserting success.
fn deepcut(args: &[&str]) {
    let out = Command::new(BIN).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "deepcut {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn every_streamed_command_writes_the_same_bytes_for_any_block_size() {
    let Some(d) = data_dir() else { return };
    let tmp = Tmp::new("stream-cli");
    let low = |f: &str| {
        d.join("openexr-images/v2/LowResLeftView")
            .join(f)
            .to_string_lossy()
            .into_owned()
    };
    let test = |f: &str| {
        d.join("openexr-test-images")
            .join(f)
            .to_string_lossy()
            .into_owned()
    };
    let (balls, leaves, trunks) = (low("Balls.exr"), low("Leaves.exr"), low("Trunks.exr"));
    let (multi, ids) = (test("multivariate.deep.exr"), test("objectid.deep.exr"));
    let (o1, o2) = (tmp.file("o1.exr"), tmp.file("o2.exr"));
    // A tiled input (tiles 32 x 8), so that blocks cut rows of tiles too.
    let tiled = tmp.file("tiled.exr");
    deepcut(&["tidy", &balls, "-o", &tiled, "-q", "--tiles", "32x8"]);
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (
            vec!["merge", &balls, &leaves, &trunks, "-o", &o1, "--flat", &o2],
            vec![&o1, &o2],
        ),
        (
            vec![
                "cutout", &leaves, "--by", &balls, "--by", &trunks, "-o", &o1, "--deep", &o2,
            ],
            vec![&o1, &o2],
        ),
        (
            vec!["flatten", &ids, "-o", &o1, "--empty-depth", "1e30"],
            vec![&o1],
        ),
        (vec!["tidy", &multi, "-o", &o1], vec![&o1]),
        (
            vec!["compress", &trunks, "-o", &o1, "--tolerance", "0.002"],
            vec![&o1],
        ),
        (
            vec![
                "reduce",
                &balls,
                "-o",
                &o1,
                "--cull",
                "0.99",
                "--drop",
                "0.01",
                "--consolidate",
                "0.5",
            ],
            vec![&o1],
        ),
        (
            vec![
                "merge", &multi, &ids, "-o", &o1, "--flat", &o2, "--model", "linear",
            ],
            vec![&o1, &o2],
        ),
        (
            vec!["merge", &tiled, &leaves, "-o", &o1, "--flat", &o2],
            vec![&o1, &o2],
        ),
        (vec!["flatten", &tiled, "-o", &o1], vec![&o1]),
        (vec!["tidy", &multi, "-o", &o1, "--tiles", "7x5"], vec![&o1]),
    ];
    for (args, outputs) in cases {
        let mut first: Option<Vec<Vec<u8>>> = None;
        for rows in ["0", "1", "5", "16", "auto"] {
            let mut a = args.clone();
            a.push("-q");
            if rows != "auto" {
                a.extend(["--block-rows", rows]);
            }
            deepcut(&a);
            let bytes: Vec<Vec<u8>> = outputs.iter().map(|o| std::fs::read(o).unwrap()).collect();
            match &first {
                None => first = Some(bytes),
                Some(f) => assert!(
                    *f == bytes,
                    "{args:?}: --block-rows {rows} differs from the whole image"
                ),
            }
        }
    }
}

#[test]
fn a_streamed_merge_is_the_in_memory_merge() {
    let Some(d) = data_dir() else { return };
    let tmp = Tmp::new("stream-memory");
    let paths: Vec<PathBuf> = ["Balls.exr", "Leaves.exr", "Trunks.exr"]
        .iter()
        .map(|f| d.join("openexr-images/v2/LowResLeftView").join(f))
        .collect();
    let images: Vec<DeepImage> = paths
        .iter()
        .map(|p| {
            read_deep_part(p, PartSelector::FirstDeep)
                .unwrap()
                .to_image()
                .unwrap()
        })
        .collect();
    let refs: Vec<&DeepImage> = images.iter().collect();
    let merged = deepcut::merge(&refs, &Options::default()).unwrap();
    let display = read_deep_part(&paths[0], PartSelector::FirstDeep)
        .unwrap()
        .header()
        .display_window;
    let want = write_deep_to_vec(
        &merged,
        &WriteOptions {
            display_window: Some(display),
            // The command records no deepImageState (FileOptions::record_state).
            deep_image_state: None,
            carried: Carried::from_header(
                read_deep_part(&paths[0], PartSelector::FirstDeep)
                    .unwrap()
                    .header(),
            ),
            ..WriteOptions::default()
        },
    )
    .unwrap();
    let out = tmp.file("m.exr");
    let p: Vec<String> = paths
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    deepcut(&[
        "merge",
        &p[0],
        &p[1],
        &p[2],
        "-o",
        &out,
        "-q",
        "--block-rows",
        "3",
    ]);
    assert!(std::fs::read(&out).unwrap() == want);
}
