//! `slice`: what of a deep file lies in a depth range, deep and optionally flat.

use super::flat_result::Flat;
use super::monitor::{Monitor, Reporter};
use super::options::FileOptions;
use super::parts::named;
use super::pipeline::{self, Deep, Outputs, Summary, Targets};
use crate::error::{Error, Result};
use std::path::Path;

/// Writes what of `input` lies in `[near, far)` to `outputs` (see
/// [`ops::slice`](crate::ops::slice)): the deep slice, its flatten, or both.
pub fn slice(
    input: impl AsRef<Path>,
    near: f32,
    far: f32,
    outputs: &Outputs,
    options: &FileOptions,
    monitor: &mut Monitor,
) -> Result<Summary> {
    if near.is_nan() || far.is_nan() || near >= far {
        return Err(Error::invalid_argument(format!(
            "slice: near {near} must be below far {far}"
        )));
    }
    if outputs.deep.is_none() && outputs.flat.is_none() {
        return Err(Error::invalid_argument("slice: no output file"));
    }
    let mut report = Reporter::new(monitor);
    let inputs = named(&[input.as_ref()]);
    let with_flat = outputs.flat.is_some();
    let targets = Targets::of(outputs);
    pipeline::run(
        &inputs,
        "slicing",
        targets,
        None,
        options,
        &mut report,
        |images, o, _| {
            let kept = crate::ops::slice(&images[0], near, far, o)?;
            let flat = with_flat
                .then(|| crate::ops::flatten(&kept, o))
                .transpose()?;
            Ok((Some(Deep::Image(kept)), flat.map(Flat::Image)))
        },
    )
}
