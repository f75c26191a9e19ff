//! Output files that appear whole or not at all. Every file deepcut writes goes first to a
//! temporary file in the destination's folder and is then renamed over the final name. A
//! process killed at any moment leaves the old file or the new one under the final name,
//! never a truncated one; a write that fails (a full disk, a read-only folder) removes its
//! temporary file and leaves an existing output untouched.
//!
//! Surviving a power cut as well takes flushing the file and its folder to the disk before
//! and after the rename, which costs a device round trip per file (4 to 10 ms per output on
//! the machines measured here, a tenth of a typical frame's whole run); as `cp` and OpenEXR
//! do not flush, deepcut flushes only when told to, process-wide ([`set_durable`]).
//!
//! Renaming over an existing file makes ext4 and btrfs start writing the new file's data to
//! the disk inside the rename (their guard against an empty file after a power cut), and the
//! rename waits on the device: about 3.5 ms for a 5 MB output on the machines measured here.
//! A process that never writes over its own inputs (the command refuses to) can swap the
//! temporary file with the old one instead and then remove the old one ([`set_swap`]): the
//! final name still changes in one step, and the file system writes the data back later.
//!
//! The temporary file is named `.NAME.deepcut-tmp.HOST.PID.N` next to `NAME` (see
//! [`TEMP_MARKER`]). Only a killed process leaves one behind; on Linux the next write of the
//! same `NAME` from the same host removes those whose process is gone. A program that ends on
//! a signal calls [`remove_temporary_files`] first, so that an interrupted run leaves none. A
//! file name too long to take the suffix (near the file system's 255 bytes) fails with the
//! system's error.

use crate::error::{Error, ErrorKind, Result};
use crate::profile::{self, Stage};
use std::ffi::OsString;
use std::fs::{self, File, OpenOptions};
use std::io::{IoSlice, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Mutex, OnceLock};

/// What every temporary name holds between the final name and the host, pid and counter.
pub const TEMP_MARKER: &str = ".deepcut-tmp.";

/// Whether outputs are flushed to the disk before and after their rename ([`set_durable`]).
static DURABLE: AtomicBool = AtomicBool::new(false);

/// Makes every later output of this process flushed to the disk (`fsync` of the file before
/// its rename and of its folder after) when `durable`, so that it survives a power cut too;
/// returns the previous setting. Off by default: a killed process never leaves a partial
/// file either way.
pub fn set_durable(durable: bool) -> bool {
    DURABLE.swap(durable, Ordering::Relaxed)
}

/// Whether outputs are flushed to the disk (see [`set_durable`]).
pub fn durable() -> bool {
    DURABLE.load(Ordering::Relaxed)
}

/// Whether a replaced output is swapped with its temporary file ([`set_swap`]).
static SWAP: AtomicBool = AtomicBool::new(false);

/// Makes every later output of this process that replaces a file swap places with it
/// (Linux's `renameat2` with `RENAME_EXCHANGE`, where the file system has it) and remove the
/// old file, when `swap`; returns the previous setting. The final name changes in one step
/// either way; the swap skips the flush that ext4 and btrfs run in a rename over a file, and
/// with it their guard against an empty file after a power cut, so it is for callers that
/// never write over their own inputs (the command refuses to). [`durable`] outputs are
/// flushed anyway and keep the rename.
pub fn set_swap(swap: bool) -> bool {
    SWAP.swap(swap, Ordering::Relaxed)
}

/// Counts the temporary files of this process, so concurrent writes never share a name.
static NEXT: AtomicU64 = AtomicU64::new(0);

/// The temporary files of this process not yet renamed or removed, and whether
/// [`remove_temporary_files`] has closed the list (no file may be created after it).
static LIVE: Mutex<(Vec<PathBuf>, bool)> = Mutex::new((Vec::new(), false));

fn live() -> std::sync::MutexGuard<'static, (Vec<PathBuf>, bool)> {
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Forgets a temporary file that was renamed or removed.
fn forget(temp: &Path) {
    let mut l = live();
    if let Some(i) = l.0.iter().position(|t| t == temp) {
        l.0.swap_remove(i);
    }
}

