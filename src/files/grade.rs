//! `grade`: a deep file colour-corrected by depth, weighted by an optional flat mask; streamed
//! by blocks, the mask read whole.

use super::mask::read_mask;
use super::monitor::{Monitor, Reporter};
use super::options::FileOptions;
use super::parts::{named, part_header, Named};
use super::pipeline::{self, Deep, Outputs, Summary, Targets};
use crate::error::Result;
use crate::ops::{Grade, Mask};
use std::path::Path;

/// Grades the deep file `input` by `grade` (see [`ops::grade`](crate::ops::grade)) into
/// `output`, a block of rows at a time, every deep part; with `mask`, weighted per pixel by
/// that channel of that flat file, which must be of the input's frame (its display window)
/// and cover its data window, with values from 0 to 1.
pub fn grade(
    input: impl AsRef<Path>,
    grade: &Grade,
    mask: Option<(&Path, &str)>,
    output: impl AsRef<Path>,
    options: &FileOptions,
    monitor: &mut Monitor,
) -> Result<Summary> {
    let mut report = Reporter::new(monitor);
    grade.check()?;
    let input = Named::new(input.as_ref());
    let flat = match mask {
        Some((path, channel)) => {
            let header = part_header(&input, &options.part)?;
            let data = header.data_window;
            Some((
                read_mask(path, channel, &header, data, "grade", &mut report)?,
                channel,
            ))
        }
        None => None,
    };
    let outputs = Outputs::deep(output);
    let inputs = named(&[input.path.as_path()]);
    let targets = Targets::of(&outputs);
    pipeline::run(
        &inputs,
        "grading",
        targets,
        None,
        options,
        &mut report,
        |images, o, probe| {
            // The empty block below the image lies outside the mask: its channels are all it
            // gives.
            let m = match (&flat, probe) {
                (Some((image, channel)), false) => Some(Mask { image, channel }),
                _ => None,
            };
            Ok((
                Some(Deep::Image(crate::ops::grade(&images[0], grade, m, o)?)),
                None,
            ))
        },
    )
}
