//! How a command calls the library's file operations: a monitor that shows each stage on the
//! terminal (with its share done and the time left once the rows are counted), prints
//! warnings always and notes unless `--quiet`; the summary line after, and with `--verbose`
//! the time of each stage and the samples per second.

use crate::args::Failure;
use crate::groups::Report;
use crate::output::outln;
use crate::progress::Progress;
use deepcut::files::{Event, Flow, Outputs, Timings};
use std::time::Instant;

thread_local! {
    /// What the last call of this thread spent per stage, for `--verbose`.
    static LAST: std::cell::Cell<deepcut::profile::Profile> =
        std::cell::Cell::new(deepcut::profile::Profile::default());
}

/// Runs `call` with a monitor for this command line: the stage on the terminal (unless
/// quiet), warnings on stderr, notes on stderr unless quiet. Library errors fail the run.
pub fn with_monitor<T>(
    quiet: bool,
    call: impl FnOnce(&mut dyn FnMut(&Event<'_>) -> Flow) -> deepcut::Result<T>,
) -> Result<T, Failure> {
    let progress = Progress::new(quiet);
    let mut monitor = |e: &Event<'_>| {
        match e {
            Event::Progress(p) => progress.stage(p.stage, p.done, p.total),
            Event::Warning(w) => progress.line(&format!("deepcut: warning: {w}")),
            Event::Note(n) if !quiet => progress.line(&format!("deepcut: {n}")),
            Event::Note(_) => {}
        }
        Flow::Continue
    };
    let before = deepcut::profile::snapshot();
    let r = call(&mut monitor);
    let spent = deepcut::profile::snapshot().since(&before);
    LAST.with(|last| last.set(spent));
    drop(progress);
    r.map_err(|e| Failure::Run(e.message().to_string()))
}

/// The one-line summary of a finished command, unless `--quiet`.
pub(crate) fn done(report: &Report, t: Instant, what: String) -> Result<(), Failure> {
    if report.quiet {
        return Ok(());
    }
    outln!("{what} in {:.2} s", t.elapsed().as_secs_f64())
}

/// With `--verbose`: each stage's time and the samples read per second over the whole run.
pub(crate) fn stages(
    report: &Report,
    t: Instant,
    timings: &Timings,
    samples: usize,
) -> Result<(), Failure> {
    if !report.verbose {
        return Ok(());
    }
    let total = t.elapsed().as_secs_f64();
    let rate = if total > 0.0 {
        samples as f64 / total
    } else {
        0.0
    };
    let s = |d: std::time::Duration| d.as_secs_f64();
    outln!(
        "stages: read {:.3} s, composite {:.3} s, write {:.3} s; {samples} samples in {total:.3} s, \
         {rate:.0} samples per second",
        s(timings.read),
        s(timings.composite),
        s(timings.write)
    )?;
    // The library's counters of the call: every thread's time, added up.
    let p = LAST.with(|last| last.get());
    let parts: Vec<String> = deepcut::profile::Stage::ALL
        .iter()
        .map(|&st| {
            format!(
                "{} {:.3} s ({} MB)",
                st.name(),
                s(p.time(st)),
                p.bytes(st) / 1_000_000
            )
        })
        .collect();
    outln!("thread time: {}", parts.join(", "))
}

pub(crate) fn need_inputs<T>(
    inputs: &[T],
    cmd: &str,
    min: usize,
    max: usize,
    what: &str,
) -> Result<(), Failure> {
    let n = inputs.len();
    if n < min || n > max {
        return Err(crate::args::usage(cmd, format!("expected {what}, got {n}")));
    }
    Ok(())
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
