//! The shadow commands: make a deep shadow map from deep images (their visibility, merged),
//! and look one up at a pixel and depth.

use crate::args::{Failure, Parsed};
use crate::commands::{
    done, need_inputs, need_output, options_for, read_input, read_inputs, save_deep,
};
use crate::output::outln;
use crate::progress::Progress;
use deepcut::shadow::ShadowMap;
use deepcut::Model;
use std::time::Instant;

pub fn shadow(p: &Parsed) -> Result<(), Failure> {
    need_inputs(p, "shadow", 1, usize::MAX, "at least one input file")?;
    let out = need_output(p, "shadow")?;
    let t = Instant::now();
    let progress = Progress::new(p.common.quiet);
    let inputs = read_inputs(&p.inputs, &p.common, &progress)?;
    progress.stage(format!("making the shadow map of {} images", inputs.len()));
    let o = &options_for(&p.common, &inputs)?;
    let maps = inputs
        .iter()
        .map(|i| ShadowMap::from_image(&i.image, o))
        .collect::<deepcut::Result<Vec<_>>>()?;
    let map = match maps.as_slice() {
        [one] => one.clone(),
        many => ShadowMap::merge(&many.iter().collect::<Vec<_>>(), o)?,
    };
    let merged = map.image().total_samples();
    let (map, note, model) = match p.tolerance {
        Some(t) => {
            progress.stage(format!("compressing to {t}"));
            let (small, r) = map.compress(t)?;
            let note = format!(
                ", compressed from {merged} to {} samples within {:.3e} (recorded as --model linear)",
                r.samples_out, r.max_error
            );
            (small, note, Model::Linear)
        }
        None => (map, String::new(), o.model),
    };
    let display = Some(inputs[0].header.display_window);
    save_deep(&out, map.image(), display, model, &p.common, &progress)?;
    drop(progress);
    let total: usize = inputs.iter().map(|i| i.image.total_samples()).sum();
    done(
        &p.common,
        t,
        format!(
            "shadow map of {} images ({total} samples) into {out} ({} samples){note}",
            inputs.len(),
            map.image().total_samples()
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
    let progress = Progress::new(true);
    let input = read_input(&p.inputs[0], &p.common, &progress)?;
    let o = options_for(&p.common, [&input])?;
    let map = ShadowMap::from_visibility(input.image, &o)?;
    let [r, g, b] = map.transmittance(x, y, z)?;
    outln!("{r} {g} {b}")
}
