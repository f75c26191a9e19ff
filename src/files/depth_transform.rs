//! `depth_transform`: a deep file moved in depth, `z · scale + offset`, streamed by blocks.

use super::monitor::{Monitor, Reporter};
use super::options::FileOptions;
use super::parts::named;
use super::pipeline::{self, Outputs, Summary, Targets};
use crate::error::Result;
use std::path::Path;

/// Makes every depth `z` (and `ZBack`) of the deep file `input` `z · scale + offset` into
/// `output` (see [`ops::depth_transform`](crate::ops::depth_transform)), a block of rows at a
/// time, every deep part; `scale` must be above 0.
pub fn depth_transform(
    input: impl AsRef<Path>,
    scale: f64,
    offset: f64,
    output: impl AsRef<Path>,
    options: &FileOptions,
    monitor: &mut Monitor,
) -> Result<Summary> {
    crate::ops::check_depth_transform(scale, offset)?;
    let outputs = Outputs::deep(output);
    let mut report = Reporter::new(monitor);
    let inputs = named(&[input.as_ref()]);
    let targets = Targets::of(&outputs);
    pipeline::run(
        &inputs,
        "moving in depth",
        targets,
        None,
        options,
        &mut report,
        |images, _, _| {
            let moved = crate::ops::depth_transform(&images[0], scale, offset)?;
            Ok((Some(moved), None))
        },
    )
}
