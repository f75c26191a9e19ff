//! `counts`: the sample-count map of a deep file, as a flat file.

use super::flat_result::Flat;
use super::monitor::{Monitor, Reporter};
use super::options::FileOptions;
use super::parts::named;
use super::pipeline::{self, Outputs, Summary, Targets};
use crate::error::Result;
use crate::flat::FlatImage;
use std::path::Path;

/// Writes the flat map of samples and volume samples per pixel of `input` (UINT channels
/// `samples`, `volumes`) to `output`; with [`FileOptions::flat_type`], as channels of that
/// type instead (viewers that show UINT channels black show these).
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
        |images, _, _| {
            let counts = crate::ops::sample_counts(&images[0]);
            Ok((
                None,
                Some(Flat::Image(match options.flat_type {
                    Some(_) => as_floats(&counts),
                    None => counts,
                })),
            ))
        },
    )
}

/// The counts' UINT channels as float channels of the same names (exact up to 2^24).
fn as_floats(counts: &FlatImage) -> FlatImage {
    let data = counts.ids().iter().map(|&n| n as f32).collect();
    FlatImage::from_parts(counts.window(), counts.id_names().to_vec(), data)
}
