//! `reduce`: samples removed in up to three steps (cull, drop, consolidate), each step's
//! samples kept and largest error reported.

use super::compress::add_reduction;
use super::monitor::{Monitor, Reporter};
use super::options::FileOptions;
use super::parts::named;
use super::pipeline::{self, Deep, Outputs, Summary, Targets};
use crate::error::{Error, Result};
use crate::image::DeepImage;
use crate::reduction::Reduction;
use std::path::Path;

/// The steps of a reduction, run in this order: [`cull`](crate::cull) behind alpha `cull`,
/// [`drop_transparent`](crate::drop_transparent) below alpha `drop`, and
/// [`consolidate`](crate::consolidate) runs of points `(depth, alpha)`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Steps {
    /// Drop what lies behind the depth where alpha reaches this.
    pub cull: Option<f64>,
    /// Drop samples whose alpha is below this.
    pub drop: Option<f64>,
    /// Turn runs of points less than `.0` behind their front into one, raising alpha by at
    /// most `.1`.
    pub consolidate: Option<(f64, f64)>,
}

/// What a reduction did: the summary, and each step's name (as "cull 1") and reduction over
/// every block.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReduceSummary {
    /// The call's summary.
    pub summary: Summary,
    /// Each step run: its name and settings, and what it removed and changed.
    pub steps: Vec<(String, Reduction)>,
}

/// Removes samples of `input` by `steps` into `output`. Errors are measured with the
/// options' model and coincidence policy (read `output` with the same), on the output alone.
pub fn reduce(
    input: impl AsRef<Path>,
    steps: &Steps,
    output: impl AsRef<Path>,
    options: &FileOptions,
    monitor: &mut Monitor,
) -> Result<ReduceSummary> {
    if steps.cull.is_none() && steps.drop.is_none() && steps.consolidate.is_none() {
        return Err(Error::invalid_argument("reduce: no step to run"));
    }
    let outputs = Outputs::deep(output);
    let mut report = Reporter::new(monitor);
    let inputs = named(&[input.as_ref()]);
    let targets = Targets::of(&outputs);
    // Per step (cull, drop, consolidate): its name and its reduction over every block.
    let mut done: Vec<(String, Reduction)> = Vec::new();
    let mut calls = 0usize;
    let summary = pipeline::run(
        &inputs,
        "reducing",
        targets,
        None,
        options,
        &mut report,
        |images, o, _| {
            let mut image = images[0].clone();
            let mut step = 0;
            let mut record = |what: String, (next, r): (DeepImage, Reduction)| {
                if calls == 0 {
                    done.push((what, Reduction::default()));
                }
                add_reduction(&mut done[step].1, &r);
                step += 1;
                next
            };
            if let Some(a) = steps.cull {
                image = record(format!("cull {a}"), crate::cull(&image, a, o)?);
            }
            if let Some(a) = steps.drop {
                image = record(format!("drop {a}"), crate::drop_transparent(&image, a, o)?);
            }
            if let Some((depth, alpha)) = steps.consolidate {
                let r = crate::consolidate(&image, depth, alpha, o)?;
                image = record(format!("consolidate {depth}:{alpha}"), r);
            }
            calls += 1;
            Ok((Some(Deep::Image(image)), None))
        },
    )?;
    Ok(ReduceSummary {
        summary,
        steps: done,
    })
}
