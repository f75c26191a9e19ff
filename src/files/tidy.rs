//! `tidy`: a deep file sorted, its coincident and overlapping samples combined.

use super::monitor::{Monitor, Reporter};
use super::options::FileOptions;
use super::parts::named;
use super::pipeline::{self, Deep, Outputs, Summary, Targets};
use crate::error::Result;
use std::path::Path;

/// Sorts every pixel of `input` and combines coincident and overlapping samples into the
/// tidy deep file `output`.
pub fn tidy(
    input: impl AsRef<Path>,
    output: impl AsRef<Path>,
    options: &FileOptions,
    monitor: &mut Monitor,
) -> Result<Summary> {
    let outputs = Outputs::deep(output);
    let mut report = Reporter::new(monitor);
    let inputs = named(&[input.as_ref()]);
    let targets = Targets::of(&outputs);
    pipeline::run(
        &inputs,
        "tidying",
        targets,
        None,
        options,
        &mut report,
        |images, o, _| Ok((Some(Deep::Image(crate::ops::tidy(&images[0], o)?)), None)),
    )
}
