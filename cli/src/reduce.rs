//! The reduce command: cull, drop and consolidate samples in that order (the library's
//! `files::reduce`), reporting for every step the samples kept and the largest change of the
//! flattened image.

use crate::args::{Failure, Parsed};
use crate::calls::{done, file_options, kept_percent, need_inputs, need_output, with_monitor};
use crate::output::outln;
use deepcut::files::{self, Steps};
use deepcut::Reduction;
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
    let steps = Steps {
        cull: p.cull,
        drop: p.drop,
        consolidate: p.consolidate.map(|c| (c.depth, c.alpha)),
    };
    let fo = file_options(p);
    let ran = with_monitor(&p.common, |m| {
        files::reduce(&p.inputs[0], &steps, &out, &fo, m)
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
