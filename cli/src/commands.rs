//! The file commands flatten, merge, cutout, tidy, compress: each its options, then a check
//! of its command line, one of the library's file operations and a summary.

use crate::args::{self, Failure};
use crate::calls::{done, kept_percent, need_inputs, outputs, stages, with_monitor};
use crate::groups::{
    file_options, Blocks, DeepOut, DeepOutput, Depth, FlatCompressionArg, FlatCompressionName,
    FlatOut, FlatOutput, Interior, Reading, Report, Shot, Subpixels, Volumes,
};
use crate::paths::{DeepFile, FlatFile, InFile};
use clap::{Args, ValueHint};
use deepcut::files::{self, FileOptions, Summary};
use std::time::Instant;

/// " and PATH" when `path` is given.
pub(crate) fn and<T: std::fmt::Display>(path: &Option<T>) -> String {
    path.as_ref()
        .map(|f| format!(" and {f}"))
        .unwrap_or_default()
}

/// " (N parts)" for a multipart run.
fn parts_note(ran: &Summary) -> String {
    if ran.parts > 1 {
        format!(" ({} parts)", ran.parts)
    } else {
        String::new()
    }
}

/// Composites a deep image to a flat image (colour, A, Z, ids).
///
/// The flat output is OpenEXR, each channel in the type its input stores it in unless
/// --half or --float; or PNG when its name ends in .png (colour sRGB-encoded, alpha kept,
/// over the display window).
#[derive(Args, Clone, Debug)]
pub struct Flatten {
    /// The deep image
    #[arg(value_name = "IN.exr", value_hint = ValueHint::FilePath)]
    pub input: InFile,
    #[command(flatten)]
    pub out: FlatOutput,
    /// Compression of the flat EXR output [default: zip]
    #[arg(long, value_enum, value_name = "NAME")]
    pub compression: Option<FlatCompressionName>,
    #[command(flatten)]
    pub flat: FlatOut,
    #[command(flatten)]
    pub volumes: Volumes,
    #[command(flatten)]
    pub subpixels: Subpixels,
    #[command(flatten)]
    pub depth: Depth,
    #[command(flatten)]
    pub reading: Reading,
    #[command(flatten)]
    pub blocks: Blocks,
    #[command(flatten)]
    pub report: Report,
    #[command(flatten)]
    pub shot: Shot,
}

/// The file options of a flat-only command: its groups, and `--compression` for the flat
/// output.
fn flat_only(groups: FileOptions, compression: Option<FlatCompressionName>) -> FileOptions {
    let mut fo = groups;
    if let Some(c) = compression {
        fo.flat_compression = c.into();
    }
    fo
}

pub fn flatten(a: &Flatten) -> Result<(), Failure> {
    let out = &a.out.output;
    let t = Instant::now();
    let fo = file_options(&[
        &a.flat,
        &a.volumes,
        &a.subpixels,
        &a.depth,
        &a.reading,
        &a.blocks,
    ]);
    let fo = flat_only(fo, a.compression);
    let ran = with_monitor(a.report.quiet, |m| files::flatten(&a.input, out, &fo, m))?;
    let what = format!(
        "flattened {} samples into {out}{}",
        ran.input_samples[0],
        parts_note(&ran)
    );
    done(&a.report, t, what)?;
    stages(&a.report, t, &ran.timings, ran.input_samples[0])
}

