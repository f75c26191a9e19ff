//! The crop command: a deep file over another data window (library `ops::crop`), streamed
//! block by block of the new window's rows as the other file commands are.

use crate::args::{Failure, Parsed};
use crate::blocks::{self, Outputs};
use crate::commands::{done, need_output};
use deepcut::Window;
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
    let outputs = Outputs {
        deep: Some(&out),
        model: None,
        flat: None,
    };
    // Each block holds rows of `window` over the input's columns: its share of the crop.
    let ran = blocks::run_over(
        p,
        &p.inputs,
        "cropping",
        outputs,
        Some(window),
        |images, _, _| {
            let rows = images[0].window();
            let block = Window::new(window.x_min, rows.y_min, window.x_max, rows.y_max);
            Ok((Some(deepcut::ops::crop(&images[0], block)?), None))
        },
    )?;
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
