//! The file commands: info, flatten, merge, cutout, tidy, compress. Each reads deep EXR parts, calls
//! one library operation and writes deep or flat EXR files.

use crate::args::{Common, Failure, Parsed};
use crate::blocks::{self, Outputs};
use crate::output::{self, out, outln};
use crate::progress::Progress;
use crate::stats::{self, Stats};
use deepcut::exr::{
    read_deep_file_bytes, read_deep_part_bytes, read_headers, write_deep_to_vec, Compression,
    DeepImageState, DeepPart, LevelMode, PartHeader, Storage, WriteOptions,
};
use deepcut::output_file::{self, PendingFile};
use deepcut::{DeepImage, Model, Options, SampleType, ValuePolicy, Window};
use std::time::Instant;

/// Reads a whole file, refusing one larger than the library's memory limit.
fn read_file(path: &str) -> Result<Vec<u8>, Failure> {
    let io = |e: std::io::Error| Failure::Run(format!("{path}: {e}"));
    let len = std::fs::metadata(path).map_err(io)?.len();
    if len > deepcut::memory_limit() {
        return Err(Failure::Run(format!(
            "{path}: {len} bytes exceed the memory limit of {} bytes",
            deepcut::memory_limit()
        )));
    }
    std::fs::read(path).map_err(io)
}

/// Prefixes a library error with the file it concerns (unless it names it already).
pub(crate) fn in_file(path: &str) -> impl Fn(deepcut::Error) -> Failure + '_ {
    move |e| match e.message().starts_with(&format!("{path}: ")) {
        true => Failure::Run(e.message().to_string()),
        false => Failure::Run(format!("{path}: {e}")),
    }
}

/// One input: the deep image of the selected part, its header and its path.
pub(crate) struct Input {
    pub image: DeepImage,
    pub header: PartHeader,
    pub path: String,
}

/// The options to run with. `--model` reads every input under the model it names (with a
/// warning for every input recording another). Without it each input is read under the model
/// it records (exponential when it records none), and `options.model` is the model results
/// are stored in: the inputs' shared one, else exponential (mixed spans are then bounded and
/// subdivided to `--tolerance` like any re-expressed span).
pub(crate) fn options_for<'a>(
    common: &Common,
    inputs: impl IntoIterator<Item = &'a Input>,
) -> Result<Options, Failure> {
    options_from(
        common,
        inputs.into_iter().map(|i| (&i.header, i.path.as_str())),
    )
}

/// [`options_for`] from each input's header and path.
pub(crate) fn options_from<'a>(
    common: &Common,
    inputs: impl IntoIterator<Item = (&'a PartHeader, &'a str)>,
) -> Result<Options, Failure> {
    let mut options = common.options;
    let mut models: Vec<(Model, &str)> = Vec::new();
    for (header, path) in inputs {
        let m = header.volume_model;
        if let (Some(given), Some(m)) = (common.model, m) {
            if given != m {
                eprintln!(
                    "deepcut: warning: {path} records the {} volume model; using --model {}",
                    m.name(),
                    given.name()
                );
            }
        }
        models.push((m.unwrap_or_default(), path));
    }
    if let Some(given) = common.model {
        options.model = given;
        return Ok(options);
    }
    let shared = models.windows(2).all(|w| w[0].0 == w[1].0);
    options.model = match models.first() {
        Some(&(m, _)) if shared => m,
        _ => Model::Exponential,
    };
    if !shared && !common.quiet {
        let list: Vec<String> = models
            .iter()
            .map(|(m, path)| format!("{path} {}", m.name()))
            .collect();
        eprintln!(
            "deepcut: inputs record different volume models ({}): each is read under its own; \
             deep results are stored exponential within --tolerance",
            list.join(", ")
        );
    }
    Ok(options)
}

/// `image` as the command reads it: under `--model` when given, else under its own model.
pub(crate) fn under_model(common: &Common, mut image: DeepImage) -> DeepImage {
    if let Some(m) = common.model {
        image.set_volume_model(Some(m));
    }
    image
}

