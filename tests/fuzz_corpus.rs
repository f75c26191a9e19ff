//! The kept fuzzing corpus of the reader (fuzz/corpus/read_deep, minimised by scripts/fuzz.sh)
//! replayed as the fuzz target does: every input gives parts or an error, never a panic, and
//! the parts that make deep images flatten. Crashes found by fuzzing are kept there too, so
//! this is their regression test.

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
    let (mut inputs, mut read) = (0, 0);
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
    }
    deepcut::set_memory_limit(previous);
    println!("[figures] fuzz corpus: {inputs} reader inputs replayed, {read} read as files");
    assert!(inputs > 0, "the kept corpus is empty");
}
