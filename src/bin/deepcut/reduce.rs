//! The reduce command: cull, drop and consolidate samples in that order, reporting for every
//! step the samples kept and the largest change of the flattened image.

use crate::args::{Failure, Parsed};
use crate::blocks;
use crate::commands::{add_reduction, done, kept_percent, need_inputs, need_output};
use crate::output::outln;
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
    // Per step (cull, drop, consolidate): its name and its reduction over every block.
    let mut steps: Vec<(String, Reduction)> = Vec::new();
    let mut calls = 0usize;
    let outputs = blocks::Outputs {
        deep: Some(&out),
        model: None,
        flat: None,
    };
    let ran = blocks::run(p, &p.inputs, "reducing", outputs, |images, o, _probe| {
        let mut image = images[0].clone();
        let mut step = 0;
        let mut record = |what: String, (next, r): (DeepImage, Reduction)| {
            if calls == 0 {
                steps.push((what, Reduction::default()));
            }
            add_reduction(&mut steps[step].1, &r);
            step += 1;
            next
        };
        if let Some(a) = p.cull {
            image = record(format!("cull {a}"), deepcut::cull(&image, a, o)?);
        }
        if let Some(a) = p.drop {
            image = record(
                format!("drop {a}"),
                deepcut::drop_transparent(&image, a, o)?,
            );
        }
        if let Some(c) = p.consolidate {
            let r = deepcut::consolidate(&image, c.depth, c.alpha, o)?;
            image = record(format!("consolidate {}:{}", c.depth, c.alpha), r);
        }
        calls += 1;
        Ok((Some(image), None))
    })?;
    // The steps change the image one after the other, so the change of its flattened pixels
    // is at most the sum of the steps' largest changes.
    let mut total = Reduction {
        samples_in: ran.input_samples[0] as u64,
        samples_out: ran.input_samples[0] as u64,
        max_error: 0.0,
    };
    let mut lines = Vec::new();
    for (what, r) in &steps {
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
