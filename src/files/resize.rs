//! `resize`: a deep file resampled with a filter (the whole image held in memory: an output
//! row needs the input rows of its filter's footprint).

use super::monitor::{Monitor, Reporter};
use super::options::FileOptions;
use super::parts::{in_file, Named};
use super::pipeline::tidy_write;
use super::pipeline::Timings;
use super::whole::read_whole;
use crate::error::{Error, Result};
use crate::exr::write_deep;
use crate::ops::{Filter, FrameResize};
use crate::window::Window;
use std::path::Path;
use std::time::Instant;

/// The size of a resized image: of its display window (its frame), as `oiiotool --resize`
/// reads it; the data window is scaled with it (see
/// [`ops::FrameResize`](crate::ops::FrameResize)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ResizeTo {
    /// A display window of this many pixels across and down.
    Size(usize, usize),
    /// The display window's size times this, rounded (at least one pixel).
    Scale(f64),
}

/// What a resize did.
#[derive(Clone, Debug, PartialEq)]
pub struct ResizeSummary {
    /// The input's data window's width and height, and its samples.
    pub input: (usize, usize, usize),
    /// The output's data window's width and height, and its samples.
    pub output: (usize, usize, usize),
    /// The input's and the output's display windows.
    pub display: (Window, Window),
    /// The output's data window.
    pub data_window: Window,
    /// The samples the filter made, before any compression.
    pub resized_samples: usize,
    /// The time spent reading, resizing (and compressing) and writing.
    pub timings: Timings,
    /// With a tolerance: the samples before compression and the compression's largest error.
    pub compressed: Option<(usize, f64)>,
    /// The error of clamping a filter's negative lobes (see
    /// [`ops::Resized`](crate::ops::Resized)); 0 for filters without them.
    pub clamp_error: f64,
}

/// Resizes `input` to `to` with `filter` (see [`ops::resize`](crate::ops::resize)) into
/// `output`, in the frame of its display window as `oiiotool --resize` does (see
/// [`ops::FrameResize`](crate::ops::FrameResize)); with `tolerance`, the result is also
/// compressed to within it (as [`compress`](super::compress()), recorded as the linear model):
/// a wide filter spreads every sample over its footprint, multiplying the samples.
pub fn resize(
    input: impl AsRef<Path>,
    to: ResizeTo,
    filter: Filter,
    tolerance: Option<f64>,
    output: impl AsRef<Path>,
    options: &FileOptions,
    monitor: &mut Monitor,
) -> Result<ResizeSummary> {
    let mut report = Reporter::new(monitor);
    let input = Named::new(input.as_ref());
    let output = output.as_ref();
    let started = Instant::now();
    report.stage(&format!("reading {}", input.name))?;
    let (whole, _) = read_whole(&input, options)?;
    let (image, header) = (whole.image, whole.header);
    let read = started.elapsed();
    let w = image.window();
    let frame = header.display_window;
    let (width, height) = match to {
        ResizeTo::Size(a, b) => (a, b),
        ResizeTo::Scale(s) if s.is_finite() && s > 0.0 => (
            ((frame.width() as f64 * s).round() as usize).max(1),
            ((frame.height() as f64 * s).round() as usize).max(1),
        ),
        ResizeTo::Scale(s) => {
            return Err(Error::invalid_argument(format!(
                "resize: scale {s} is not a number above 0"
            )))
        }
    };
    let o = options.resolve([(&header, input.name.as_str())], &mut report);
    report.stage(&format!("resizing {}", input.name))?;
    let resizing = Instant::now();
    let plan = FrameResize::new(frame, w, width, height).map_err(in_file(&input.name))?;
    let resized =
        crate::ops::resize_in_frame(&image, &plan, filter, &o).map_err(in_file(&input.name))?;
    let mut out = resized.image;
    let resized_samples = out.total_samples();
    // A wide filter multiplies the samples; a tolerance compresses them as `compress` does.
    let mut compressed = None;
    if let Some(tolerance) = tolerance {
        let before = out.total_samples();
        let (small, r) = crate::compress(&out, tolerance, &o).map_err(in_file(&input.name))?;
        compressed = Some((before, r.max_error));
        out = small;
    }
    let composite = resizing.elapsed();
    let writing = Instant::now();
    let write = tidy_write(options, &o, &out, &header, plan.display);
    report.stage(&format!("writing {}", output.display()))?;
    write_deep(output, &out, &write).map_err(in_file(&output.display().to_string()))?;
    Ok(ResizeSummary {
        input: (w.width(), w.height(), image.total_samples()),
        output: (plan.data.width(), plan.data.height(), out.total_samples()),
        display: (frame, plan.display),
        data_window: plan.data,
        resized_samples,
        timings: Timings {
            read,
            composite,
            write: writing.elapsed(),
        },
        compressed,
        clamp_error: resized.clamp_error,
    })
}
