//! Deep parts read whole, for the calls that need a whole image at once (resize, shadow
//! maps, lookups): the file read in one go (refused when larger than the memory limit) and
//! decoded on every thread.

use super::monitor::Reporter;
use super::options::FileOptions;
use super::parts::{in_file, Named};
use super::pipeline::repaired_note;
use crate::error::Result;
use crate::exr::{read_bytes, read_deep_part_bytes, PartHeader};
use crate::image::DeepImage;

/// One input read whole: its image (under the options' model) and its part's header.
pub(crate) struct Whole {
    pub image: DeepImage,
    pub header: PartHeader,
    pub name: String,
}

/// Reads the options' part of `input` whole; the values it repaired, if any, as a note.
pub(crate) fn read_whole(input: &Named, fo: &FileOptions) -> Result<(Whole, Option<String>)> {
    let bytes = read_bytes(&input.path)?;
    let part =
        read_deep_part_bytes(&bytes, &fo.part, fo.options.threads).map_err(in_file(&input.name))?;
    let header = part.header().clone();
    let (image, repaired) = part
        .to_image_with(fo.values)
        .map_err(in_file(&input.name))?;
    let whole = Whole {
        image: fo.under_model(image),
        header,
        name: input.name.clone(),
    };
    Ok((whole, repaired_note(&input.name, &repaired)))
}

/// Reads every input whole at once (each decoded in parallel too); the first failure in
/// `inputs` order is the error. Notes of repaired values follow in `inputs` order.
pub(crate) fn read_all(
    inputs: &[Named],
    fo: &FileOptions,
    report: &mut Reporter,
) -> Result<Vec<Whole>> {
    let reads: Vec<_> = inputs.iter().map(|i| move || read_whole(i, fo)).collect();
    let read = crate::parallel::spread(fo.options.threads, reads)
        .into_iter()
        .collect::<Result<Vec<_>>>()?;
    let mut out = Vec::with_capacity(read.len());
    for (whole, note) in read {
        if let Some(n) = note {
            report.note(&n);
        }
        out.push(whole);
    }
    Ok(out)
}

/// Reads the part `options` names of the deep file `path` whole (the file in one read,
/// refused when larger than [`memory_limit`](crate::memory_limit)), under the options' model
/// and value policy; returns the image and the part's header.
pub fn read_image(
    path: impl AsRef<std::path::Path>,
    options: &FileOptions,
    monitor: &mut super::Monitor,
) -> Result<(DeepImage, PartHeader)> {
    let mut report = Reporter::new(monitor);
    let input = Named::new(path.as_ref());
    report.stage(&format!("reading {}", input.name))?;
    let (whole, note) = read_whole(&input, options)?;
    if let Some(n) = note {
        report.note(&n);
    }
    Ok((whole.image, whole.header))
}