pub(crate) fn read_input(
    path: &str,
    common: &Common,
    progress: &Progress,
) -> Result<Input, Failure> {
    progress.stage(format!("reading {path}"));
    let bytes = read_file(path)?;
    let part = read_deep_part_bytes(&bytes, &common.part, common.options.threads)
        .map_err(in_file(path))?;
    let header = part.header().clone();
    let policy = if common.sanitise {
        ValuePolicy::Sanitise
    } else {
        ValuePolicy::Reject
    };
    let (image, report) = part.to_image_with(policy).map_err(in_file(path))?;
    let image = under_model(common, image);
    if !report.is_clean() && !common.quiet {
        eprintln!(
            "deepcut: {path}: repaired {} alpha, {} NaN colour, {} infinite colour, {} ZBack < Z",
            report.alpha_clamped,
            report.colour_nan_zeroed,
            report.colour_inf_clamped,
            report.zback_raised
        );
    }
    Ok(Input {
        image,
        header,
        path: path.to_string(),
    })
}

/// Reads every file of `paths` at once (each decoded in parallel too); the first failure in
/// `paths` order is the error.
pub(crate) fn read_inputs(
    paths: &[String],
    common: &Common,
    progress: &Progress,
) -> Result<Vec<Input>, Failure> {
    std::thread::scope(|s| {
        let reads: Vec<_> = paths
            .iter()
            .map(|p| s.spawn(move || read_input(p, common, progress)))
            .collect();
        reads.into_iter().map(joined).collect()
    })
}

/// Runs `a` and `b` at once (each may be parallel inside), returning both results: outputs
/// that do not depend on each other are written while the other is computed.
pub(crate) fn concurrently<A: Send, B: Send>(
    a: impl FnOnce() -> A + Send,
    b: impl FnOnce() -> B + Send,
) -> (A, B) {
    std::thread::scope(|s| {
        let other = s.spawn(b);
        let first = a();
        (first, joined(other))
    })
}

/// The result of a scoped thread; its panic, if any, goes on in the caller.
fn joined<T>(handle: std::thread::ScopedJoinHandle<'_, T>) -> T {
    handle
        .join()
        .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
}

/// Statistics of an in-memory image (for the state a written file may claim).
fn image_stats(image: &DeepImage) -> Stats {
    stats::compute(image.offsets(), image.float("Z"), image.float("ZBack"))
}

/// Writes a deep result, claiming in `deepImageState` only what its data show and recording
/// `model` in `deepcutVolumeModel` when it is linear (unrecorded files are read exponential).
pub(crate) fn save_deep(
    path: &str,
    image: &DeepImage,
    display: Option<Window>,
    model: Model,
    common: &Common,
    progress: &Progress,
) -> Result<(), Failure> {
    let pending = stage_deep(path, image, display, model, common, progress)?;
    pending.commit().map_err(in_file(path))
}

/// [`save_deep`] up to a flushed temporary file: the final name is replaced on commit.
fn stage_deep(
    path: &str,
    image: &DeepImage,
    display: Option<Window>,
    model: Model,
    common: &Common,
    progress: &Progress,
) -> Result<PendingFile, Failure> {
    progress.stage(format!("writing {path}"));
    let st = image_stats(image);
    let state = if st.tidy() {
        Some(DeepImageState::Tidy)
    } else if st.sorted() {
        Some(DeepImageState::Sorted)
    } else {
        Some(DeepImageState::Messy)
    };
    let options = WriteOptions {
        compression: common.compression,
        display_window: display,
        deep_image_state: state,
        volume_model: (model == Model::Linear).then_some(model),
        threads: common.options.threads,
        ..WriteOptions::default()
    };
    let bytes = write_deep_to_vec(image, &options).map_err(in_file(path))?;
    output_file::stage(path, &bytes).map_err(in_file(path))
}

pub(crate) fn need_output(p: &Parsed, cmd: &str) -> Result<String, Failure> {
    p.output.clone().ok_or_else(|| {
        Failure::Usage(format!(
            "{cmd}: -o OUT.exr is required (see deepcut {cmd} --help)"
        ))
    })
}

pub(crate) fn need_inputs(
    p: &Parsed,
    cmd: &str,
    min: usize,
    max: usize,
    what: &str,
) -> Result<(), Failure> {
    let n = p.inputs.len();
    if n < min || n > max {
        return Err(Failure::Usage(format!(
            "{cmd}: expected {what}, got {n} (see deepcut {cmd} --help)"
        )));
    }
    Ok(())
}

