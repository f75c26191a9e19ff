//! The deepen command: a flat image made deep, one sample per pixel (the library's
//! `files::deepen`).

use crate::args::{self, Failure};
use crate::calls::{done, stages, with_monitor};
use crate::groups::{file_options, Blocks, DeepOut, DeepOutput, ModelName, Report, Shot};
use crate::paths::InFile;
use clap::{Args, ValueHint};
use deepcut::files;
use deepcut::ops::{Deepen as How, DepthFrom};
use std::time::Instant;

/// Makes a flat image deep: one sample per pixel that holds anything, at its Z or a constant
/// depth, a point or a volume of a thickness; its flatten is the flat image.
///
/// The sample carries the pixel's alpha, colours and ids as they are (premultiplied, each
/// channel in the type the flat file stores it in). Its depth is the Z channel (and ZBack,
/// when there is one and no --thickness), or --z for every pixel. --thickness T makes each
/// sample a volume T deep behind its front, read under --model (recorded on the output).
/// Pixels whose alpha and colours are all 0 get no sample unless --keep-empty (then at a
/// finite depth only). A point image flattens back to the flat image bit for bit; a volume
/// to its alpha and colour bit for bit. The display window and the header's other
/// attributes are carried.
#[derive(Args, Clone, Debug)]
pub struct Deepen {
    /// The flat image
    #[arg(value_name = "FLAT.exr", value_hint = ValueHint::FilePath)]
    pub input: InFile,
    #[command(flatten)]
    pub out: DeepOutput,
    /// Every sample at this depth [default: the Z channel's]
    #[arg(long, value_name = "Z", value_parser = args::finite_depth)]
    pub z: Option<f32>,
    /// Make each sample a volume this deep behind its front [default: 0, points (or ZBack)]
    #[arg(long, value_name = "T", value_parser = args::length)]
    pub thickness: Option<f32>,
    /// The model volumes are read with, recorded on the output [default: exponential]
    #[arg(long, value_enum, value_name = "MODEL")]
    pub model: Option<ModelName>,
    /// Give pixels of alpha and colour 0 a sample too
    #[arg(long)]
    pub keep_empty: bool,
    /// Worker threads, 0 = every core (results do not depend on it)
    #[arg(long, value_name = "N", value_parser = crate::groups::threads)]
    pub threads: Option<usize>,
    #[command(flatten)]
    pub deep: DeepOut,
    #[command(flatten)]
    pub blocks: Blocks,
    #[command(flatten)]
    pub report: Report,
    #[command(flatten)]
    pub shot: Shot,
}

pub fn deepen(a: &Deepen) -> Result<(), Failure> {
    let out = &a.out.output;
    let how = How {
        depth: a.z.map_or(DepthFrom::Channels, DepthFrom::Constant),
        thickness: a.thickness.unwrap_or(0.0),
        model: a.model.map_or(deepcut::Model::Exponential, Into::into),
        keep_empty: a.keep_empty,
    };
    let t = Instant::now();
    let mut fo = file_options(&[&a.deep, &a.blocks]);
    if let Some(n) = a.threads {
        fo.options.threads = n;
    }
    let ran = with_monitor(a.report.quiet, |m| {
        files::deepen(&a.input, out, &how, &fo, m)
    })?;
    let kind = if how.thickness > 0.0 {
        format!("volumes {} deep", how.thickness)
    } else {
        "samples".to_string()
    };
    let what = format!(
        "deepened {} ({} pixels) into {out} ({} {kind})",
        a.input, ran.input_samples[0], ran.output_samples
    );
    done(&a.report, t, what)?;
    stages(&a.report, t, &ran.timings, ran.input_samples[0])
}
