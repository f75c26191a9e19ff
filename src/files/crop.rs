//! `crop`: a deep file over another data window, samples copied bit for bit.

use super::monitor::{Monitor, Reporter};
use super::options::FileOptions;
use super::parts::named;
use super::pipeline::{self, Deep, Outputs, Summary, Targets};
use crate::error::Result;
use crate::window::Window;
use std::path::Path;

/// Writes `input` over `window` (smaller, larger or elsewhere) to `output`: pixels outside
/// the input are empty, samples of pixels outside the window are dropped, the others are
/// copied bit for bit; the display window and the header's other attributes are kept.
pub fn crop(
    input: impl AsRef<Path>,
    window: Window,
    output: impl AsRef<Path>,
    options: &FileOptions,
    monitor: &mut Monitor,
) -> Result<Summary> {
    let outputs = Outputs::deep(output);
    let mut report = Reporter::new(monitor);
    let inputs = named(&[input.as_ref()]);
    let targets = Targets::of(&outputs);
    let over = Some(window);
    // Each block holds rows of `window` over the input's columns: its share of the crop.
    pipeline::run(
        &inputs,
        "cropping",
        targets,
        over,
        options,
        &mut report,
        |images, _, _| {
            let rows = images[0].window();
            let block = Window::new(window.x_min, rows.y_min, window.x_max, rows.y_max);
            Ok((
                Some(Deep::Image(crate::ops::crop(&images[0], block)?)),
                None,
            ))
        },
    )
}