/// Merges deep images into one tidy deep image over the union of their windows; --flat also
/// writes the flattened merge.
#[derive(Args, Clone, Debug)]
pub struct Merge {
    /// The deep images (at least two)
    #[arg(value_name = "IN.exr", required = true, value_hint = ValueHint::FilePath)]
    pub inputs: Vec<InFile>,
    #[command(flatten)]
    pub out: DeepOutput,
    /// Also write the flattened merge (.exr or .png)
    #[arg(long, value_name = "FLAT.exr", value_hint = ValueHint::FilePath)]
    pub flat: Option<FlatFile>,
    #[command(flatten)]
    pub interior: Interior,
    #[command(flatten)]
    pub deep: DeepOut,
    #[command(flatten)]
    pub flat_compression: FlatCompressionArg,
    #[command(flatten)]
    pub flat_out: FlatOut,
    #[command(flatten)]
    pub volumes: Volumes,
    #[command(flatten)]
    pub subpixels: Subpixels,
    #[command(flatten)]
    pub depth: Depth,
    #[command(flatten)]
    pub reading: Reading,
    #[command(flatten)]
    pub blocks: Blocks,
    #[command(flatten)]
    pub report: Report,
    #[command(flatten)]
    pub shot: Shot,
}

pub fn merge(a: &Merge) -> Result<(), Failure> {
    need_inputs(
        &a.inputs,
        "merge",
        2,
        usize::MAX,
        "at least two input files",
    )?;
    let out = &a.out.output;
    let t = Instant::now();
    let fo = file_options(&[
        &a.interior,
        &a.deep,
        &a.flat_compression,
        &a.flat_out,
        &a.volumes,
        &a.subpixels,
        &a.depth,
        &a.reading,
        &a.blocks,
    ]);
    let outputs = outputs(Some(out), a.flat.as_deref());
    let ran = with_monitor(a.report.quiet, |m| {
        files::merge(&a.inputs, &outputs, &fo, m)
    })?;
    let total: usize = ran.input_samples.iter().sum();
    let what = format!(
        "merged {} images ({total} samples) into {out} ({} samples){}{}",
        a.inputs.len(),
        ran.output_samples,
        and(&a.flat),
        parts_note(&ran)
    );
    done(&a.report, t, what)?;
    stages(&a.report, t, &ran.timings, total)
}

/// What of IN is seen when the holdouts stand in the scene unseen, as a flat image; --deep
/// also writes the deep cutout.
///
/// The deep cutout flattens to the flat one, and the cutouts of a scene's images by each
/// other add up to the merge.
#[derive(Args, Clone, Debug)]
pub struct Cutout {
    /// The deep image to cut out
    #[arg(value_name = "IN.exr", value_hint = ValueHint::FilePath)]
    pub input: InFile,
    /// A holdout (repeatable; at least one)
    #[arg(long, value_name = "HOLDOUT.exr", required = true, value_hint = ValueHint::FilePath)]
    pub by: Vec<InFile>,
    #[command(flatten)]
    pub out: FlatOutput,
    /// Also write the deep cutout (.exr)
    #[arg(long, value_name = "DEEP.exr", value_hint = ValueHint::FilePath)]
    pub deep: Option<DeepFile>,
    #[command(flatten)]
    pub interior: Interior,
    #[command(flatten)]
    pub deep_out: DeepOut,
    #[command(flatten)]
    pub flat_compression: FlatCompressionArg,
    #[command(flatten)]
    pub flat_out: FlatOut,
    #[command(flatten)]
    pub volumes: Volumes,
    #[command(flatten)]
    pub subpixels: Subpixels,
    #[command(flatten)]
    pub depth: Depth,
    #[command(flatten)]
    pub reading: Reading,
    #[command(flatten)]
    pub blocks: Blocks,
    #[command(flatten)]
    pub report: Report,
    #[command(flatten)]
    pub shot: Shot,
}

pub fn cutout(a: &Cutout) -> Result<(), Failure> {
    let out = &a.out.output;
    let t = Instant::now();
    let fo = file_options(&[
        &a.interior,
        &a.deep_out,
        &a.flat_compression,
        &a.flat_out,
        &a.volumes,
        &a.subpixels,
        &a.depth,
        &a.reading,
        &a.blocks,
    ]);
    let outputs = outputs(a.deep.as_deref(), Some(out));
    let ran = with_monitor(a.report.quiet, |m| {
        files::cutout(&a.input, &a.by, &outputs, &fo, m)
    })?;
    let what = format!(
        "cut {} out by {} holdout(s) into {out}{}{}",
        a.input,
        a.by.len(),
        and(&a.deep),
        parts_note(&ran)
    );
    done(&a.report, t, what)?;
    stages(&a.report, t, &ran.timings, ran.input_samples.iter().sum())
}