/// Removes every temporary file this process is writing and refuses new ones from then on:
/// for a program about to end on a signal (SIGINT, SIGTERM), which runs no destructors. The
/// outputs keep their old contents; their writes fail from here on.
pub fn remove_temporary_files() {
    let mut l = live();
    l.1 = true;
    for temp in l.0.drain(..) {
        let _ = fs::remove_file(temp);
    }
}

/// A complete, flushed temporary file waiting to be renamed over its final name. Dropping it
/// without [`PendingFile::commit`] removes the temporary file, so a command that produces
/// several outputs can stage them all and replace none when one of them fails.
#[derive(Debug)]
pub struct PendingFile {
    temp: Option<PathBuf>,
    target: PathBuf,
}

/// Writes `bytes` to `path` through a temporary file and a rename (see the module docs).
pub fn write_atomically(path: impl AsRef<Path>, bytes: &[u8]) -> Result<()> {
    stage(path, bytes)?.commit()
}

/// Writes `bytes` to a flushed temporary file beside `path`; the final name is not touched
/// until [`PendingFile::commit`]. A symbolic link at `path` is followed: the file it names
/// is the one replaced, and the link stays.
pub fn stage(path: impl AsRef<Path>, bytes: &[u8]) -> Result<PendingFile> {
    let mut staged = create(path)?;
    staged.write_all(bytes)?;
    staged.finish()
}

/// A temporary file beside its final name, written piece by piece (a streamed output); its
/// final name is untouched until [`StagedFile::finish`] and [`PendingFile::commit`], and
/// dropping it removes the temporary file.
#[derive(Debug)]
pub struct StagedFile {
    file: File,
    pending: PendingFile,
    /// The shown name, for messages.
    shown: PathBuf,
}

impl StagedFile {
    fn fail(&self, e: std::io::Error) -> Error {
        Error::new(ErrorKind::Io, format!("{}: {e}", self.shown.display()))
    }

    /// Appends `bytes` at the current end.
    pub fn write_all(&mut self, bytes: &[u8]) -> Result<()> {
        let r = profile::timed(Stage::Write, bytes.len(), || self.file.write_all(bytes));
        r.map_err(|e| self.fail(e))
    }

    /// Appends every piece of `pieces` in order, in as few system calls as the system takes
    /// (a block of many chunks is one call, where a call each costs more than its copy).
    pub fn write_all_pieces(&mut self, pieces: &[&[u8]]) -> Result<()> {
        let total = pieces.iter().map(|p| p.len()).sum();
        let mut slices: Vec<IoSlice> = pieces.iter().map(|p| IoSlice::new(p)).collect();
        let file = &mut self.file;
        let r = profile::timed(Stage::Write, total, || {
            let mut left = &mut slices[..];
            while !left.is_empty() {
                match file.write_vectored(left) {
                    Ok(0) => return Err(std::io::ErrorKind::WriteZero.into()),
                    Ok(n) => IoSlice::advance_slices(&mut left, n),
                    Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                    Err(e) => return Err(e),
                }
            }
            Ok(())
        });
        r.map_err(|e| self.fail(e))
    }

    /// Overwrites bytes already written at `pos`, then goes on at the end.
    pub fn write_at(&mut self, pos: u64, bytes: &[u8]) -> Result<()> {
        let r = profile::timed(Stage::Write, bytes.len(), || {
            self.file.seek(SeekFrom::Start(pos))?;
            self.file.write_all(bytes)?;
            self.file.seek(SeekFrom::End(0)).map(|_| ())
        });
        r.map_err(|e| self.fail(e))
    }

    /// Completes the file (flushed to the disk when [`durable`]), waiting for
    /// [`PendingFile::commit`].
    pub fn finish(self) -> Result<PendingFile> {
        let r = match durable() {
            true => profile::timed(Stage::Write, 0, || self.file.sync_all()),
            false => Ok(()),
        };
        match r {
            Ok(()) => Ok(self.pending),
            Err(e) => Err(self.fail(e)),
        }
    }
}

