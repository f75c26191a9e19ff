//! Temporary folders for tests that write files (the shared data is read-only).

use std::path::PathBuf;

/// A temporary folder, removed when dropped.
pub struct Tmp(pub PathBuf);

impl Tmp {
    /// A fresh folder named after `tag` and this process.
    pub fn new(tag: &str) -> Tmp {
        let p = std::env::temp_dir().join(format!("deepcut-test-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        Tmp(p)
    }

    /// The path of `name` inside the folder.
    pub fn file(&self, name: &str) -> String {
        self.0.join(name).to_string_lossy().into_owned()
    }
}

impl Drop for Tmp {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}
