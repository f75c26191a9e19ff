//! `cutout`: a deep file cut out by holdout files (seed eq. 1), flat, deep, or both.

use super::flat_result::{Composite, Flat};
use super::monitor::{Monitor, Reporter};
use super::options::FileOptions;
use super::parts::named;
use super::pipeline::{self, Deep, Outputs, Summary, Targets};
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// What of `input` is seen when the `holdouts` stand in the scene unseen, written to
/// `outputs`: the flat cutout, the deep one (it flattens to the flat one, and the cutouts of
/// a scene's images by each other add up to the merge), or both.
pub fn cutout<P: AsRef<Path>>(
    input: impl AsRef<Path>,
    holdouts: &[P],
    outputs: &Outputs,
    options: &FileOptions,
    monitor: &mut Monitor,
) -> Result<Summary> {
    if holdouts.is_empty() {
        return Err(Error::invalid_argument("cutout: no holdout files"));
    }
    if outputs.deep.is_none() && outputs.flat.is_none() {
        return Err(Error::invalid_argument("cutout: no output file"));
    }
    let mut report = Reporter::new(monitor);
    let paths: Vec<PathBuf> = std::iter::once(input.as_ref().to_path_buf())
        .chain(holdouts.iter().map(|h| h.as_ref().to_path_buf()))
        .collect();
    let names = named(&paths);
    let (with_deep, with_flat) = (outputs.deep.is_some(), outputs.flat.is_some());
    let targets = Targets::of(outputs);
    pipeline::run(
        &names,
        "cutting out",
        targets,
        None,
        options,
        &mut report,
        |images, o, _| {
            let (input, by) = (&images[0], images[1..].iter().collect::<Vec<_>>());
            // Composited as the flat output encodes it; the deep cutout is made as the deep
            // output is written, beside it.
            let flat = Composite::new(crate::ops::cut(input, &by), o);
            let o = *o;
            let deep = move || crate::ops::cutout_deep(input, &by, &o);
            Ok((
                with_deep.then(|| Deep::Later(Box::new(deep))),
                with_flat.then_some(Flat::Composite(flat)),
            ))
        },
    )
}
