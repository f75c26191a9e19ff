//! The crop command: a deep file over another data window (the library's `files::crop`).

use crate::args::{Failure, Parsed};
use crate::calls::{done, file_options, need_output, with_monitor};
use deepcut::files;
use std::time::Instant;

pub fn crop(p: &Parsed) -> Result<(), Failure> {
    let usage = |m: &str| Failure::Usage(format!("crop: {m} (see deepcut crop --help)"));
    if p.inputs.len() != 1 {
        return Err(usage("expected one input file"));
    }
    let window = p
        .window
        .ok_or_else(|| usage("--window XMIN,YMIN,XMAX,YMAX (or WxH+X+Y) is required"))?;
    let out = need_output(p, "crop")?;
    let t = Instant::now();
    let fo = file_options(p);
    let ran = with_monitor(&p.common, |m| {
        files::crop(&p.inputs[0], window, &out, &fo, m)
    })?;
    done(
        &p.common,
        t,
        format!(
            "cropped {} to {},{},{},{} ({} x {}, {} samples kept) into {out}",
            p.inputs[0],
            window.x_min,
            window.y_min,
            window.x_max,
            window.y_max,
            window.width(),
            window.height(),
            ran.output_samples
        ),
    )
}
