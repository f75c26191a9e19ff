//! The transform command: a deep image moved across the frame and in depth (the library's
//! `files::transform`).

use crate::args::{self, Failure};
use crate::calls::{done, stages, with_monitor};
use crate::groups::{file_options, Blocks, DeepOut, DeepOutput, Reading, Report, Shot, Volumes};
use crate::paths::InFile;
use clap::{Args, ValueEnum, ValueHint};
use deepcut::files::{self, Transform as How};
use deepcut::ops::Filter;
use std::time::Instant;

/// `--filter` of a sub-pixel move: the filters whose weights are not negative.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MoveFilter {
    /// The input pixel whose centre falls in the output pixel.
    Box,
    /// Tent, radius 1 (the default).
    #[value(alias = "tent")]
    Triangle,
    /// Gaussian of standard deviation 1/2, cut at 3/2.
    Gaussian,
}

impl From<MoveFilter> for Filter {
    fn from(f: MoveFilter) -> Filter {
        match f {
            MoveFilter::Box => Filter::Box,
            MoveFilter::Triangle => Filter::Triangle,
            MoveFilter::Gaussian => Filter::Gaussian,
        }
    }
}

/// Moves a deep image across the frame (--translate) and in depth (--depth-scale,
/// --depth-offset).
///
/// A move by whole pixels copies every sample bit for bit and moves the data window (the
/// display window stays), a block of rows at a time. A move by a fraction of a pixel is
/// resampled with --filter: each output pixel's accumulated functions are the weighted sum of
/// its footprint's, so its flatten is the same move of the flatten (to float rounding); the
/// image is held whole in memory, and volumes are moved when read linear. In depth, every Z
/// and ZBack becomes z * S + T (S above 0): a volume keeps its alpha over its new extent, so
/// the flatten changes in its depth only. The depth transform is made first, then the move.
#[derive(Args, Clone, Debug)]
pub struct Transform {
    /// The deep image
    #[arg(value_name = "IN.exr", value_hint = ValueHint::FilePath)]
    pub input: InFile,
    #[command(flatten)]
    pub out: DeepOutput,
    /// Pixels to move by, across and down (2,-3; 0.5,0) [default: 0,0]
    #[arg(long, value_name = "DX,DY", value_parser = args::offset_pair)]
    pub translate: Option<(f64, f64)>,
    /// The filter of a move by a fraction of a pixel
    #[arg(long, value_enum, value_name = "NAME", default_value = "triangle")]
    pub filter: MoveFilter,
    /// Every depth times S, above 0 [default: 1]
    #[arg(long, value_name = "S", value_parser = args::depth_scale)]
    pub depth_scale: Option<f64>,
    /// ... plus T [default: 0]
    #[arg(long, value_name = "T", value_parser = args::finite)]
    pub depth_offset: Option<f64>,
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

pub fn transform(a: &Transform) -> Result<(), Failure> {
    if a.translate.is_none() && a.depth_scale.is_none() && a.depth_offset.is_none() {
        return Err(args::usage(
            "transform",
            "give --translate DX,DY, --depth-scale S or --depth-offset T",
        ));
    }
    let out = &a.out.output;
    let how = How {
        translate: a.translate.unwrap_or((0.0, 0.0)),
        filter: a.filter.into(),
        depth_scale: a.depth_scale.unwrap_or(1.0),
        depth_offset: a.depth_offset.unwrap_or(0.0),
    };
    let t = Instant::now();
    let fo = file_options(&[&a.deep, &a.volumes, &a.reading, &a.blocks]);
    let ran = with_monitor(a.report.quiet, |m| {
        files::transform(&a.input, &how, out, &fo, m)
    })?;
    let (dx, dy) = how.translate;
    let mut moves = Vec::new();
    if (dx, dy) != (0.0, 0.0) {
        moves.push(format!("by ({dx}, {dy}) pixels"));
    }
    if (how.depth_scale, how.depth_offset) != (1.0, 0.0) {
        moves.push(format!(
            "in depth (z * {} + {})",
            how.depth_scale, how.depth_offset
        ));
    }
    if moves.is_empty() {
        moves.push("by nothing (a copy)".to_string());
    }
    let what = format!(
        "moved {} {} into {out} ({} samples)",
        a.input,
        moves.join(" and "),
        ran.output_samples
    );
    done(&a.report, t, what)?;
    stages(&a.report, t, &ran.timings, ran.input_samples[0])
}
