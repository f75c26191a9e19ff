//! Hostile files: every file of openexr-images/Damaged is refused with an error, quickly,
//! under a low memory limit, and never panics, whole or read by blocks of rows.

mod common;

use common::data::data_dir;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Damaged files that OpenEXR itself reads without error (checked with DeepTiledInputPart
/// reading every tile): deepcut may read them as deep files too, but not as images.
const READ_BY_OPENEXR: &[&str] = &["imf_test_deep_tile_file_fuzz_broken_exr"];

#[test]
fn damaged_files_are_refused_quickly_without_panics() {
    let Some(dir) = data_dir() else { return };
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir.join("openexr-images/Damaged"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(files.len() >= 19);
    let previous = deepcut::set_memory_limit(256 << 20);
    let mut failures = Vec::new();
    for path in &files {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let bytes = std::fs::read(path).unwrap();
        let start = Instant::now();
        let outcome = std::panic::catch_unwind(|| {
            (
                deepcut::exr::read_deep_file_bytes(&bytes, 0).map(|_| ()),
                deepcut::exr::read_deep_bytes(&bytes, deepcut::exr::PartSelector::FirstDeep)
                    .map(|_| ()),
                deepcut::exr::read_headers(&bytes).map(|_| ()),
                by_rows(path),
            )
        });
        let elapsed = start.elapsed();
        match outcome {
            Err(_) => failures.push(format!("{name}: panicked")),
            Ok((_, _, _, Ok(()))) => failures.push(format!("{name}: accepted by rows")),
            Ok((file, image, _headers, _)) => match (&file, &image) {
                (Err(a), Err(b)) => println!("{name}: {:?}: {a} / {b}", a.kind()),
                // OpenEXR 3.1.5 reads this one whole (its uncompressed partial tiles store
                // count tables at the full tile size); it is refused as an image (no Z).
                (Ok(()), Err(b)) if READ_BY_OPENEXR.contains(&name.as_str()) => {
                    println!("{name}: read as a deep file, as OpenEXR does; as an image: {b}")
                }
                _ => failures.push(format!("{name}: accepted ({file:?}, {image:?})")),
            },
        }
        if elapsed > Duration::from_millis(500) {
            failures.push(format!("{name}: took {elapsed:?}"));
        }
    }
    deepcut::set_memory_limit(previous);
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Reads every row of the first deep part of `path` as images, 16 rows at a time.
fn by_rows(path: &std::path::Path) -> deepcut::Result<()> {
    use deepcut::exr::{read_block, DeepReader, PartSelector};
    let mut reader = DeepReader::open(path, &PartSelector::FirstDeep)?;
    let w = reader.window();
    for y in (w.y_min..=w.y_max).step_by(16) {
        let end = y.saturating_add(16).min(w.y_max.saturating_add(1));
        read_block(&mut reader, y..end, deepcut::ValuePolicy::Reject, 0)?;
    }
    Ok(())
}
