//! The grade and keymix commands: a deep image colour-corrected by depth, and two deep images
//! mixed by a flat mask (the library's `files::grade` and `files::keymix`).

use crate::args::{self, Failure};
use crate::calls::{done, stages, with_monitor};
use crate::groups::{
    file_options, Blocks, DeepOut, DeepOutput, ModelOnly, Reading, Report, Shot, Volumes,
};
use crate::paths::{InFile, MaskFile};
use clap::{Args, ValueHint};
use deepcut::files;
use deepcut::ops::Grade as How;
use std::path::Path;
use std::time::Instant;

/// Grades a deep image by depth: saturation, gain, offset and gamma on each sample's colour
/// unpremultiplied, in a depth range with soft edges, weighted by a flat mask and --mix.
///
/// Per sample, the colour unpremultiplied by its alpha is desaturated around Rec. 709 luma
/// (--saturation), multiplied (--gain), offset (--offset) and raised to 1/gamma where positive
/// (--gamma), then premultiplied back; alpha and depth are untouched. The grade applies in
/// full in [--near, --far), rising over --near-ramp in front and falling over --far-ramp
/// behind; a volume across an edge is cut there (as slice cuts it) so the grade covers exactly
/// the part inside, a piece in a ramp taking the weight at its middle. --mask FLAT.exr[:CH]
/// (channel A by default; of the image's frame, covering its data window, values 0 to 1) and
/// --mix weight it per pixel. A grade that changes nothing, a mask of 0 and what lies outside
/// the range leave every bit as it was.
#[derive(Args, Clone, Debug)]
pub struct Grade {
    /// The deep image
    #[arg(value_name = "IN.exr", value_hint = ValueHint::FilePath)]
    pub input: InFile,
    #[command(flatten)]
    pub out: DeepOutput,
    /// Multiply the colour: R,G,B or one value [default: 1]
    #[arg(long, value_name = "R,G,B|G", value_parser = args::rgb)]
    pub gain: Option<[f32; 3]>,
    /// Add to it, after the gain [default: 0]
    #[arg(long, value_name = "R,G,B|O", value_parser = args::rgb)]
    pub offset: Option<[f32; 3]>,
    /// Raise it to 1/gamma, each above 0 [default: 1]
    #[arg(long, value_name = "R,G,B|G", value_parser = args::gamma)]
    pub gamma: Option<[f32; 3]>,
    /// Saturation around Rec. 709 luma, before the gain (0: grey) [default: 1]
    #[arg(long, value_name = "S", value_parser = args::finite)]
    pub saturation: Option<f64>,
    /// The near end of the range graded in full (a number, inf or -inf) [default: -inf]
    #[arg(long, value_name = "Z", value_parser = args::depth)]
    pub near: Option<f32>,
    /// Its far end, not included [default: inf]
    #[arg(long, value_name = "Z", value_parser = args::depth)]
    pub far: Option<f32>,
    /// The width over which the grade rises in front of --near [default: 0]
    #[arg(long, value_name = "W", value_parser = args::length)]
    pub near_ramp: Option<f32>,
    /// The width over which it falls behind --far [default: 0]
    #[arg(long, value_name = "W", value_parser = args::length)]
    pub far_ramp: Option<f32>,
    /// Weight the grade by a channel of a flat image (values 0 to 1) [default channel: A]
    #[arg(long, value_name = "FLAT.exr[:CHANNEL]", value_parser = MaskFile::parse, value_hint = ValueHint::FilePath)]
    pub mask: Option<MaskFile>,
    /// How much of the grade to apply, 0 to 1 [default: 1]
    #[arg(long, value_name = "M", value_parser = args::mix)]
    pub mix: Option<f32>,
    #[command(flatten)]
    pub deep: DeepOut,
    #[command(flatten)]
    pub volumes: Volumes,
    #[command(flatten)]
    pub reading: Reading,
    #[command(flatten)]
    pub blocks: Blocks,
    #[command(flatten)]
    pub report: Report,
    #[command(flatten)]
    pub shot: Shot,
}

