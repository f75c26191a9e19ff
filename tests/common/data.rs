//! Where the shared test data lives: `$DEEPCUT_DATA`, else `../shared/data` beside the
//! repository. Tests that need it say so and skip when it is absent.

use std::path::PathBuf;

/// The data folder, or `None` after printing a line saying it is missing.
pub fn data_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("DEEPCUT_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data"));
    if dir.is_dir() {
        Some(dir)
    } else {
        println!(
            "test data not found at {} (set DEEPCUT_DATA): skipped",
            dir.display()
        );
        None
    }
}
