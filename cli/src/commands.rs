//! The file commands info, flatten, merge, cutout, tidy, compress: each checks its command
//! line, calls one of the library's file operations and prints a summary.

use crate::args::{Common, Failure, Parsed};
use crate::calls::{
    done, file_options, kept_percent, need_inputs, need_output, outputs, with_monitor,
};
use crate::output::{self, out};
use crate::progress::Progress;
use deepcut::exr::{Compression, DeepImageState, FlatHeader, LevelMode, PartHeader, Storage};
use deepcut::files::{self, FileDescription, PartDescription, Summary};
use deepcut::{SampleType, Window};
use std::time::Instant;

/// " and PATH" when `path` is given.
fn and(path: &Option<String>) -> String {
    path.as_ref()
        .map(|f| format!(" and {f}"))
        .unwrap_or_default()
}

/// " (N parts)" for a multipart run.
fn parts_note(ran: &Summary) -> String {
    if ran.parts > 1 {
        format!(" ({} parts)", ran.parts)
    } else {
        String::new()
    }
}

pub fn flatten(p: &Parsed) -> Result<(), Failure> {
    need_inputs(p, "flatten", 1, 1, "one input file")?;
    let out = need_output(p, "flatten")?;
    let t = Instant::now();
    let fo = file_options(p);
    let ran = with_monitor(&p.common, |m| files::flatten(&p.inputs[0], &out, &fo, m))?;
    done(
        &p.common,
        t,
        format!(
            "flattened {} samples into {out}{}",
            ran.input_samples[0],
            parts_note(&ran)
        ),
    )
}

pub fn merge(p: &Parsed) -> Result<(), Failure> {
    need_inputs(p, "merge", 2, usize::MAX, "at least two input files")?;
    let out = need_output(p, "merge")?;
    let t = Instant::now();
    let fo = file_options(p);
    let outputs = outputs(Some(&out), p.flat.as_ref());
    let ran = with_monitor(&p.common, |m| files::merge(&p.inputs, &outputs, &fo, m))?;
    let total: usize = ran.input_samples.iter().sum();
    done(
        &p.common,
        t,
        format!(
            "merged {} images ({total} samples) into {out} ({} samples){}{}",
            p.inputs.len(),
            ran.output_samples,
            and(&p.flat),
            parts_note(&ran)
        ),
    )
}

pub fn cutout(p: &Parsed) -> Result<(), Failure> {
    need_inputs(p, "cutout", 1, 1, "one input file")?;
    if p.by.is_empty() {
        return Err(Failure::Usage(
            "cutout: at least one --by HOLDOUT is required (see deepcut cutout --help)".into(),
        ));
    }
    let out = need_output(p, "cutout")?;
    let t = Instant::now();
    let fo = file_options(p);
    let outputs = outputs(p.deep.as_ref(), Some(&out));
    let ran = with_monitor(&p.common, |m| {
        files::cutout(&p.inputs[0], &p.by, &outputs, &fo, m)
    })?;
    done(
        &p.common,
        t,
        format!(
            "cut {} out by {} holdout(s) into {out}{}{}",
            p.inputs[0],
            p.by.len(),
            and(&p.deep),
            parts_note(&ran)
        ),
    )
}

pub fn tidy(p: &Parsed) -> Result<(), Failure> {
    need_inputs(p, "tidy", 1, 1, "one input file")?;
    let out = need_output(p, "tidy")?;
    let t = Instant::now();
    let fo = file_options(p);
    let ran = with_monitor(&p.common, |m| files::tidy(&p.inputs[0], &out, &fo, m))?;
    done(
        &p.common,
        t,
        format!(
            "tidied {} samples into {out} ({} samples){}",
            ran.input_samples[0],
            ran.output_samples,
            parts_note(&ran)
        ),
    )
}

pub fn compress(p: &Parsed) -> Result<(), Failure> {
    need_inputs(p, "compress", 1, 1, "one input file")?;
    let out = need_output(p, "compress")?;
    let tolerance = p.tolerance.ok_or_else(|| {
        Failure::Usage("compress: --tolerance T is required (see deepcut compress --help)".into())
    })?;
    let t = Instant::now();
    let fo = file_options(p);
    let (_, r) = with_monitor(&p.common, |m| {
        files::compress(&p.inputs[0], tolerance, &out, &fo, m)
    })?;
    let kept = kept_percent(&r);
    done(
        &p.common,
        t,
        format!(
            "compressed {} samples into {out}: {} samples ({kept:.1}% kept), max error {:.3e} \
             (tolerance {tolerance:e}); {out} records --model linear",
            r.samples_in, r.samples_out, r.max_error
        ),
    )
}

pub fn counts(p: &Parsed, counts: &str) -> Result<(), Failure> {
    if p.inputs.len() != 1 {
        return Err(Failure::Usage(
            "info: --counts maps one file (see deepcut info --help)".into(),
        ));
    }
    let t = Instant::now();
    let fo = file_options(p);
    with_monitor(&p.common, |m| files::counts(&p.inputs[0], counts, &fo, m))?;
    done(
        &p.common,
        t,
        format!("wrote the sample counts of {} to {counts}", p.inputs[0]),
    )
}

fn type_name(t: SampleType) -> &'static str {
    match t {
        SampleType::Uint => "uint",
        SampleType::Half => "half",
        SampleType::Float => "float",
    }
}

fn compression_name(c: Compression) -> &'static str {
    match c {
        Compression::None => "none",
        Compression::Rle => "rle",
        Compression::Zips => "zips",
    }
}

