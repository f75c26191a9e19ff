//! `counts`: the sample-count map of a deep file, as a flat file.

use super::monitor::{Monitor, Reporter};
use super::options::FileOptions;
use super::parts::named;
use super::pipeline::{self, Outputs, Summary, Targets};
use crate::error::Result;
use std::path::Path;

/// Writes the flat map of samples and volume samples per pixel of `input` (UINT channels
/// `samples`, `volumes`) to `output`.
pub fn counts(
    input: impl AsRef<Path>,
    output: impl AsRef<Path>,
    options: &FileOptions,
    monitor: &mut Monitor,
) -> Result<Summary> {
    let outputs = Outputs::flat(output);
    let mut report = Reporter::new(monitor);
    let inputs = named(&[input.as_ref()]);
    let targets = Targets::of(&outputs);
    let what = "counting samples";
    pipeline::run(
        &inputs,
        what,
        targets,
        None,
        options,
        &mut report,
        |images, _, _| Ok((None, Some(crate::ops::sample_counts(&images[0])))),
    )
}
