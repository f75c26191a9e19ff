//! How a command calls the library's file operations: its options as [`FileOptions`], and a
//! monitor that shows each stage on the terminal, prints warnings always and notes unless
//! `--quiet`.

use crate::args::{Common, Failure, Parsed};
use crate::progress::Progress;
use deepcut::files::{Event, FileOptions, Flow, Layout};
use deepcut::ValuePolicy;

/// The library's file options for this command line.
pub fn file_options(p: &Parsed) -> FileOptions {
    let mut fo = common_options(&p.common);
    fo.block_rows = p.block_rows;
    fo.layout = match p.tiles {
        None => Layout::AsInput,
        Some(None) => Layout::Scanlines,
        Some(Some((w, h))) => Layout::Tiles(w, h),
    };
    fo.flat_type = p.flat_type;
    fo.empty_depth = p.empty_depth;
    fo
}

/// The file options of the options every command takes.
pub fn common_options(c: &Common) -> FileOptions {
    FileOptions {
        options: c.options,
        model: c.model,
        part: c.part.clone(),
        values: if c.sanitise {
            ValuePolicy::Sanitise
        } else {
            ValuePolicy::Reject
        },
        compression: c.compression,
        ..FileOptions::default()
    }
}

/// Runs `call` with a monitor for this command line: the stage on the terminal (unless
/// quiet), warnings on stderr, notes on stderr unless quiet. Library errors fail the run.
pub fn with_monitor<T>(
    common: &Common,
    call: impl FnOnce(&mut dyn FnMut(&Event<'_>) -> Flow) -> deepcut::Result<T>,
) -> Result<T, Failure> {
    let progress = Progress::new(common.quiet);
    let quiet = common.quiet;
    let mut monitor = |e: &Event<'_>| {
        match e {
            Event::Progress(p) => progress.stage(p.stage),
            Event::Warning(w) => eprintln!("deepcut: warning: {w}"),
            Event::Note(n) if !quiet => eprintln!("deepcut: {n}"),
            Event::Note(_) => {}
        }
        Flow::Continue
    };
    let r = call(&mut monitor);
    drop(progress);
    r.map_err(|e| Failure::Run(e.message().to_string()))
}
