//! The reduce command: cull, drop and consolidate samples in that order, reporting for every
//! step the samples kept and the largest change of the flattened image.

use crate::args::{Failure, Parsed};
use crate::commands::{
    done, kept_percent, need_inputs, need_output, options_for, read_input, save_deep,
};
use crate::output::outln;
use crate::progress::Progress;
use deepcut::{DeepImage, Reduction};
use std::time::Instant;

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

pub fn reduce(p: &Parsed) -> Result<(), Failure> {
    need_inputs(p, "reduce", 1, 1, "one input file")?;
    let out = need_output(p, "reduce")?;
    if p.cull.is_none() && p.drop.is_none() && p.consolidate.is_none() {
        return Err(Failure::Usage(
            "reduce: give at least one of --cull, --drop, --consolidate (see deepcut reduce --help)"
                .into(),
        ));
    }
    let t = Instant::now();
    let progress = Progress::new(p.common.quiet);
    let input = read_input(&p.inputs[0], &p.common, &progress)?;
    let o = &options_for(&p.common, [&input])?;
    let mut image = input.image;
    let mut lines = Vec::new();
    // The steps change the image one after the other, so the change of its flattened pixels
    // is at most the sum of the steps' largest changes.
    let mut total = Reduction {
        samples_in: image.total_samples() as u64,
        samples_out: image.total_samples() as u64,
        max_error: 0.0,
    };
    let mut record = |what: String, (next, r): (DeepImage, Reduction)| {
        lines.push(step_line(&what, &r));
        total.samples_out = r.samples_out;
        total.max_error += r.max_error;
        next
    };
    if let Some(a) = p.cull {
        progress.stage(format!("culling at alpha {a}"));
        image = record(format!("cull {a}"), deepcut::cull(&image, a, o)?);
    }
    if let Some(a) = p.drop {
        progress.stage(format!("dropping below alpha {a}"));
        image = record(
            format!("drop {a}"),
            deepcut::drop_transparent(&image, a, o)?,
        );
    }
    if let Some(c) = p.consolidate {
        progress.stage(format!("consolidating within {}", c.depth));
        let r = deepcut::consolidate(&image, c.depth, c.alpha, o)?;
        image = record(format!("consolidate {}:{}", c.depth, c.alpha), r);
    }
    let display = Some(input.header.display_window);
    save_deep(&out, &image, display, o.model, &p.common, &progress)?;
    drop(progress);
    if !p.common.quiet {
        for line in &lines {
            outln!("{line}")?;
        }
        outln!("{}", step_line("total", &total))?;
        outln!(
            "max error: the largest change of a flattened pixel (any colour channel or alpha), \
             an upper bound; the total adds up the steps'"
        )?;
    }
    done(&p.common, t, format!("reduced {} into {out}", p.inputs[0]))
}
