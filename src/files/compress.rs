//! `compress`: a deep file compressed to within a tolerance of its accumulated functions.

use super::monitor::{Monitor, Reporter};
use super::options::FileOptions;
use super::parts::named;
use super::pipeline::{self, Outputs, Summary, Targets};
use crate::error::Result;
use crate::options::Model;
use crate::reduction::Reduction;
use std::path::Path;

/// Compresses every pixel of `input` to within `tolerance` of its accumulated alpha and
/// colour (see [`compress`](crate::compress())) into `output`, which records the linear model
/// it is to be read with. Returns the summary and the reduction over every block.
pub fn compress(
    input: impl AsRef<Path>,
    tolerance: f64,
    output: impl AsRef<Path>,
    options: &FileOptions,
    monitor: &mut Monitor,
) -> Result<(Summary, Reduction)> {
    let outputs = Outputs::deep(output);
    let mut report = Reporter::new(monitor);
    let inputs = named(&[input.as_ref()]);
    let mut targets = Targets::of(&outputs);
    targets.model = Some(Model::Linear);
    let mut total = Reduction::default();
    let summary = pipeline::run(
        &inputs,
        "compressing",
        targets,
        None,
        options,
        &mut report,
        |images, o, _| {
            let (small, block) = crate::compress(&images[0], tolerance, o)?;
            add_reduction(&mut total, &block);
            Ok((Some(small), None))
        },
    )?;
    Ok((summary, total))
}

/// Adds one block's reduction to the total: samples add up, the largest error is the largest.
pub(crate) fn add_reduction(total: &mut Reduction, block: &Reduction) {
    total.samples_in += block.samples_in;
    total.samples_out += block.samples_out;
    total.max_error = total.max_error.max(block.max_error);
}