pub fn grade(a: &Grade) -> Result<(), Failure> {
    let d = How::default();
    let how = How {
        gain: a.gain.unwrap_or(d.gain),
        offset: a.offset.unwrap_or(d.offset),
        gamma: a.gamma.unwrap_or(d.gamma),
        saturation: a.saturation.map_or(d.saturation, |s| s as f32),
        near: a.near.unwrap_or(d.near),
        far: a.far.unwrap_or(d.far),
        near_ramp: a.near_ramp.unwrap_or(d.near_ramp),
        far_ramp: a.far_ramp.unwrap_or(d.far_ramp),
        mix: a.mix.unwrap_or(d.mix),
    };
    if how.near >= how.far {
        return Err(args::usage(
            "grade",
            format!("--near {} must be below --far {}", how.near, how.far),
        ));
    }
    let out = &a.out.output;
    let t = Instant::now();
    let fo = file_options(&[&a.deep, &a.volumes, &a.reading, &a.blocks]);
    let mask = a
        .mask
        .as_ref()
        .map(|m| (Path::new(&m.path), m.channel.as_str()));
    let ran = with_monitor(a.report.quiet, |m| {
        files::grade(&a.input, &how, mask, out, &fo, m)
    })?;
    let by = a
        .mask
        .as_ref()
        .map(|m| format!(" by the mask {m}"))
        .unwrap_or_default();
    let what = format!(
        "graded {}{by} into {out} ({} samples in, {} out)",
        a.input, ran.input_samples[0], ran.output_samples
    );
    done(&a.report, t, what)?;
    stages(&a.report, t, &ran.timings, ran.input_samples[0])
}

/// Image A where a flat mask is 1, image B where it is 0; in between the samples of both, A's
/// weighted by the mask and B's by 1 minus it.
///
/// Where the mask is 0 or 1 the samples are copied bit for bit, so the flatten there is B's or
/// A's; in between, a pixel holds both pixels' samples, A's alphas and colours times the mask
/// m, B's times 1 - m. A and B need the same channels; the output spans the union of their
/// data windows, which the mask (of A's frame, values 0 to 1; channel A by default) must
/// cover.
#[derive(Args, Clone, Debug)]
pub struct Keymix {
    /// Image A, where the mask is 1
    #[arg(value_name = "A.exr", value_hint = ValueHint::FilePath)]
    pub a: InFile,
    /// Image B, where the mask is 0
    #[arg(value_name = "B.exr", value_hint = ValueHint::FilePath)]
    pub b: InFile,
    /// The mask: a channel of a flat image [default channel: A]
    #[arg(long, value_name = "FLAT.exr[:CHANNEL]", required = true, value_parser = MaskFile::parse, value_hint = ValueHint::FilePath)]
    pub mask: MaskFile,
    #[command(flatten)]
    pub out: DeepOutput,
    #[command(flatten)]
    pub deep: DeepOut,
    #[command(flatten)]
    pub model: ModelOnly,
    #[command(flatten)]
    pub reading: Reading,
    #[command(flatten)]
    pub blocks: Blocks,
    #[command(flatten)]
    pub report: Report,
    #[command(flatten)]
    pub shot: Shot,
}

pub fn keymix(a: &Keymix) -> Result<(), Failure> {
    let out = &a.out.output;
    let t = Instant::now();
    let fo = file_options(&[&a.deep, &a.model, &a.reading, &a.blocks]);
    let mask = Path::new(&a.mask.path);
    let ran = with_monitor(a.report.quiet, |m| {
        files::keymix(&a.a, &a.b, mask, &a.mask.channel, out, &fo, m)
    })?;
    let total: usize = ran.input_samples.iter().sum();
    let what = format!(
        "mixed {} and {} by the mask {} into {out} ({total} samples in, {} out)",
        a.a, a.b, a.mask, ran.output_samples
    );
    done(&a.report, t, what)?;
    stages(&a.report, t, &ran.timings, total)
}
