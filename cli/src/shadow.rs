//! The shadow commands: make a deep shadow map from deep files (the library's
//! `files::shadow`), and look one up at a pixel and depth.

use crate::args::{Failure, Parsed};
use crate::calls::{common_options, done, need_inputs, need_output, with_monitor};
use crate::output::outln;
use deepcut::files;
use deepcut::shadow::ShadowMap;
use std::time::Instant;

pub fn shadow(p: &Parsed) -> Result<(), Failure> {
    need_inputs(p, "shadow", 1, usize::MAX, "at least one input file")?;
    let out = need_output(p, "shadow")?;
    let t = Instant::now();
    let fo = common_options(&p.common);
    let r = with_monitor(&p.common, |m| {
        files::shadow(&p.inputs, p.tolerance, &out, &fo, m)
    })?;
    let note = match &r.compressed {
        Some(c) => format!(
            ", compressed from {} to {} samples within {:.3e} (recorded as --model linear)",
            r.merged_samples, c.samples_out, c.max_error
        ),
        None => String::new(),
    };
    let total: usize = r.input_samples.iter().sum();
    done(
        &p.common,
        t,
        format!(
            "shadow map of {} images ({total} samples) into {out} ({} samples){note}",
            p.inputs.len(),
            r.output_samples
        ),
    )
}

pub fn lookup(p: &Parsed) -> Result<(), Failure> {
    need_inputs(p, "lookup", 4, 4, "SHADOW.exr X Y Z")?;
    let usage = |m: String| Failure::Usage(format!("lookup: {m} (see deepcut lookup --help)"));
    let x: i32 = p.inputs[1]
        .parse()
        .map_err(|_| usage(format!("X {:?} is not a pixel column", p.inputs[1])))?;
    let y: i32 = p.inputs[2]
        .parse()
        .map_err(|_| usage(format!("Y {:?} is not a pixel row", p.inputs[2])))?;
    let z: f32 = p.inputs[3]
        .parse()
        .map_err(|_| usage(format!("Z {:?} is not a depth", p.inputs[3])))?;
    let fo = common_options(&p.common);
    let input = p.inputs[0].as_str();
    let (image, header) = with_monitor(&p.common, |m| files::read_image(input, &fo, m))?;
    let o = with_monitor(&p.common, |m| Ok(fo.options_for([(&header, input)], m)))?;
    let map = ShadowMap::from_visibility(image, &o)?;
    let [r, g, b] = map.transmittance(x, y, z)?;
    outln!("{r} {g} {b}")
}
