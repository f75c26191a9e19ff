//! The crop command: a deep file over another data window (the library's `files::crop`).

use crate::args::{self, Failure};
use crate::calls::{done, stages, with_monitor};
use crate::groups::{file_options, Blocks, DeepOut, DeepOutput, Reading, Report, Shot};
use crate::paths::InFile;
use clap::{Args, ValueHint};
use deepcut::files;
use std::time::Instant;

/// The image over another data window, smaller, larger or elsewhere, samples copied bit for
/// bit.
///
/// The window is given by inclusive bounds, as EXR's dataWindow, or as oiiotool's geometry
/// WxH+X+Y. Pixels outside the input are empty, samples of pixels outside the window are
/// dropped, the others are copied bit for bit (ids too). The display window and the header's
/// other attributes are kept.
#[derive(Args, Clone, Debug)]
pub struct Crop {
    /// The deep image
    #[arg(value_name = "IN.exr", value_hint = ValueHint::FilePath)]
    pub input: InFile,
    /// The new data window
    #[arg(long, value_name = "X0,Y0,X1,Y1|WxH+X+Y", required = true, value_parser = args::window)]
    pub window: deepcut::Window,
    #[command(flatten)]
    pub out: DeepOutput,
    #[command(flatten)]
    pub deep: DeepOut,
    #[command(flatten)]
    pub reading: Reading,
    #[command(flatten)]
    pub blocks: Blocks,
    #[command(flatten)]
    pub report: Report,
    #[command(flatten)]
    pub shot: Shot,
}

pub fn crop(a: &Crop) -> Result<(), Failure> {
    let window = a.window;
    let out = &a.out.output;
    let t = Instant::now();
    let fo = file_options(&[&a.deep, &a.reading, &a.blocks]);
    let ran = with_monitor(a.report.quiet, |m| {
        files::crop(&a.input, window, out, &fo, m)
    })?;
    let what = format!(
        "cropped {} to {},{},{},{} ({} x {}, {} samples kept) into {out}",
        a.input,
        window.x_min,
        window.y_min,
        window.x_max,
        window.y_max,
        window.width(),
        window.height(),
        ran.output_samples
    );
    done(&a.report, t, what)?;
    stages(&a.report, t, &ran.timings, ran.input_samples[0])
}
