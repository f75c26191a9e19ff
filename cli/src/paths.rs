//! The files a command line names. Every option or argument that names a file has one of
//! these types, [`InFile`] and [`MaskFile`] (read), [`DeepFile`], [`FlatFile`] and
//! [`PlyFile`] (written): from those types
//! alone, whatever the option, [`files`] finds every file of a command line, so a shot gives
//! each its frame and the checks below cover them all. The checks run before any work: an
//! output that would replace one of the inputs, two outputs that are one file, an output
//! named for a format deepcut does not write, a read-only output (unless `--force`), an
//! output whose folder is missing.

use crate::args::Failure;
use clap::ArgMatches;
use std::path::{Path, PathBuf};

macro_rules! file_type {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[derive(Clone, Debug, PartialEq, Eq)]
        pub struct $name(pub String);

        impl From<String> for $name {
            fn from(s: String) -> Self {
                $name(s)
            }
        }

        impl std::ops::Deref for $name {
            type Target = String;
            fn deref(&self) -> &String {
                &self.0
            }
        }

        impl AsRef<Path> for $name {
            fn as_ref(&self) -> &Path {
                Path::new(&self.0)
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(&self.0)
            }
        }
    };
}

file_type!(
    /// A file a command reads (an input, a holdout, a flat image to take colour from).
    InFile
);
file_type!(
    /// A deep file a command writes (OpenEXR).
    DeepFile
);
file_type!(
    /// A flat file a command writes (OpenEXR, or PNG by its name).
    FlatFile
);
file_type!(
    /// A file of points a command writes (PLY).
    PlyFile
);

/// A flat mask: a file a command reads and the channel it takes, `FLAT.exr[:CHANNEL]` (the
/// channel `A` when none is given).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MaskFile {
    /// The file.
    pub path: String,
    /// The channel.
    pub channel: String,
}

impl MaskFile {
    /// `FLAT.exr:CHANNEL` split at its last `:` when what comes before ends in `.exr` (any
    /// case), else the whole name a file and the channel `A`.
    pub fn parse(value: &str) -> Result<MaskFile, crate::args::Expected> {
        let split = value.rsplit_once(':').filter(|(path, channel)| {
            path.to_ascii_lowercase().ends_with(".exr") && !channel.is_empty()
        });
        let (path, channel) = split.unwrap_or((value, "A"));
        if path.is_empty() {
            return Err(crate::args::Expected("a flat file, FLAT.exr[:CHANNEL]"));
        }
        Ok(MaskFile {
            path: path.to_string(),
            channel: channel.to_string(),
        })
    }
}

impl AsRef<Path> for MaskFile {
    fn as_ref(&self) -> &Path {
        Path::new(&self.path)
    }
}

impl std::fmt::Display for MaskFile {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "{}:{}", self.path, self.channel)
    }
}

/// What a command does with a file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    Input,
    Deep,
    Flat,
    Points,
}

impl Role {
    pub fn is_output(self) -> bool {
        self != Role::Input
    }
}

/// One file of a command line: the argument's id, its role, and the name as given.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Named {
    pub id: String,
    pub role: Role,
    pub name: String,
}

/// Every file the command line `m` of `cmd` names, in the order of the command's arguments
/// (found by their types: see the module docs).
pub fn files(cmd: &clap::Command, m: &ArgMatches) -> Vec<Named> {
    let mut out = Vec::new();
    for arg in cmd.get_arguments() {
        let id = arg.get_id().as_str();
        let mut take = |role: Role, names: Vec<String>| {
            out.extend(names.into_iter().map(|name| Named {
                id: id.to_string(),
                role,
                name,
            }))
        };
        if let Ok(Some(v)) = m.try_get_many::<InFile>(id) {
            take(Role::Input, v.map(|f| f.0.clone()).collect());
        } else if let Ok(Some(v)) = m.try_get_many::<DeepFile>(id) {
            take(Role::Deep, v.map(|f| f.0.clone()).collect());
        } else if let Ok(Some(v)) = m.try_get_many::<FlatFile>(id) {
            take(Role::Flat, v.map(|f| f.0.clone()).collect());
        } else if let Ok(Some(v)) = m.try_get_many::<PlyFile>(id) {
            take(Role::Points, v.map(|f| f.0.clone()).collect());
        } else if let Ok(Some(v)) = m.try_get_many::<MaskFile>(id) {
            take(Role::Input, v.map(|f| f.path.clone()).collect());
        }
    }
    out
}

