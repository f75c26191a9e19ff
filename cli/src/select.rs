//! The select, slice, recolour and resize commands, each a call of the library's file
//! operations.

use crate::args::{Failure, Parsed};
use crate::calls::{done, file_options, need_output, outputs, with_monitor};
use deepcut::files::{self, ResizeTo, Selection};
use std::time::Instant;

pub fn select(p: &Parsed) -> Result<(), Failure> {
    let usage = |m: &str| Failure::Usage(format!("select: {m} (see deepcut select --help)"));
    if p.inputs.len() != 1 {
        return Err(usage("expected one input file"));
    }
    if p.ids.is_empty() && p.names.is_empty() {
        return Err(usage("give the objects with --id or --name"));
    }
    let out = need_output(p, "select")?;
    let t = Instant::now();
    let input = &p.inputs[0];
    let selection = Selection {
        ids: p.ids.clone(),
        names: p.names.clone(),
        channel: p.id_channel.clone(),
    };
    let fo = file_options(p);
    let outputs = outputs(p.deep.as_ref(), Some(&out));
    let ran = with_monitor(&p.common, |m| {
        files::select(input, &selection, &p.by, &outputs, &fo, m)
    })?;
    let what = if ran.named > 0 {
        format!(" ({} named in the manifest)", ran.named)
    } else {
        String::new()
    };
    done(
        &p.common,
        t,
        format!("selected by {}{what} from {input} into {out}", ran.channel),
    )
}

pub fn slice(p: &Parsed) -> Result<(), Failure> {
    if p.inputs.len() != 1 {
        return Err(Failure::Usage(
            "slice: expected one input file (see deepcut slice --help)".into(),
        ));
    }
    let out = need_output(p, "slice")?;
    let (near, far) = (
        p.near.unwrap_or(f32::NEG_INFINITY),
        p.far.unwrap_or(f32::INFINITY),
    );
    if near >= far {
        return Err(Failure::Usage(format!(
            "slice: --near {near} must be below --far {far} (see deepcut slice --help)"
        )));
    }
    let t = Instant::now();
    let fo = file_options(p);
    let outputs = outputs(Some(&out), p.flat.as_ref());
    let ran = with_monitor(&p.common, |m| {
        files::slice(&p.inputs[0], near, far, &outputs, &fo, m)
    })?;
    done(
        &p.common,
        t,
        format!(
            "kept {} of {} samples in [{near}, {far}) into {out}",
            ran.output_samples, ran.input_samples[0]
        ),
    )
}

pub fn recolour(p: &Parsed) -> Result<(), Failure> {
    if p.inputs.len() != 1 {
        return Err(Failure::Usage(
            "recolour: expected one deep input file (see deepcut recolour --help)".into(),
        ));
    }
    let from = p.from.as_ref().ok_or_else(|| {
        Failure::Usage("recolour: --from FLAT.exr is required (see deepcut recolour --help)".into())
    })?;
    let out = need_output(p, "recolour")?;
    let t = Instant::now();
    let fo = file_options(p);
    let ran = with_monitor(&p.common, |m| {
        files::recolour(&p.inputs[0], from, p.match_alpha, &out, &fo, m)
    })?;
    done(
        &p.common,
        t,
        format!(
            "recoloured {} from {from} into {out}{}",
            p.inputs[0],
            if ran.unmatched > 0 {
                format!(" ({} pixels could not be matched)", ran.unmatched)
            } else {
                String::new()
            }
        ),
    )
}

pub fn resize(p: &Parsed) -> Result<(), Failure> {
    if p.inputs.len() != 1 {
        return Err(Failure::Usage(
            "resize: expected one input file (see deepcut resize --help)".into(),
        ));
    }
    let out = need_output(p, "resize")?;
    let t = Instant::now();
    let input = &p.inputs[0];
    let to = match (p.width, p.height, p.scale) {
        (Some(a), Some(b), None) => ResizeTo::Size(a, b),
        (None, None, Some(s)) => ResizeTo::Scale(s),
        _ => {
            return Err(Failure::Usage(
                "resize: give --width and --height, or --scale (see deepcut resize --help)".into(),
            ))
        }
    };
    let filter = p.filter.unwrap_or(deepcut::ops::Filter::Triangle);
    let fo = file_options(p);
    let r = with_monitor(&p.common, |m| {
        files::resize(input, to, filter, p.tolerance, &out, &fo, m)
    })?;
    let compressed = match r.compressed {
        Some((before, error)) => {
            format!(", compressed from {before} within {error:.3e} (recorded as the linear model)")
        }
        None => String::new(),
    };
    if filter.has_negative_lobes() && !p.common.quiet {
        crate::output::outln!(
            "negative lobes clamped: max error {:.3e} (flattened, against the true filter)",
            r.clamp_error
        )?;
    }
    let ((w, h, n), (width, height, m)) = (r.input, r.output);
    done(
        &p.common,
        t,
        format!(
            "resized {input} ({w} x {h}, {n} samples) to {width} x {height} ({m} samples{compressed}) into {out}"
        ),
    )
}
