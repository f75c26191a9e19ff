//! Any bytes given to the deep EXR reader give parts or an error, never a panic; the parts
//! that make deep images convert and flatten without panicking either.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::sync::Once;

static LIMIT: Once = Once::new();

fuzz_target!(|data: &[u8]| {
    // Well under libFuzzer's -rss_limit_mb=2048: a file claiming huge sizes must be refused
    // with OutOfMemory, not make the process grow past the limit.
    LIMIT.call_once(|| {
        deepcut::set_memory_limit(64 << 20);
    });
    let Ok(file) = deepcut::exr::read_deep_file_bytes(data, 1) else {
        return;
    };
    let options = deepcut::Options {
        threads: 1,
        ..deepcut::Options::default()
    };
    for part in file.parts {
        if let Ok(image) = part.to_image() {
            let _ = deepcut::flatten(&image, &options);
        }
    }
});
