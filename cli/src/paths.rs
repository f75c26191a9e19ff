//! Refusing a command whose output would replace one of its inputs, or whose two outputs are
//! one file, before any work: either would lose a file the user meant to keep.

use crate::args::{Failure, Parsed};
use std::path::{Path, PathBuf};

/// The files a command reads (inputs and holdouts) and the ones it writes, checked pairwise.
pub fn check_distinct(p: &Parsed) -> Result<(), Failure> {
    let outputs: Vec<&String> = [&p.output, &p.flat, &p.deep]
        .into_iter()
        .flatten()
        .collect();
    for (i, out) in outputs.iter().enumerate() {
        for input in p.inputs.iter().chain(&p.by) {
            if same_file(out, input) {
                return Err(Failure::Usage(format!(
                    "the output {out} is also an input: write the result to another file"
                )));
            }
        }
        if let Some(other) = outputs[i + 1..].iter().find(|o| same_file(out, o)) {
            return Err(Failure::Usage(format!(
                "{out} and {other} are one file: give each output its own name"
            )));
        }
    }
    Ok(())
}

/// Whether two paths name one file: the same canonical path, or (on Unix) the same device
/// and inode, which also catches hard links. A file that does not exist yet is compared by
/// its folder's canonical path and its name.
fn same_file(a: &str, b: &str) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            return x.dev() == y.dev() && x.ino() == y.ino();
        }
    }
    match (identity(Path::new(a)), identity(Path::new(b))) {
        (Some(x), Some(y)) => x == y,
        _ => false,
    }
}

fn identity(p: &Path) -> Option<PathBuf> {
    if let Ok(c) = p.canonicalize() {
        return Some(c);
    }
    let dir = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    Some(dir.canonicalize().ok()?.join(p.file_name()?))
}