/// Whether the argument `id` of a command line names files (inputs or outputs).
pub fn names_files(m: &ArgMatches, id: &str) -> bool {
    m.try_get_many::<InFile>(id).is_ok_and(|v| v.is_some())
        || m.try_get_many::<DeepFile>(id).is_ok_and(|v| v.is_some())
        || m.try_get_many::<FlatFile>(id).is_ok_and(|v| v.is_some())
        || m.try_get_many::<PlyFile>(id).is_ok_and(|v| v.is_some())
        || m.try_get_many::<MaskFile>(id).is_ok_and(|v| v.is_some())
}

/// Refuses outputs that are inputs or one another (a usage error: see the module docs).
pub fn check_distinct(files: &[Named]) -> Result<(), Failure> {
    let outputs: Vec<&Named> = files.iter().filter(|f| f.role.is_output()).collect();
    for (i, out) in outputs.iter().enumerate() {
        for input in files.iter().filter(|f| f.role == Role::Input) {
            if same_file(&out.name, &input.name) {
                return Err(Failure::Usage(format!(
                    "the output {} is also an input: write the result to another file",
                    out.name
                )));
            }
        }
        if let Some(other) = outputs[i + 1..]
            .iter()
            .find(|o| same_file(&out.name, &o.name))
        {
            return Err(Failure::Usage(format!(
                "{} and {} are one file: give each output its own name",
                out.name, other.name
            )));
        }
    }
    Ok(())
}

/// The extension of `name`, in lower case.
fn extension(name: &str) -> Option<String> {
    Path::new(name)
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
}

/// Refuses an output named for a format it is not written in: deep outputs are OpenEXR
/// (`.exr`), flat ones OpenEXR or PNG (`.exr`, `.png`), as oiiotool writes by extension,
/// points PLY (`.ply`).
pub fn check_formats(cmd: &str, files: &[Named]) -> Result<(), Failure> {
    for f in files {
        let ext = extension(&f.name);
        let ok = match f.role {
            Role::Input => true,
            Role::Deep => ext.as_deref() == Some("exr"),
            Role::Flat => matches!(ext.as_deref(), Some("exr" | "png")),
            Role::Points => ext.as_deref() == Some("ply"),
        };
        if !ok {
            let what = match f.role {
                Role::Deep => "a deep output is written as OpenEXR: name it .exr",
                Role::Points => "points are written as PLY: name the output .ply",
                _ => "a flat output is written as OpenEXR (.exr) or PNG (.png)",
            };
            return Err(crate::args::usage(cmd, format!("{}: {what}", f.name)));
        }
    }
    Ok(())
}

/// Refuses an existing output that is read-only, as `cp` refuses to write over one, unless
/// `force`; and an output whose folder does not exist. Both before any work.
pub fn check_writable(files: &[Named], force: bool) -> Result<(), Failure> {
    for f in files.iter().filter(|f| f.role.is_output()) {
        writable(&f.name, force)?;
    }
    Ok(())
}

/// The checks of [`check_writable`] for one output.
pub fn writable(name: &str, force: bool) -> Result<(), Failure> {
    let path = Path::new(name);
    if let Ok(m) = std::fs::metadata(path) {
        if m.is_file() && !force && read_only(path, &m) {
            return Err(Failure::Run(format!(
                "cannot replace {name}: Permission denied (the file is read-only; --force \
                 replaces it)"
            )));
        }
        return Ok(());
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(Failure::Run(format!(
            "{name}: the folder {} does not exist",
            dir.display()
        )));
    }
    Ok(())
}

/// True when no one may write the file (no write permission bit), or this user may not
/// open it for writing.
fn read_only(path: &Path, m: &std::fs::Metadata) -> bool {
    if m.permissions().readonly() {
        return true;
    }
    matches!(
        std::fs::OpenOptions::new().write(true).open(path),
        Err(e) if e.kind() == std::io::ErrorKind::PermissionDenied
    )
}

/// Whether two paths name one file: the same canonical path, or (on Unix) the same device
/// and inode, which also catches hard links. A file that does not exist yet is compared by
/// its folder's canonical path and its name.
pub fn same_file(a: &str, b: &str) -> bool {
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
