//! The reduce command: cull, drop and consolidate samples in that order (the library's
//! `files::reduce`), reporting for every step the samples kept and the largest change of the
//! flattened image.

use crate::args::{self, Consolidation, Failure};
use crate::calls::{done, kept_percent, stages, with_monitor};
use crate::groups::{
    file_options, Blocks, DeepOut, DeepOutput, Reading, Report, Shot, Subpixels, Volumes,
};
use crate::output::outln;
use crate::paths::InFile;
use clap::{Args, ValueHint};
use deepcut::files::{self, Steps};
use deepcut::Reduction;
use std::time::Instant;

/// Removes samples in up to three steps, always in this order: --cull, --drop, --consolidate;
/// each prints the samples kept and its max error.
///
/// --cull T drops what lies behind the depth where alpha reaches T (at 1, only what is fully
/// hidden: the flattened image does not change), --drop T drops samples whose alpha is below
/// T, --consolidate DZ[:DA] turns runs of points less than DZ behind their front into one
/// point, their exact composite, raising alpha along the run by at most DA (default 1, no
/// limit). Each step prints the samples kept and its max error: the largest change of a
/// flattened pixel. Errors are measured with --model and --coincident (read OUT with the
/// same), on OUT alone: merged with other images, consolidated points are composited behind
/// the others in their depth range.
#[derive(Args, Clone, Debug)]
pub struct Reduce {
    /// The deep image
    #[arg(value_name = "IN.exr", value_hint = ValueHint::FilePath)]
    pub input: InFile,
    #[command(flatten)]
    pub out: DeepOutput,
    /// Drop what lies behind alpha T (0 to 1)
    #[arg(long, value_name = "T", value_parser = args::fraction)]
    pub cull: Option<f64>,
    /// Drop samples of alpha below T (0 to 1)
    #[arg(long, value_name = "T", value_parser = args::fraction)]
    pub drop: Option<f64>,
    /// Merge runs of points DZ deep, alpha rising by at most DA
    #[arg(long, value_name = "DZ[:DA]", value_parser = args::consolidation)]
    pub consolidate: Option<Consolidation>,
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

/// One step's line: its name and settings, samples in → out and its error.
fn step_line(what: &str, r: &Reduction) -> String {
    format!(
        "{what}: {} -> {} samples ({:.1}% kept), max error {:.3e}",
        r.samples_in,
        r.samples_out,
        kept_percent(r),
        r.max_error
    )
}

pub fn reduce(a: &Reduce) -> Result<(), Failure> {
    let out = &a.out.output;
    if a.cull.is_none() && a.drop.is_none() && a.consolidate.is_none() {
        return Err(args::usage(
            "reduce",
            "give at least one of --cull, --drop, --consolidate",
        ));
    }
    let t = Instant::now();
    let steps = Steps {
        cull: a.cull,
        drop: a.drop,
        consolidate: a.consolidate.map(|c| (c.depth, c.alpha)),
    };
    let fo = file_options(&[&a.deep, &a.volumes, &a.subpixels, &a.reading, &a.blocks]);
    let ran = with_monitor(a.report.quiet, |m| {
        files::reduce(&a.input, &steps, out, &fo, m)
    })?;
    // The steps change the image one after the other, so the change of its flattened pixels
    // is at most the sum of the steps' largest changes.
    let read = ran.summary.input_samples[0] as u64;
    let mut total = Reduction {
        samples_in: read,
        samples_out: read,
        max_error: 0.0,
    };
    let mut lines = Vec::new();
    for (what, r) in &ran.steps {
        lines.push(step_line(what, r));
        total.samples_out = r.samples_out;
        total.max_error += r.max_error;
    }
    if !a.report.quiet {
        for line in &lines {
            outln!("{line}")?;
        }
        outln!("{}", step_line("total", &total))?;
        outln!(
            "max error: the largest change of a flattened pixel (any colour channel or alpha), \
             an upper bound; the total adds up the steps'"
        )?;
    }
    done(&a.report, t, format!("reduced {} into {out}", a.input))?;
    stages(&a.report, t, &ran.summary.timings, read as usize)
}
