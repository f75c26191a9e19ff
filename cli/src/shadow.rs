//! The shadow commands: make a deep shadow map from deep files (the library's
//! `files::shadow`), and look one up at a pixel and depth.

use crate::args::{self, Failure};
use crate::calls::{done, need_inputs, stages, with_monitor};
use crate::groups::{
    file_options, DeepCompression, DeepOutput, ModelOnly, Reading, Report, Shot, Subpixels, Volumes,
};
use crate::output::outln;
use crate::paths::InFile;
use clap::{Args, ValueHint};
use deepcut::files;
use deepcut::shadow::ShadowMap;
use std::time::Instant;

/// Makes a deep shadow map: the visibility of the inputs (seen from a light), merged into one
/// tidy deep image of Z, ZBack and A (or AR, AG, AB).
///
/// --tolerance T compresses it to within T of its transmittance at every depth (the result is
/// read with --model linear). A linear map records its model in the file
/// (deepcutVolumeModel), so lookup needs no --model for it.
#[derive(Args, Clone, Debug)]
pub struct Shadow {
    /// The deep images seen from the light
    #[arg(value_name = "IN.exr", required = true, value_hint = ValueHint::FilePath)]
    pub inputs: Vec<InFile>,
    #[command(flatten)]
    pub out: DeepOutput,
    /// Compress the map to within T of its transmittance at every depth [default: not
    /// compressed]
    #[arg(long, value_name = "T", value_parser = args::positive)]
    pub tolerance: Option<f64>,
    /// Compression of the map [default: zips]
    #[arg(long, value_enum, value_name = "NAME")]
    pub compression: Option<DeepCompression>,
    #[command(flatten)]
    pub volumes: Volumes,
    #[command(flatten)]
    pub subpixels: Subpixels,
    #[command(flatten)]
    pub reading: Reading,
    #[command(flatten)]
    pub report: Report,
    #[command(flatten)]
    pub shot: Shot,
}

pub fn shadow(a: &Shadow) -> Result<(), Failure> {
    let out = &a.out.output;
    let t = Instant::now();
    let mut fo = file_options(&[&a.volumes, &a.subpixels, &a.reading]);
    if let Some(c) = a.compression {
        fo.compression = c.into();
    }
    let r = with_monitor(a.report.quiet, |m| {
        files::shadow(&a.inputs, a.tolerance, out, &fo, m)
    })?;
    let note = match &r.compressed {
        Some(c) => format!(
            ", compressed from {} to {} samples within {:.3e} (recorded as --model linear)",
            r.merged_samples, c.samples_out, c.max_error
        ),
        None => String::new(),
    };
    let total: usize = r.input_samples.iter().sum();
    let what = format!(
        "shadow map of {} images ({total} samples) into {out} ({} samples){note}",
        a.inputs.len(),
        r.output_samples
    );
    done(&a.report, t, what)?;
    stages(&a.report, t, &r.timings, total)
}

/// Prints the transmittance R G B of a deep shadow map at pixel (X, Y) and depth Z (points
/// at Z count; 1 outside the map). Put -- before negative numbers.
#[derive(Args, Clone, Debug)]
pub struct Lookup {
    /// The shadow map, then X Y Z
    #[arg(value_name = "SHADOW.exr X Y Z", required = true, num_args = 1..)]
    pub inputs: Vec<String>,
    #[command(flatten)]
    pub model: ModelOnly,
    #[command(flatten)]
    pub subpixels: Subpixels,
    #[command(flatten)]
    pub reading: Reading,
    /// No progress
    #[arg(short, long)]
    pub quiet: bool,
}

pub fn lookup(a: &Lookup) -> Result<(), Failure> {
    need_inputs(&a.inputs, "lookup", 4, 4, "SHADOW.exr X Y Z")?;
    let usage = |m: String| args::usage("lookup", m);
    let x: i32 = a.inputs[1]
        .parse()
        .map_err(|_| usage(format!("X {:?} is not a pixel column", a.inputs[1])))?;
    let y: i32 = a.inputs[2]
        .parse()
        .map_err(|_| usage(format!("Y {:?} is not a pixel row", a.inputs[2])))?;
    let z: f32 = a.inputs[3]
        .parse()
        .map_err(|_| usage(format!("Z {:?} is not a depth", a.inputs[3])))?;
    let fo = file_options(&[&a.model, &a.subpixels, &a.reading]);
    let input = a.inputs[0].as_str();
    let (image, header) = with_monitor(a.quiet, |m| files::read_image(input, &fo, m))?;
    let o = with_monitor(a.quiet, |m| Ok(fo.options_for([(&header, input)], m)))?;
    let map = ShadowMap::from_visibility(image, &o)?;
    let [r, g, b] = map.transmittance(x, y, z)?;
    outln!("{r} {g} {b}")
}
