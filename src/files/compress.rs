//! `compress`: a deep file compressed to within a tolerance of its accumulated functions.

use super::monitor::{Monitor, Reporter};
use super::options::FileOptions;
use super::parts::named;
use super::pipeline::{self, Deep, Outputs, Summary, Targets};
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
    let mut exponential_volumes = false;
    let summary = pipeline::run(
        &inputs,
        "compressing",
        targets,
        None,
        options,
        &mut report,
        |images, o, _| {
            exponential_volumes |= o.model == Model::Exponential && images[0].has_volumes();
            let (small, block) = crate::compress(&images[0], tolerance, o)?;
            add_reduction(&mut total, &block);
            Ok((Some(Deep::Image(small)), None))
        },
    )?;
    if total.samples_out > total.samples_in {
        let why = if exponential_volumes {
            "its exponential volumes are stored as linear pieces (the model the output \
             records), and an exponential rise needs several pieces to stay within the \
             tolerance; a larger tolerance needs fewer"
        } else {
            "the linear pieces that stay within the tolerance outnumber the samples"
        };
        report.warning(&format!(
            "{}: the compressed image has more samples than the input ({} from {}): {why}",
            outputs.deep.as_deref().unwrap_or(Path::new("")).display(),
            total.samples_out,
            total.samples_in
        ));
    }
    Ok((summary, total))
}

/// Adds one block's reduction to the total: samples add up, the largest error is the largest.
pub(crate) fn add_reduction(total: &mut Reduction, block: &Reduction) {
    total.samples_in += block.samples_in;
    total.samples_out += block.samples_out;
    total.max_error = total.max_error.max(block.max_error);
}
