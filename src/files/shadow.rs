//! `shadow`: a deep shadow map made from deep files (their visibility, merged), optionally
//! compressed, written as a deep file.

use super::monitor::{Monitor, Reporter};
use super::options::FileOptions;
use super::parts::{in_file, named};
use super::pipeline::Timings;
use super::stats::image_state;
use super::whole::read_all;
use crate::error::{Error, Result};
use crate::exr::{write_deep_to_vec, WriteOptions};
use crate::options::Model;
use crate::output_file;
use crate::reduction::Reduction;
use crate::shadow::ShadowMap;
use std::path::Path;
use std::time::Instant;

/// What making a shadow map did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ShadowSummary {
    /// Samples read of each input.
    pub input_samples: Vec<usize>,
    /// Samples of the merged map, before any compression.
    pub merged_samples: usize,
    /// Samples written.
    pub output_samples: usize,
    /// With a tolerance: what the compression removed and its largest error.
    pub compressed: Option<Reduction>,
    /// The time spent reading, making (and compressing) the map and writing it.
    pub timings: Timings,
}

/// Makes the deep shadow map of `inputs` (their visibility, seen from a light, merged into
/// one tidy deep image of Z, ZBack and A or AR, AG, AB) and writes it to `output`; with
/// `tolerance`, compressed to within it of its transmittance at every depth (recorded as the
/// linear model). The inputs are read whole.
pub fn shadow<P: AsRef<Path>>(
    inputs: &[P],
    tolerance: Option<f64>,
    output: impl AsRef<Path>,
    options: &FileOptions,
    monitor: &mut Monitor,
) -> Result<ShadowSummary> {
    if inputs.is_empty() {
        return Err(Error::invalid_argument("shadow: no input files"));
    }
    let output = output.as_ref();
    let out_name = output.display().to_string();
    let mut report = Reporter::new(monitor);
    let names = named(inputs);
    let started = Instant::now();
    report.stage(&format!("reading {} files", names.len()))?;
    let read = read_all(&names, options, &mut report)?;
    let reading = started.elapsed();
    let making = Instant::now();
    report.stage(&format!("making the shadow map of {} images", read.len()))?;
    let o = options.resolve(
        read.iter().map(|w| (&w.header, w.name.as_str())),
        &mut report,
    );
    let maps = read
        .iter()
        .map(|w| ShadowMap::from_image(&w.image, &o))
        .collect::<Result<Vec<_>>>()?;
    let map = match maps.as_slice() {
        [one] => one.clone(),
        many => ShadowMap::merge(&many.iter().collect::<Vec<_>>(), &o)?,
    };
    let merged_samples = map.image().total_samples();
    let (map, compressed, model) = match tolerance {
        Some(t) => {
            report.stage(&format!("compressing to {t}"))?;
            let (small, r) = map.compress(t)?;
            (small, Some(r), Model::Linear)
        }
        None => (map, None, o.model),
    };
    let composite = making.elapsed();
    let writing = Instant::now();
    report.stage(&format!("writing {out_name}"))?;
    let image = map.image();
    let write = WriteOptions {
        compression: options.compression,
        display_window: Some(read[0].header.display_window),
        deep_image_state: options.record_state.then(|| image_state(image)),
        volume_model: (model == Model::Linear).then_some(model),
        threads: options.options.threads,
        ..WriteOptions::default()
    };
    let bytes = write_deep_to_vec(image, &write).map_err(in_file(&out_name))?;
    let pending = output_file::stage(output, &bytes).map_err(in_file(&out_name))?;
    report.check()?;
    pending.commit().map_err(in_file(&out_name))?;
    Ok(ShadowSummary {
        input_samples: read.iter().map(|w| w.image.total_samples()).collect(),
        merged_samples,
        output_samples: image.total_samples(),
        compressed,
        timings: Timings {
            read: reading,
            composite,
            write: writing.elapsed(),
        },
    })
}
