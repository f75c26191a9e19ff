//! `recolour`: a deep file given the colour of a flat file, so that it flattens to it.

use super::monitor::{Monitor, Reporter};
use super::options::FileOptions;
use super::parts::named;
use super::pipeline::{self, Deep, Outputs, Summary, Targets};
use crate::error::Result;
use std::path::Path;

/// What a recolour did: the summary and the pixels whose alpha could not be matched.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RecolourSummary {
    /// The call's summary.
    pub summary: Summary,
    /// Pixels `match_alpha` could not match (see [`ops::recolour`](crate::ops::recolour)).
    pub unmatched: usize,
}

/// Gives the samples of `input` the colour of the flat file `from` (see
/// [`ops::recolour`](crate::ops::recolour)) and writes them to `output`.
pub fn recolour(
    input: impl AsRef<Path>,
    from: impl AsRef<Path>,
    match_alpha: bool,
    output: impl AsRef<Path>,
    options: &FileOptions,
    monitor: &mut Monitor,
) -> Result<RecolourSummary> {
    let mut report = Reporter::new(monitor);
    report.stage(&format!("reading {}", from.as_ref().display()))?;
    let flat = crate::exr::read_flat(from)?;
    let outputs = Outputs::deep(output);
    let inputs = named(&[input.as_ref()]);
    let targets = Targets::of(&outputs);
    let mut unmatched = 0;
    let what = "recolouring";
    let summary = pipeline::run(
        &inputs,
        what,
        targets,
        None,
        options,
        &mut report,
        |images, o, probe| {
            let r = crate::ops::recolour(&images[0], &flat, match_alpha, o)?;
            if !probe {
                unmatched += r.unmatched;
            }
            Ok((Some(Deep::Image(r.image)), None))
        },
    )?;
    Ok(RecolourSummary { summary, unmatched })
}
