//! `deepen`: a flat file made deep, one sample per pixel. The block pipeline reads deep
//! inputs, so this call has a path of its own: the flat file is read whole (as every flat
//! input is, through the `exr` crate), and the deep output is written a block of rows at a
//! time (the same bytes for any block size), with the flat file's display window and
//! attributes.

use super::monitor::{Monitor, Reporter};
use super::options::{FileOptions, Layout};
use super::parts::in_file;
use super::pipeline::{Summary, Timings};
use super::stats;
use crate::channel::SampleType;
use crate::error::Result;
use crate::exr::{
    read_flat, read_flat_header, Carried, ChannelInfo, DeepImageState, DeepWriter, WriteOptions,
    DEFAULT_BLOCK_BYTES,
};
use crate::image::DeepImage;
use crate::ops::Deepen;
use crate::options::Model;
use crate::window::Window;
use std::path::Path;
use std::time::Instant;

/// Makes the flat file `input` deep (see [`ops::deepen`](crate::ops::deepen)) into `output`:
/// each channel in the type the flat file stores it in (depths as FLOAT), the display window
/// and the other attributes of its header carried; volumes record `how.model`.
pub fn deepen(
    input: impl AsRef<Path>,
    output: impl AsRef<Path>,
    how: &Deepen,
    options: &FileOptions,
    monitor: &mut Monitor,
) -> Result<Summary> {
    let (input, output) = (input.as_ref(), output.as_ref());
    let (name, out_name) = (input.display().to_string(), output.display().to_string());
    let mut report = Reporter::new(monitor);
    let started = Instant::now();
    report.stage(&format!("reading {name}"))?;
    let header = read_flat_header(input)?;
    let flat = read_flat(input)?;
    let read = started.elapsed();
    let w = flat.window();
    // The channels of the result, from a row below the image (nothing seen there).
    let below = Window::new(w.x_min, w.y_max + 1, w.x_max, w.y_max + 1);
    let probe =
        crate::ops::deepen(&crate::ops::crop_flat(&flat, below)?, how).map_err(in_file(&name))?;
    let stored = |n: &str| {
        header
            .channels
            .iter()
            .find(|c| c.name == n)
            .map(|c| c.sample_type)
    };
    let types: Vec<SampleType> = probe
        .channels()
        .iter()
        .map(|c| match (c.name.as_str(), c.sample_type) {
            ("Z" | "ZBack", _) | (_, SampleType::Uint) => c.sample_type,
            (n, t) => stored(n).filter(|&s| s != SampleType::Uint).unwrap_or(t),
        })
        .collect();
    let channels: Vec<ChannelInfo> = probe
        .channels()
        .iter()
        .zip(&types)
        .map(|(c, &t)| ChannelInfo {
            name: c.name.clone(),
            sample_type: t,
        })
        .collect();
    let volumes = probe.volume_model().is_some();
    let write = WriteOptions {
        compression: options.compression,
        display_window: Some(header.display_window),
        // A placeholder, filled in once every block is written, when asked for.
        deep_image_state: options.record_state.then_some(DeepImageState::Messy),
        volume_model: (volumes && how.model == Model::Linear).then_some(Model::Linear),
        threads: options.options.threads,
        tile_size: match options.layout {
            Layout::Tiles(a, b) => Some((a, b)),
            _ => None,
        },
        carried: Carried::from_header(&header),
    };
    let t = Instant::now();
    let mut writer =
        DeepWriter::create(output, w, &channels, &write).map_err(in_file(&out_name))?;
    let mut write_time = t.elapsed();
    // Blocks of rows: as asked, else about the default budget of output samples.
    let per_row = (w.width() as u64 * (channels.len() as u64 * 4 + 24)).max(1);
    let rows = match options.block_rows {
        Some(0) => w.height(),
        Some(n) => n,
        None => usize::try_from(DEFAULT_BLOCK_BYTES / per_row).unwrap_or(usize::MAX),
    }
    .clamp(1, w.height().max(1));
    report.total = w.height() as u64;
    let what = format!("deepening {name}");
    let (mut samples, mut composite) = (0usize, std::time::Duration::ZERO);
    let mut state = DeepImageState::Tidy;
    let blocks = w.height().div_ceil(rows);
    for (i, top) in (0..w.height()).step_by(rows).enumerate() {
        if blocks > 1 {
            report.stage(&format!("{what}: block {} of {blocks}", i + 1))?;
        } else {
            report.stage(&what)?;
        }
        let t = Instant::now();
        let y0 = w.y_min + top as i32;
        let y1 = w.y_min + (top + rows).min(w.height()) as i32 - 1;
        let part = crate::ops::crop_flat(&flat, Window::new(w.x_min, y0, w.x_max, y1))?;
        let deep = typed(
            crate::ops::deepen(&part, how).map_err(in_file(&name))?,
            &types,
        )?;
        composite += t.elapsed();
        let t = Instant::now();
        samples += deep.total_samples();
        state = stats::both(state, stats::image_state(&deep));
        writer.write_rows(&deep).map_err(in_file(&out_name))?;
        write_time += t.elapsed();
        report.done += (y1 - y0 + 1) as u64;
    }
    report.done = report.total;
    report.stage(&format!("{what}: finishing the output"))?;
    let t = Instant::now();
    if options.record_state {
        writer
            .set_deep_image_state(state)
            .map_err(in_file(&out_name))?;
    }
    let pending = writer.finish().map_err(in_file(&out_name))?;
    report.check()?;
    pending.commit()?;
    write_time += t.elapsed();
    Ok(Summary {
        input_samples: vec![w.pixel_count()?],
        output_samples: samples,
        parts: 1,
        repaired: vec![Default::default()],
        timings: Timings {
            read,
            composite,
            write: write_time,
        },
    })
}

/// `image` with its channels stored as `types` (values kept: a flat file's HALF values are
/// HALF values held in f32).
fn typed(image: DeepImage, types: &[SampleType]) -> Result<DeepImage> {
    let mut channels = image.channels().to_vec();
    for (c, &t) in channels.iter_mut().zip(types) {
        c.sample_type = t;
    }
    let (w, offsets) = (image.window(), image.offsets().to_vec());
    let out = DeepImage::from_parts(w, offsets, channels, image.has_volumes())?;
    Ok(out.with_volume_model(image.volume_model()))
}