/// The one-line summary of a finished command, unless `--quiet`.
pub(crate) fn done(common: &Common, t: Instant, what: String) -> Result<(), Failure> {
    if common.quiet {
        return Ok(());
    }
    outln!("{what} in {:.2} s", t.elapsed().as_secs_f64())
}

/// The share of samples an approximating operation kept, in percent (100 for an empty image).
pub(crate) fn kept_percent(r: &deepcut::Reduction) -> f64 {
    if r.samples_in > 0 {
        100.0 * r.samples_out as f64 / r.samples_in as f64
    } else {
        100.0
    }
}

/// " and PATH" when `path` is given.
fn and(path: &Option<String>) -> String {
    path.as_ref()
        .map(|f| format!(" and {f}"))
        .unwrap_or_default()
}

/// " (N parts)" for a multipart run.
fn parts_note(ran: &blocks::Done) -> String {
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
    let outputs = Outputs {
        deep: None,
        model: None,
        flat: Some(&out),
    };
    let ran = blocks::run(p, &p.inputs, "flattening", outputs, |images, o, _probe| {
        Ok((None, Some(deepcut::flatten(&images[0], o)?)))
    })?;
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
    let outputs = Outputs {
        deep: Some(&out),
        model: None,
        flat: p.flat.as_deref(),
    };
    let with_flat = p.flat.is_some();
    let what = format!("merging {} images", p.inputs.len());
    let ran = blocks::run(p, &p.inputs, &what, outputs, |images, o, _probe| {
        let images: Vec<&DeepImage> = images.iter().collect();
        let (deep, flat) = concurrently(
            || deepcut::merge(&images, o),
            || {
                with_flat
                    .then(|| deepcut::merge_flat(&images, o))
                    .transpose()
            },
        );
        Ok((Some(deep?), flat?))
    })?;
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
    let paths: Vec<String> = p.inputs[..1].iter().chain(&p.by).cloned().collect();
    let outputs = Outputs {
        deep: p.deep.as_deref(),
        model: None,
        flat: Some(&out),
    };
    let with_deep = p.deep.is_some();
    let ran = blocks::run(p, &paths, "cutting out", outputs, |images, o, _probe| {
        let (input, by) = (&images[0], images[1..].iter().collect::<Vec<_>>());
        let (flat, deep) = concurrently(
            || deepcut::cutout(input, &by, o),
            || {
                with_deep
                    .then(|| deepcut::cutout_deep(input, &by, o))
                    .transpose()
            },
        );
        Ok((deep?, Some(flat?)))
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
    let outputs = Outputs {
        deep: Some(&out),
        model: None,
        flat: None,
    };
    let ran = blocks::run(p, &p.inputs, "tidying", outputs, |images, o, _probe| {
        Ok((Some(deepcut::tidy(&images[0], o)?), None))
    })?;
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
    let mut r = deepcut::Reduction::default();
    let outputs = Outputs {
        deep: Some(&out),
        model: Some(Model::Linear),
        flat: None,
    };
    blocks::run(p, &p.inputs, "compressing", outputs, |images, o, _probe| {
        let (small, block) = deepcut::compress(&images[0], tolerance, o)?;
        add_reduction(&mut r, &block);
        Ok((Some(small), None))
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

/// Adds one block's reduction to the total: samples add up, the largest error is the largest.
pub(crate) fn add_reduction(total: &mut deepcut::Reduction, block: &deepcut::Reduction) {
    total.samples_in += block.samples_in;
    total.samples_out += block.samples_out;
    total.max_error = total.max_error.max(block.max_error);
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
fn describe(index: usize, h: &PartHeader, part: Option<&DeepPart>) -> String {
    let mut s = String::new();
    let name = h
        .name
        .as_deref()
        .map(|n| format!(" {n:?}"))
        .unwrap_or_default();
    s += &format!(
        "  part {index}{name}: {}, {}\n",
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
    let Some(part) = part else {
        return s;
    };
    let float = |n: &str| {
        part.channels()
            .iter()
            .find(|c| c.name == n)
            .and_then(|c| c.data.as_float())
    };
    let st = stats::compute(part.offsets(), float("Z"), float("ZBack"));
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

/// True for a single-part file whose version field has neither the deep nor the multipart flag.
fn is_flat_file(bytes: &[u8]) -> bool {
    let magic = [0x76, 0x2f, 0x31, 0x01];
    bytes.len() >= 8 && bytes[..4] == magic && bytes[5] & 0x18 == 0
}

/// Describes a flat single-part file through the `exr` crate (deepcut reads deep data only).
fn describe_flat(path: &str, bytes: &[u8]) -> Result<String, Failure> {
    let meta = ::exr::meta::MetaData::read_from_buffered(std::io::Cursor::new(bytes), false)
        .map_err(|e| Failure::Run(format!("{path}: {e}")))?;
    let mut s = format!("{path}: {} part(s)\n", meta.headers.len());
    for (i, h) in meta.headers.iter().enumerate() {
        let storage = if h.blocks == ::exr::meta::BlockDescription::ScanLines {
            "scanlineimage"
        } else {
            "tiledimage"
        };
        let name = h
            .own_attributes
            .layer_name
            .as_ref()
            .map(|n| format!(" {:?}", n.to_string()))
            .unwrap_or_default();
        let compression = match format!("{:?}", h.compression).to_lowercase().as_str() {
            "uncompressed" => "none".to_string(),
            "zip1" => "zips".to_string(),
            "zip16" => "zip".to_string(),
            other => other.to_string(),
        };
        s += &format!("  part {i}{name}: flat {storage}, {compression}\n");
        let channels: Vec<String> = h
            .channels
            .list
            .iter()
            .map(|c| {
                let t = match c.sample_type {
                    ::exr::meta::attribute::SampleType::U32 => "uint",
                    ::exr::meta::attribute::SampleType::F16 => "half",
                    ::exr::meta::attribute::SampleType::F32 => "float",
                };
                format!("{} ({t})", c.name)
            })
            .collect();
        s += &format!("    channels: {}\n", channels.join(", "));
        let d = h.data_window();
        let w = Window::new(
            d.position.x(),
            d.position.y(),
            d.position.x() + d.size.width() as i32 - 1,
            d.position.y() + d.size.height() as i32 - 1,
        );
        s += &format!("    data window: {}\n", window_text(&w));
        s += "    no deep samples\n";
    }
    Ok(s)
}

fn info_one(path: &str, common: &Common) -> Result<String, Failure> {
    let bytes = read_file(path)?;
    if is_flat_file(&bytes) {
        return describe_flat(path, &bytes);
    }
    let headers = read_headers(&bytes).map_err(in_file(path))?;
    let threads = common.options.threads;
    let parts: Vec<DeepPart> = match &common.part {
        deepcut::exr::PartSelector::FirstDeep => {
            read_deep_file_bytes(&bytes, threads)
                .map_err(in_file(path))?
                .parts
        }
        sel => vec![read_deep_part_bytes(&bytes, sel, threads).map_err(in_file(path))?],
    };
    let mut s = format!("{path}: {} part(s)\n", headers.len());
    for (i, h) in headers.iter().enumerate() {
        let part = parts.iter().find(|p| p.index() == i);
        let selected =
            matches!(common.part, deepcut::exr::PartSelector::FirstDeep) || part.is_some();
        if selected {
            s += &describe(i, h, part);
            s += &crate::select::manifest_text(h);
        }
    }
    Ok(s)
}

pub fn info(p: &Parsed) -> Result<(), Failure> {
    need_inputs(p, "info", 1, usize::MAX, "at least one file")?;
    if let Some(counts) = &p.counts {
        if p.inputs.len() != 1 {
            return Err(Failure::Usage(
                "info: --counts maps one file (see deepcut info --help)".into(),
            ));
        }
        let t = Instant::now();
        let outputs = Outputs {
            deep: None,
            model: None,
            flat: Some(counts),
        };
        blocks::run(
            p,
            &p.inputs,
            "counting samples",
            outputs,
            |images, _, _probe| Ok((None, Some(deepcut::ops::sample_counts(&images[0])))),
        )?;
        return done(
            &p.common,
            t,
            format!("wrote the sample counts of {} to {counts}", p.inputs[0]),
        );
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