/// Sorts every pixel and combines coincident and overlapping samples into a tidy deep image.
#[derive(Args, Clone, Debug)]
pub struct Tidy {
    /// The deep image
    #[arg(value_name = "IN.exr", value_hint = ValueHint::FilePath)]
    pub input: InFile,
    #[command(flatten)]
    pub out: DeepOutput,
    #[command(flatten)]
    pub interior: Interior,
    #[command(flatten)]
    pub deep: DeepOut,
    #[command(flatten)]
    pub volumes: Volumes,
    #[command(flatten)]
    pub subpixels: Subpixels,
    #[command(flatten)]
    pub reading: Reading,
    #[command(flatten)]
    pub blocks: Blocks,
    #[command(flatten)]
    pub report: Report,
    #[command(flatten)]
    pub shot: Shot,
}

pub fn tidy(a: &Tidy) -> Result<(), Failure> {
    let out = &a.out.output;
    let t = Instant::now();
    let fo = file_options(&[
        &a.interior,
        &a.deep,
        &a.volumes,
        &a.subpixels,
        &a.reading,
        &a.blocks,
    ]);
    let ran = with_monitor(a.report.quiet, |m| files::tidy(&a.input, out, &fo, m))?;
    let what = format!(
        "tidied {} samples into {out} ({} samples){}",
        ran.input_samples[0],
        ran.output_samples,
        parts_note(&ran)
    );
    done(&a.report, t, what)?;
    stages(&a.report, t, &ran.timings, ran.input_samples[0])
}

/// Compresses every pixel to within T of its accumulated functions, with a one-pass
/// piecewise-linear fit; OUT records the linear model it is read with (--model linear).
///
/// Within T of its accumulated alpha (absolutely) and colour (relative to max(1, the pixel's
/// largest |colour|)) at every float depth. OUT is sorted and non-overlapping and is to be
/// read with --model linear, which it records (deepcutVolumeModel). An exponential volume
/// becomes several linear pieces, so an image of exponential volumes can grow (a warning
/// says so).
#[derive(Args, Clone, Debug)]
pub struct Compress {
    /// The deep image
    #[arg(value_name = "IN.exr", value_hint = ValueHint::FilePath)]
    pub input: InFile,
    #[command(flatten)]
    pub out: DeepOutput,
    /// The error allowed in the accumulated alpha and colour
    #[arg(long, value_name = "T", required = true, value_parser = args::positive)]
    pub tolerance: f64,
    #[command(flatten)]
    pub deep: DeepOut,
    #[command(flatten)]
    pub volumes: Volumes,
    #[command(flatten)]
    pub subpixels: Subpixels,
    #[command(flatten)]
    pub reading: Reading,
    #[command(flatten)]
    pub blocks: Blocks,
    #[command(flatten)]
    pub report: Report,
    #[command(flatten)]
    pub shot: Shot,
}

pub fn compress(a: &Compress) -> Result<(), Failure> {
    let out = &a.out.output;
    let tolerance = a.tolerance;
    let t = Instant::now();
    let fo = file_options(&[&a.deep, &a.volumes, &a.subpixels, &a.reading, &a.blocks]);
    let (ran, r) = with_monitor(a.report.quiet, |m| {
        files::compress(&a.input, tolerance, out, &fo, m)
    })?;
    let kept = kept_percent(&r);
    let what = format!(
        "compressed {} samples into {out}: {} samples ({kept:.1}% kept), max error {:.3e} \
         (tolerance {tolerance:e}); {out} records --model linear",
        r.samples_in, r.samples_out, r.max_error
    );
    done(&a.report, t, what)?;
    stages(&a.report, t, &ran.timings, ran.input_samples[0])
}
