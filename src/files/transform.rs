//! Transforms: a deep file moved across the frame and in depth. Moves in depth and by whole
//! pixels are streamed by blocks (each block's rows moved as they are); a sub-pixel move is
//! resampled with the whole image held in memory, as `resize` holds it (an output row takes
//! the input rows of the filter's footprint).

use super::monitor::{Monitor, Reporter};
use super::options::FileOptions;
use super::parts::{in_file, named, Named};
use super::pipeline::{self, tidy_write, Deep, Outputs, Summary, Targets, Timings};
use super::whole::read_whole;
use crate::error::{Error, Result};
use crate::exr::write_deep;
use crate::ops::Filter;
use std::path::Path;
use std::time::Instant;

/// A transform: a move across the frame (with the filter of a sub-pixel move), then in depth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// Pixels to move by, across and down (whole numbers: every sample copied).
    pub translate: (f64, f64),
    /// The filter of a sub-pixel move: box, triangle or gaussian (weights not negative).
    pub filter: Filter,
    /// Every depth `z` becomes `z · depth_scale + depth_offset`; the scale above 0.
    pub depth_scale: f64,
    /// See `depth_scale`.
    pub depth_offset: f64,
}

impl Default for Transform {
    fn default() -> Self {
        Transform {
            translate: (0.0, 0.0),
            filter: Filter::Triangle,
            depth_scale: 1.0,
            depth_offset: 0.0,
        }
    }
}

/// Moves the deep file `input` by (`dx`, `dy`) pixels into `output` (see
/// [`ops::translate`](crate::ops::translate) and
/// [`ops::translate_filtered`](crate::ops::translate_filtered)): by whole pixels every sample
/// is copied bit for bit and the data window moves, a block of rows at a time, every deep part;
/// by a fraction of a pixel the image (one part) is resampled with `filter` (box, triangle
/// or gaussian), held whole in memory. The display window stays where it is.
pub fn translate(
    input: impl AsRef<Path>,
    dx: f64,
    dy: f64,
    filter: Filter,
    output: impl AsRef<Path>,
    options: &FileOptions,
    monitor: &mut Monitor,
) -> Result<Summary> {
    let how = Transform {
        translate: (dx, dy),
        filter,
        ..Transform::default()
    };
    transform(input, &how, output, options, monitor)
}

/// Makes every depth `z` (and `ZBack`) of the deep file `input` `z · scale + offset` into
/// `output` (see [`ops::depth_transform`](crate::ops::depth_transform)), a block of rows at a
/// time, every deep part; `scale` must be above 0.
pub fn depth_transform(
    input: impl AsRef<Path>,
    scale: f64,
    offset: f64,
    output: impl AsRef<Path>,
    options: &FileOptions,
    monitor: &mut Monitor,
) -> Result<Summary> {
    let how = Transform {
        depth_scale: scale,
        depth_offset: offset,
        ..Transform::default()
    };
    transform(input, &how, output, options, monitor)
}

/// Transforms the deep file `input` by `how` into `output` in one pass: in depth first
/// ([`depth_transform`]), then across the frame ([`translate`]); streamed unless the move is a
/// fraction of a pixel.
pub fn transform(
    input: impl AsRef<Path>,
    how: &Transform,
    output: impl AsRef<Path>,
    options: &FileOptions,
    monitor: &mut Monitor,
) -> Result<Summary> {
    let (dx, dy) = how.translate;
    let (scale, offset) = (how.depth_scale, how.depth_offset);
    crate::ops::check_depth_transform(scale, offset)?;
    if !dx.is_finite() || !dy.is_finite() {
        return Err(Error::invalid_argument(format!(
            "translate: a move by ({dx}, {dy}) pixels (both must be finite)"
        )));
    }
    if how.filter.has_negative_lobes() {
        return Err(Error::invalid_argument(
            "translate: a sub-pixel move takes a filter of non-negative weights (box, \
             triangle, gaussian)",
        ));
    }
    let in_depth = scale != 1.0 || offset != 0.0;
    let whole = |v: f64| v.fract() == 0.0 && v.abs() <= f64::from(i32::MAX);
    if !(whole(dx) && whole(dy)) {
        let input = Named::new(input.as_ref());
        return resampled(&input, how, output.as_ref(), options, monitor);
    }
    let (dx, dy) = (dx as i32, dy as i32);
    let outputs = Outputs::deep(output);
    let mut report = Reporter::new(monitor);
    let inputs = named(&[input.as_ref()]);
    let mut targets = Targets::of(&outputs);
    targets.shift = (dx, dy);
    let what = match ((dx, dy) != (0, 0), in_depth) {
        (true, true) => format!("moving by ({dx}, {dy}) pixels and in depth"),
        (true, false) => format!("moving by ({dx}, {dy}) pixels"),
        _ => "moving in depth".to_string(),
    };
    pipeline::run(
        &inputs,
        &what,
        targets,
        None,
        options,
        &mut report,
        |images, _, _| {
            let img = &images[0];
            let moved = match (in_depth, (dx, dy)) {
                (true, (0, 0)) => crate::ops::depth_transform(img, scale, offset)?,
                (true, _) => {
                    let deeper = crate::ops::depth_transform(img, scale, offset)?;
                    crate::ops::translate(&deeper, dx, dy)?
                }
                (false, _) => crate::ops::translate(img, dx, dy)?,
            };
            Ok((Some(Deep::Image(moved)), None))
        },
    )
}

/// A sub-pixel move: the whole image resampled and written at once.
fn resampled(
    input: &Named,
    how: &Transform,
    output: &Path,
    options: &FileOptions,
    monitor: &mut Monitor,
) -> Result<Summary> {
    let mut report = Reporter::new(monitor);
    let started = Instant::now();
    report.stage(&format!("reading {}", input.name))?;
    let (whole, note) = read_whole(input, options)?;
    if let Some(n) = note {
        report.note(&n);
    }
    let (image, header) = (whole.image, whole.header);
    let read = started.elapsed();
    let ((dx, dy), filter) = (how.translate, how.filter);
    let o = options.resolve([(&header, input.name.as_str())], &mut report);
    report.stage(&format!("moving {} by ({dx}, {dy}) pixels", input.name))?;
    let t = Instant::now();
    let out =
        crate::ops::translate_filtered(&image, dx, dy, filter, &o).map_err(in_file(&input.name))?;
    let composite = t.elapsed();
    let t = Instant::now();
    let write = tidy_write(options, &o, &out, &header, header.display_window);
    report.stage(&format!("writing {}", output.display()))?;
    write_deep(output, &out, &write).map_err(in_file(&output.display().to_string()))?;
    Ok(Summary {
        input_samples: vec![image.total_samples()],
        output_samples: out.total_samples(),
        parts: 1,
        repaired: vec![Default::default()],
        timings: Timings {
            read,
            composite,
            write: t.elapsed(),
        },
    })
}
