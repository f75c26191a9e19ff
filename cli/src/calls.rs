//! How a command calls the library's file operations: its inputs and outputs checked, its
//! options as [`FileOptions`], a monitor that shows each stage on the terminal and prints
//! warnings always and notes unless `--quiet`, and the summary line it prints after.

use crate::args::{Common, Failure, Parsed};
use crate::output::outln;
use crate::progress::Progress;
use deepcut::files::{Event, FileOptions, Flow, Layout, Outputs};
use deepcut::ValuePolicy;
use std::time::Instant;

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

pub(crate) fn need_output(p: &Parsed, cmd: &str) -> Result<String, Failure> {
    p.output.clone().ok_or_else(|| {
        Failure::Usage(format!(
            "{cmd}: -o OUT.exr is required (see deepcut {cmd} --help)"
        ))
    })
}

pub(crate) fn need_inputs(
    p: &Parsed,
    cmd: &str,
    min: usize,
    max: usize,
    what: &str,
) -> Result<(), Failure> {
    let n = p.inputs.len();
    if n < min || n > max {
        return Err(Failure::Usage(format!(
            "{cmd}: expected {what}, got {n} (see deepcut {cmd} --help)"
        )));
    }
    Ok(())
}

/// The one-line summary of a finished command, unless `--quiet`.
pub(crate) fn done(common: &Common, t: Instant, what: String) -> Result<(), Failure> {
    if common.quiet {
        return Ok(());
    }
    outln!("{what} in {:.2} s", t.elapsed().as_secs_f64())
}

/// The share of samples an approximating operation kept, in percent (100 for an empty image).
pub(crate) fn kept_percent(r: &deepcut::Reduction) -> f64 {
    if r.samples_in > 0 {
        100.0 * r.samples_out as f64 / r.samples_in as f64
    } else {
        100.0
    }
}

/// The outputs of a command: the deep and flat files it names.
pub(crate) fn outputs(deep: Option<&String>, flat: Option<&String>) -> Outputs {
    Outputs {
        deep: deep.map(Into::into),
        flat: flat.map(Into::into),
    }
}
