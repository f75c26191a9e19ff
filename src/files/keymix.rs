//! `keymix`: deep file A where a flat mask is 1, deep file B where it is 0, both weighted in
//! between; the two inputs streamed together by blocks, the mask read whole.

use super::mask::read_mask;
use super::monitor::{Monitor, Reporter};
use super::options::FileOptions;
use super::parts::{named, part_header, Named};
use super::pipeline::{self, Deep, Outputs, Summary, Targets};
use crate::error::Result;
use crate::flat::FlatImage;
use crate::ops::Mask;
use std::path::Path;

/// Mixes the deep files `a` and `b` by channel `channel` of the flat file `mask` (see
/// [`ops::keymix`](crate::ops::keymix)) into `output`, a block of rows at a time, every deep
/// part: over the union of their data windows, which the mask must cover, the mask of A's
/// frame (its display window), with values from 0 to 1.
pub fn keymix(
    a: impl AsRef<Path>,
    b: impl AsRef<Path>,
    mask: &Path,
    channel: &str,
    output: impl AsRef<Path>,
    options: &FileOptions,
    monitor: &mut Monitor,
) -> Result<Summary> {
    let mut report = Reporter::new(monitor);
    let (na, nb) = (Named::new(a.as_ref()), Named::new(b.as_ref()));
    let (ha, hb) = (
        part_header(&na, &options.part)?,
        part_header(&nb, &options.part)?,
    );
    let data = ha.data_window.union(&hb.data_window);
    let flat = read_mask(mask, channel, &ha, data, "keymix", &mut report)?;
    let outputs = Outputs::deep(output);
    let inputs = named(&[na.path.as_path(), nb.path.as_path()]);
    let targets = Targets::of(&outputs);
    pipeline::run(
        &inputs,
        "keymixing",
        targets,
        None,
        options,
        &mut report,
        |images, _, probe| {
            let window = images[0].window().union(&images[1].window());
            // The empty block below the images lies outside the mask: a mask of 0 there gives
            // the result's channels.
            let zero;
            let m = if probe {
                let n = window.pixel_count()?;
                zero = FlatImage::new(window, vec![channel.to_string()], vec![0.0; n])?;
                Mask {
                    image: &zero,
                    channel,
                }
            } else {
                Mask {
                    image: &flat,
                    channel,
                }
            };
            Ok((
                Some(Deep::Image(crate::ops::keymix(&images[0], &images[1], m)?)),
                None,
            ))
        },
    )
}
