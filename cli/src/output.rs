//! Standard output of every command, through `out!` and `outln!`. A reader that stops early
//! (`deepcut info a.exr | head -1`) is not a failure of deepcut: once a write finds the pipe
//! closed, later output is dropped without a word and the command ends with status 0. Rust
//! ignores SIGPIPE, so the write returns `BrokenPipe` where a C tool would be killed; a killed
//! tool leaves a plain pipeline's status alone but fails one under `set -o pipefail` (141),
//! and status 0 keeps such scripts going. Commands that write files still finish them, so 0
//! still means the files are there; `info` and `--help`, whose output is all they make, stop
//! at once. Any other write error (a full disk) is a failure, status 1.

use crate::args::Failure;
use std::cell::RefCell;
use std::io::{ErrorKind, Write};
use std::sync::atomic::{AtomicBool, Ordering};

/// Set when a write found stdout's reader gone; every later write is skipped.
static CLOSED: AtomicBool = AtomicBool::new(false);

thread_local! {
    /// What this thread's command printed, while [`capture`] runs it.
    static CAPTURED: RefCell<Option<String>> = const { RefCell::new(None) };
}

/// Runs `f`, returning its result and what it printed on this thread instead of printing it
/// (a shot prints each frame's report as one line of its own).
pub fn capture<R>(f: impl FnOnce() -> R) -> (R, String) {
    CAPTURED.with(|c| *c.borrow_mut() = Some(String::new()));
    let r = f();
    let text = CAPTURED.with(|c| c.borrow_mut().take()).unwrap_or_default();
    (r, text)
}

/// Writes to stdout and flushes, so a write error is seen here and not lost at exit.
pub fn write(args: std::fmt::Arguments) -> Result<(), Failure> {
    let captured = CAPTURED.with(|c| match c.borrow_mut().as_mut() {
        Some(text) => std::fmt::Write::write_fmt(text, args).is_ok(),
        None => false,
    });
    if captured {
        return Ok(());
    }
    if closed() {
        return Ok(());
    }
    let mut out = std::io::stdout().lock();
    match out.write_fmt(args).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == ErrorKind::BrokenPipe => {
            CLOSED.store(true, Ordering::Relaxed);
            Ok(())
        }
        Err(e) => Err(Failure::Run(format!("writing to standard output: {e}"))),
    }
}

/// Whether stdout's reader has gone, for a command with nothing to do but print.
pub fn closed() -> bool {
    CLOSED.load(Ordering::Relaxed)
}

/// `print!` through [`write`]: evaluates to `Result<(), Failure>`.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::output::write(format_args!($($arg)*))
    };
}

/// `println!` through [`write`]: evaluates to `Result<(), Failure>`.
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::output::write(format_args!("{}\n", format_args!($($arg)*)))
    };
}

pub(crate) use {out, outln};
