//! `flatten`: a deep file composited to a flat one.

use super::flat_result::{Composite, Flat};
use super::monitor::{Monitor, Reporter};
use super::options::FileOptions;
use super::parts::named;
use super::pipeline::{self, Outputs, Summary, Targets};
use crate::error::Result;
use std::path::Path;

/// Composites the deep file `input` to the flat file `output` (colour, alpha, depth per
/// [`Options::depth`](crate::Options::depth), ids), block by block.
pub fn flatten(
    input: impl AsRef<Path>,
    output: impl AsRef<Path>,
    options: &FileOptions,
    monitor: &mut Monitor,
) -> Result<Summary> {
    let outputs = Outputs::flat(output);
    let mut report = Reporter::new(monitor);
    let inputs = named(&[input.as_ref()]);
    let targets = Targets::of(&outputs);
    pipeline::run(
        &inputs,
        "flattening",
        targets,
        None,
        options,
        &mut report,
        |images, o, _| {
            let flat = Composite::new(vec![(&images[0], crate::engine::Part::Element)], o);
            Ok((None, Some(Flat::Composite(flat))))
        },
    )
}
