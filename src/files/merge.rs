//! `merge`: deep files merged (seed eq. 2) into a tidy deep file, a flat one, or both.

use super::flat_result::{Composite, Flat};
use super::monitor::{Monitor, Reporter};
use super::options::FileOptions;
use super::parts::named;
use super::pipeline::{self, Deep, Outputs, Summary, Targets};
use crate::error::{Error, Result};
use crate::image::DeepImage;
use std::path::Path;

/// Merges the deep files `inputs` over the union of their windows into `outputs`: the deep
/// merge, its flatten (computed beside it, without building the deep result), or both.
pub fn merge<P: AsRef<Path>>(
    inputs: &[P],
    outputs: &Outputs,
    options: &FileOptions,
    monitor: &mut Monitor,
) -> Result<Summary> {
    if inputs.is_empty() {
        return Err(Error::invalid_argument("merge: no input files"));
    }
    if outputs.deep.is_none() && outputs.flat.is_none() {
        return Err(Error::invalid_argument("merge: no output file"));
    }
    let mut report = Reporter::new(monitor);
    let names = named(inputs);
    let what = format!("merging {} images", inputs.len());
    let (with_deep, with_flat) = (outputs.deep.is_some(), outputs.flat.is_some());
    let targets = Targets::of(outputs);
    pipeline::run(
        &names,
        &what,
        targets,
        None,
        options,
        &mut report,
        |images, o, _| {
            let images: Vec<&DeepImage> = images.iter().collect();
            // Composited as the flat output encodes it; the deep merge is made as the deep
            // output is written, beside it.
            let flat = Composite::new(crate::ops::elements(&images), o);
            let o = *o;
            let deep = move || crate::ops::merge(&images, &o);
            Ok((
                with_deep.then(|| Deep::Later(Box::new(deep))),
                with_flat.then_some(Flat::Composite(flat)),
            ))
        },
    )
}