/// Creates the temporary file of `path` (see [`stage`]) to be written piece by piece.
pub fn create(path: impl AsRef<Path>) -> Result<StagedFile> {
    let path = path.as_ref();
    let fail = |what: &str, e: std::io::Error| {
        Error::new(ErrorKind::Io, format!("{}: {what}{e}", path.display()))
    };
    let target = resolve(path);
    let old = fs::metadata(&target).ok();
    if old.as_ref().is_some_and(|m| m.is_dir()) {
        return Err(Error::new(
            ErrorKind::Io,
            format!("{}: is a folder, not a file", path.display()),
        ));
    }
    let Some(name) = target.file_name().map(|n| n.to_os_string()) else {
        return Err(Error::new(
            ErrorKind::Io,
            format!("{}: names no file", path.display()),
        ));
    };
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    remove_stale(&dir, &name);
    let mut temp_name = OsString::from(".");
    temp_name.push(&name);
    temp_name.push(format!(
        "{TEMP_MARKER}{}.{}.{}",
        host(),
        std::process::id(),
        NEXT.fetch_add(1, Ordering::Relaxed)
    ));
    let temp = dir.join(temp_name);
    let file = {
        let mut l = live();
        if l.1 {
            return Err(Error::new(
                ErrorKind::Cancelled,
                format!("{}: stopped before it was written", path.display()),
            ));
        }
        let file = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temp)
            .map_err(|e| fail("cannot create a file in its folder: ", e))?;
        l.0.push(temp.clone());
        file
    };
    let pending = PendingFile {
        temp: Some(temp),
        target,
    };
    if let Some(m) = old {
        // Keep the mode of the file being replaced (a failure leaves the default mode).
        let _ = file.set_permissions(m.permissions());
    }
    Ok(StagedFile {
        file,
        pending,
        shown: path.to_path_buf(),
    })
}

impl PendingFile {
    /// The file that [`PendingFile::commit`] replaces.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Renames the temporary file over the final name (and flushes the folder when
    /// [`durable`], so that the new name survives a power cut too). On failure the temporary
    /// file is removed.
    pub fn commit(mut self) -> Result<()> {
        let Some(temp) = self.temp.take() else {
            return Ok(());
        };
        let swap = SWAP.load(Ordering::Relaxed) && !durable();
        let renamed = profile::timed(Stage::Write, 0, || replace(&temp, &self.target, swap));
        forget(&temp);
        if let Err(e) = renamed {
            let _ = fs::remove_file(&temp);
            return Err(Error::new(
                ErrorKind::Io,
                format!("{}: {e}", self.target.display()),
            ));
        }
        if !durable() {
            return Ok(());
        }
        if let Some(dir) = self.target.parent() {
            let dir = if dir.as_os_str().is_empty() {
                Path::new(".")
            } else {
                dir
            };
            // Folders cannot be opened as files everywhere (Windows); the rename stands.
            if let Ok(d) = File::open(dir) {
                let _ = profile::timed(Stage::Write, 0, || d.sync_all());
            }
        }
        Ok(())
    }
}

impl Drop for PendingFile {
    fn drop(&mut self) {
        if let Some(temp) = self.temp.take() {
            let _ = fs::remove_file(&temp);
            forget(&temp);
        }
    }
}

/// Puts `temp` at `target`: by swapping the two when `swap` and `target` is a file, then
/// removing the old file (now at `temp`); by a rename otherwise, or where the swap fails (a
/// file system without it, a target gone meanwhile).
fn replace(temp: &Path, target: &Path, swap: bool) -> std::io::Result<()> {
    if swap && fs::symlink_metadata(target).is_ok_and(|m| m.is_file()) {
        if let Some(done) = swap_with(temp, target) {
            return done;
        }
    }
    fs::rename(temp, target)
}

/// Swaps `temp` and `target` and removes what is then at `temp`; `None` where they could not
/// be swapped. A folder that took the target's place since it was looked at is swapped back
/// and refused.
#[cfg(target_os = "linux")]
fn swap_with(temp: &Path, target: &Path) -> Option<std::io::Result<()>> {
    use rustix::fs::{renameat_with, RenameFlags, CWD};
    renameat_with(CWD, temp, CWD, target, RenameFlags::EXCHANGE).ok()?;
    if fs::symlink_metadata(temp).is_ok_and(|m| m.is_dir()) {
        let back = renameat_with(CWD, temp, CWD, target, RenameFlags::EXCHANGE);
        return Some(match back {
            Ok(()) => Err(std::io::Error::other("is a folder, not a file")),
            Err(e) => Err(e.into()),
        });
    }
    // The old file; one left by a failure here goes with the next write's clean-up.
    let _ = fs::remove_file(temp);
    Some(Ok(()))
}

