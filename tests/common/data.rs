//! Where the shared test data lives: `$DEEPCUT_DATA`, else `../shared/data` beside the
//! repository. Tests that need it say so and skip when it is absent.

use std::path::PathBuf;

/// The repository's root: the library's folder, or the parent of the command's (`cli/`).
pub fn repository() -> PathBuf {
    let here = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    match here.join("src/lib.rs").is_file() {
        true => here,
        false => here.join(".."),
    }
}

/// The data folder, or `None` after printing a line saying it is missing.
pub fn data_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("DEEPCUT_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| repository().join("../shared/data"));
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