fn storage_name(s: &Storage) -> String {
    match s {
        Storage::DeepScanline => "deepscanline".into(),
        Storage::DeepTiled(t) => {
            let levels = match t.levels {
                LevelMode::One => "",
                LevelMode::Mip => ", mipmap (level 0 read)",
                LevelMode::Rip => ", ripmap (level 0 read)",
            };
            format!("deeptile {}x{}{levels}", t.x_size, t.y_size)
        }
        Storage::Flat => "flat".into(),
    }
}

fn window_text(w: &Window) -> String {
    format!(
        "({}, {}) - ({}, {}), {} x {}",
        w.x_min,
        w.y_min,
        w.x_max,
        w.y_max,
        w.width(),
        w.height()
    )
}

/// Describes one part; the statistics only for deep parts that were decoded.
fn describe(d: &PartDescription) -> String {
    let h: &PartHeader = &d.header;
    let mut s = String::new();
    let name = h
        .name
        .as_deref()
        .map(|n| format!(" {n:?}"))
        .unwrap_or_default();
    s += &format!(
        "  part {}{name}: {}, {}\n",
        d.index,
        storage_name(&h.storage),
        compression_name(h.compression)
    );
    let channels: Vec<String> = h
        .channels
        .iter()
        .map(|c| format!("{} ({})", c.name, type_name(c.sample_type)))
        .collect();
    s += &format!("    channels: {}\n", channels.join(", "));
    s += &format!("    data window: {}\n", window_text(&h.data_window));
    if h.display_window != h.data_window {
        s += &format!("    display window: {}\n", window_text(&h.display_window));
    }
    if let Some(m) = h.volume_model {
        s += &format!("    volume model: {} (deepcutVolumeModel)\n", m.name());
    }
    let state = match h.deep_image_state {
        Some(DeepImageState::Messy) => "messy",
        Some(DeepImageState::Sorted) => "sorted",
        Some(DeepImageState::NonOverlapping) => "non-overlapping",
        Some(DeepImageState::Tidy) => "tidy",
        None => "absent",
    };
    let Some(st) = &d.stats else {
        return s;
    };
    s += &format!(
        "    samples: {} total, max {} per pixel, mean {:.3} per pixel over {} pixels\n",
        st.total,
        st.max,
        st.mean(),
        st.pixels
    );
    let share = if st.total == 0 {
        0.0
    } else {
        100.0 * st.volumes as f64 / st.total as f64
    };
    s += &format!(
        "    volume samples (ZBack > Z): {} ({share:.2}%)\n",
        st.volumes
    );
    if st.has_depth {
        let verdict = if st.tidy() { "yes" } else { "no" };
        s += &format!(
            "    tidy: {verdict} ({} pixels unsorted, {} overlapping, {} with coincident Z); deepImageState: {state}\n",
            st.unsorted, st.overlapping, st.coincident
        );
    } else {
        s += &format!("    tidy: unknown (no Z channel); deepImageState: {state}\n");
    }
    s
}

/// Describes a flat file's parts (deepcut reads their pixels, not their samples).
fn describe_flat(path: &str, headers: &[FlatHeader]) -> String {
    let mut s = format!("{path}: {} part(s)\n", headers.len());
    for (i, h) in headers.iter().enumerate() {
        let storage = if h.tiled {
            "tiledimage"
        } else {
            "scanlineimage"
        };
        let name = h
            .name
            .as_ref()
            .map(|n| format!(" {n:?}"))
            .unwrap_or_default();
        s += &format!("  part {i}{name}: flat {storage}, {}\n", h.compression);
        let channels: Vec<String> = h
            .channels
            .iter()
            .map(|(n, t)| format!("{n} ({})", type_name(*t)))
            .collect();
        s += &format!("    channels: {}\n", channels.join(", "));
        s += &format!("    data window: {}\n", window_text(&h.data_window));
        s += "    no deep samples\n";
    }
    s
}

fn info_one(path: &str, common: &Common) -> Result<String, Failure> {
    let run = |e: deepcut::Error| Failure::Run(e.message().to_string());
    match files::describe(path, &common.part, common.options.threads).map_err(run)? {
        FileDescription::Flat(headers) => Ok(describe_flat(path, &headers)),
        FileDescription::Deep { parts, described } => {
            let mut s = format!("{path}: {parts} part(s)\n");
            for d in &described {
                s += &describe(d);
                s += &crate::manifests::manifest_text(&d.header);
            }
            Ok(s)
        }
    }
}

pub fn info(p: &Parsed) -> Result<(), Failure> {
    need_inputs(p, "info", 1, usize::MAX, "at least one file")?;
    if let Some(c) = &p.counts {
        return counts(p, c);
    }
    let progress = Progress::new(p.common.quiet);
    let mut failed = None;
    for path in &p.inputs {
        // Printing is all `info` does: with the reader gone, the other files need no reading.
        if output::closed() {
            break;
        }
        progress.stage(format!("reading {path}"));
        match info_one(path, &p.common) {
            Ok(s) => out!("{s}")?,
            Err(Failure::Run(m) | Failure::Usage(m)) => {
                eprintln!("deepcut: {}", m.replace('\n', "; "));
                failed = Some(m);
            }
        }
    }
    drop(progress);
    match failed {
        // Already reported per file; the caller only needs the exit status.
        Some(_) => Err(Failure::Run(String::new())),
        None => Ok(()),
    }
}