#[cfg(not(target_os = "linux"))]
fn swap_with(_temp: &Path, _target: &Path) -> Option<std::io::Result<()>> {
    None
}

/// The file a write to `path` replaces: the target of a symbolic link, else `path`.
fn resolve(path: &Path) -> PathBuf {
    match fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => match fs::canonicalize(path) {
            Ok(p) => p,
            // A dangling link: the file it names is created where the link points.
            Err(_) => match fs::read_link(path) {
                Ok(t) if t.is_absolute() => t,
                Ok(t) => path.parent().map_or(t.clone(), |d| d.join(t)),
                Err(_) => path.to_path_buf(),
            },
        },
        _ => path.to_path_buf(),
    }
}

/// This machine's name as it appears in temporary names (letters, digits and `-` only), so
/// the clean-up never touches a file being written by another host of a shared folder.
fn host() -> &'static str {
    static HOST: OnceLock<String> = OnceLock::new();
    HOST.get_or_init(|| {
        let raw = fs::read_to_string("/proc/sys/kernel/hostname").unwrap_or_default();
        let clean: String = raw
            .trim()
            .chars()
            .filter(|c| c.is_ascii_alphanumeric() || *c == '-')
            .take(32)
            .collect();
        if clean.is_empty() {
            "host".into()
        } else {
            clean
        }
    })
}

