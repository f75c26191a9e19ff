//! The kept fuzzing corpus of the reader (fuzz/corpus/read_deep, minimised by scripts/fuzz.sh)
//! replayed as the fuzz target does: every input gives parts or an error, never a panic, and
//! the parts that make deep images flatten; and the same inputs as files, read by the streaming
//! reader in blocks of rows, also give rows or errors, and the same rows as the whole read.
//! Crashes found by fuzzing are kept there too, so this is their regression test.

use std::path::PathBuf;

#[test]
fn every_kept_reader_input_reads_or_fails_cleanly() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus/read_deep");
    let Ok(entries) = std::fs::read_dir(&dir) else {
        panic!(
            "{} is missing: the kept corpus is part of the repository",
            dir.display()
        );
    };
    let previous = deepcut::set_memory_limit(64 << 20);
    let options = deepcut::Options {
        threads: 1,
        ..deepcut::Options::default()
    };
    let (mut inputs, mut read, mut streamed) = (0, 0, 0);
    for entry in entries {
        let path = entry.unwrap().path();
        let data = std::fs::read(&path).unwrap();
        inputs += 1;
        if let Ok(file) = deepcut::exr::read_deep_file_bytes(&data, 1) {
            read += 1;
            for part in file.parts {
                if let Ok(image) = part.to_image() {
                    let _ = deepcut::flatten(&image, &options);
                }
            }
        }
        streamed += usize::from(read_by_rows(&path));
    }
    deepcut::set_memory_limit(previous);
    println!(
        "[figures] fuzz corpus: {inputs} reader inputs replayed, {read} read as files, \
         {streamed} read whole by rows"
    );
    assert!(inputs > 0, "the kept corpus is empty");
}

/// Reads the first deep part of `path` by blocks of 3 rows; true when every block read, each
/// then equal to the same rows of the whole read.
fn read_by_rows(path: &std::path::Path) -> bool {
    use deepcut::exr::{read_deep_part, DeepReader, PartSelector};
    let Ok(mut reader) = DeepReader::open(path, &PartSelector::FirstDeep) else {
        return false;
    };
    let whole = read_deep_part(path, PartSelector::FirstDeep).ok();
    let w = reader.window();
    let mut all = true;
    for start in (0..w.height()).step_by(3) {
        let rows = start..(start + 3).min(w.height());
        let _ = reader.sample_bytes(rows.clone());
        match (reader.read_rows(rows.clone(), 1), &whole) {
            (Ok(part), Some(whole)) => {
                let p0 = rows.start * w.width();
                let base = whole.offsets()[p0];
                let want: Vec<usize> = whole.offsets()[p0..=rows.end * w.width()]
                    .iter()
                    .map(|o| o - base)
                    .collect();
                assert_eq!(part.offsets(), want.as_slice(), "{}", path.display());
            }
            (Ok(_), None) => {}
            (Err(_), _) => all = false,
        }
    }
    all
}