/// Removes the temporary files of `name` in `dir` left by killed processes of this host (a
/// pid with no `/proc` entry). Does nothing where `/proc` is missing; errors are ignored.
fn remove_stale(dir: &Path, name: &std::ffi::OsStr) {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let (Some(name), Ok(entries)) = (name.to_str(), fs::read_dir(dir)) else {
        return;
    };
    let prefix = format!(".{name}{TEMP_MARKER}{}.", host());
    for entry in entries.flatten() {
        let file = entry.file_name();
        let Some(rest) = file.to_str().and_then(|f| f.strip_prefix(&prefix)) else {
            continue;
        };
        let Some((pid, n)) = rest.split_once('.') else {
            continue;
        };
        let numeric = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
        if numeric(pid) && numeric(n) && !Path::new("/proc").join(pid).exists() {
            let _ = fs::remove_file(entry.path());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn folder(tag: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("deepcut-output-file-{tag}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn pieces_are_written_whole_and_in_order() {
        // More pieces than one system call takes (Linux's IOV_MAX is 1024), empty ones among
        // them, and a large one: every call that writes part is followed by the rest.
        let d = folder("pieces");
        let p = d.join("out.exr");
        let pieces: Vec<Vec<u8>> = (0..3000u32)
            .map(|k| match k {
                1500 => vec![7; 3 << 20],
                _ if k % 7 == 0 => Vec::new(),
                _ => k.to_le_bytes()[..1 + k as usize % 4].to_vec(),
            })
            .collect();
        let mut f = create(&p).unwrap();
        f.write_all(b"head").unwrap();
        let refs: Vec<&[u8]> = pieces.iter().map(|v| &v[..]).collect();
        f.write_all_pieces(&refs).unwrap();
        f.write_all(b"tail").unwrap();
        f.finish().unwrap().commit().unwrap();
        let want: Vec<u8> = [&b"head"[..]]
            .into_iter()
            .chain(refs.iter().copied())
            .chain([&b"tail"[..]])
            .flatten()
            .copied()
            .collect();
        assert_eq!(fs::read(&p).unwrap(), want);
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn replaces_a_file_whole_and_leaves_nothing_else() {
        let d = folder("replace");
        let p = d.join("out.exr");
        write_atomically(&p, b"old contents").unwrap();
        write_atomically(&p, b"new").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"new");
        assert_eq!(names(&d), ["out.exr"]);
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_swapped_replacement_puts_the_new_file_in_place_and_refuses_a_folder() {
        let d = folder("swap");
        let (temp, target) = (d.join(".t"), d.join("out.exr"));
        // No file to swap with: a rename.
        fs::write(&temp, b"first").unwrap();
        replace(&temp, &target, true).unwrap();
        assert_eq!(fs::read(&target).unwrap(), b"first");
        // A file: swapped where the system can, the old one removed; renamed over elsewhere.
        fs::write(&temp, b"second").unwrap();
        replace(&temp, &target, true).unwrap();
        assert_eq!(fs::read(&target).unwrap(), b"second");
        assert_eq!(names(&d), ["out.exr"]);
        // A folder at the target is never swapped away.
        fs::create_dir(d.join("dir")).unwrap();
        fs::write(d.join("dir/inside"), b"kept").unwrap();
        fs::write(&temp, b"third").unwrap();
        assert!(replace(&temp, &d.join("dir"), true).is_err());
        assert_eq!(fs::read(d.join("dir/inside")).unwrap(), b"kept");
        assert_eq!(fs::read(&temp).unwrap(), b"third");
        fs::remove_dir_all(&d).unwrap();
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn a_folder_that_took_the_targets_place_is_swapped_back() {
        // The race the check after the swap covers: the target was a file when looked at.
        let d = folder("swap-back");
        fs::create_dir(d.join("dir")).unwrap();
        fs::write(d.join("dir/inside"), b"kept").unwrap();
        fs::write(d.join(".t"), b"new").unwrap();
        let done = swap_with(&d.join(".t"), &d.join("dir")).expect("ext4 and tmpfs swap");
        assert!(done.unwrap_err().to_string().contains("folder"));
        assert_eq!(fs::read(d.join("dir/inside")).unwrap(), b"kept");
        assert_eq!(fs::read(d.join(".t")).unwrap(), b"new");
        fs::remove_dir_all(&d).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn keeps_the_mode_of_the_replaced_file() {
        use std::os::unix::fs::PermissionsExt;
        let d = folder("mode");
        let p = d.join("out.exr");
        fs::write(&p, b"old").unwrap();
        fs::set_permissions(&p, fs::Permissions::from_mode(0o640)).unwrap();
        write_atomically(&p, b"new").unwrap();
        let mode = fs::metadata(&p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o640);
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_dropped_pending_file_leaves_the_old_one() {
        let d = folder("drop");
        let p = d.join("out.exr");
        fs::write(&p, b"old").unwrap();
        let pending = stage(&p, b"new").unwrap();
        assert_eq!(
            names(&d).len(),
            2,
            "the temporary file exists while pending"
        );
        assert_eq!(fs::read(&p).unwrap(), b"old");
        drop(pending);
        assert_eq!(names(&d), ["out.exr"]);
        assert_eq!(fs::read(&p).unwrap(), b"old");
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_missing_folder_or_a_folder_target_is_an_io_error() {
        let d = folder("missing");
        let e = write_atomically(d.join("no/such/out.exr"), b"x").unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Io);
        assert!(e.message().contains("out.exr"), "{}", e.message());
        let e = write_atomically(&d, b"x").unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Io);
        assert!(names(&d).is_empty());
        fs::remove_dir_all(&d).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn a_symbolic_link_keeps_pointing_at_the_new_file() {
        let d = folder("link");
        fs::write(d.join("real.exr"), b"old").unwrap();
        std::os::unix::fs::symlink("real.exr", d.join("link.exr")).unwrap();
        write_atomically(d.join("link.exr"), b"new").unwrap();
        assert!(fs::symlink_metadata(d.join("link.exr"))
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(fs::read(d.join("real.exr")).unwrap(), b"new");
        assert_eq!(names(&d), ["link.exr", "real.exr"]);
        fs::remove_dir_all(&d).unwrap();
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn the_next_write_removes_what_a_killed_writer_left() {
        let d = folder("stale");
        // pid_max is at most 2^22 on Linux: this pid never runs. Our own pid does.
        let dead = d.join(format!(".out.exr{TEMP_MARKER}{}.4999999.0", host()));
        let live = d.join(format!(
            ".out.exr{TEMP_MARKER}{}.{}.999999",
            host(),
            std::process::id()
        ));
        let other_host = d.join(format!(".out.exr{TEMP_MARKER}elsewhere.4999999.0"));
        let other_name = d.join(format!(".b.exr{TEMP_MARKER}{}.4999999.0", host()));
        for f in [&dead, &live, &other_host, &other_name] {
            fs::write(f, b"partial").unwrap();
        }
        write_atomically(d.join("out.exr"), b"new").unwrap();
        assert!(!dead.exists());
        assert!(live.exists() && other_host.exists() && other_name.exists());
        fs::remove_dir_all(&d).unwrap();
    }
}
