//! The block pipeline every streamed file call runs: inputs opened, each output part laid out
//! from an empty block, then every block of rows read (all inputs at once), handed to the
//! operation and appended to the outputs, and the outputs renamed into place together.

use super::flat_result::Flat;
use super::monitor::Reporter;
use super::options::{FileOptions, Layout};
use super::parts::{self, in_file, Named, Source};
use super::stats;
use crate::error::{Error, ErrorKind, Result};
use crate::exr::{
    plan_costed_blocks, read_block, Carried, ChannelInfo, DeepImageState, DeepPartSpec, DeepReader,
    DeepWriter, FlatPartSpec, FlatType, FlatWriteOptions, FlatWriter, PartHeader, Storage,
    WriteOptions, DEFAULT_BLOCK_BYTES,
};
use crate::flat::FlatImage;
use crate::image::DeepImage;
use crate::options::{Model, Options};
use crate::output_file::PendingFile;
use crate::png_out::{is_png, PngWriter};
use crate::validate::Report;
use crate::window::Window;
use crate::SampleType;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The files a call writes: a deep file, a flat file, or both.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Outputs {
    /// The deep output.
    pub deep: Option<PathBuf>,
    /// The flat output.
    pub flat: Option<PathBuf>,
}

impl Outputs {
    /// A deep output only.
    pub fn deep(path: impl AsRef<Path>) -> Outputs {
        Outputs {
            deep: Some(path.as_ref().to_path_buf()),
            flat: None,
        }
    }

    /// A flat output only.
    pub fn flat(path: impl AsRef<Path>) -> Outputs {
        Outputs {
            deep: None,
            flat: Some(path.as_ref().to_path_buf()),
        }
    }

    /// These outputs and a deep one.
    pub fn with_deep(mut self, path: impl AsRef<Path>) -> Outputs {
        self.deep = Some(path.as_ref().to_path_buf());
        self
    }

    /// These outputs and a flat one.
    pub fn with_flat(mut self, path: impl AsRef<Path>) -> Outputs {
        self.flat = Some(path.as_ref().to_path_buf());
        self
    }
}

/// What a finished file call did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Summary {
    /// Samples read of each input (every part).
    pub input_samples: Vec<usize>,
    /// Samples written to the deep output (every part; 0 without one).
    pub output_samples: usize,
    /// Parts processed (1, or the deep parts of a multipart first input).
    pub parts: usize,
    /// Values repaired under [`ValuePolicy::Sanitise`](crate::ValuePolicy), per input.
    pub repaired: Vec<Report>,
    /// The time spent reading, compositing and writing.
    pub timings: Timings,
}

/// Where a file call's time went: reading and decoding the inputs, the operation itself,
/// encoding and writing the outputs (wall times; a block's reading overlaps neither).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Timings {
    /// Opening, reading and decoding the inputs.
    pub read: Duration,
    /// The operation, with the making of a deep result made where it is written (merge and
    /// cutout), which `write` counts too.
    pub composite: Duration,
    /// Encoding, writing and renaming the outputs, with the compositing of a flat output
    /// made as it is encoded (flatten, merge, cutout) and the deep result made beside it.
    pub write: Duration,
}

/// What one block of inputs gives: a deep result, a flat result, or both.
pub(crate) type Results<'a> = (Option<Deep<'a>>, Option<Flat<'a>>);

/// A block's deep result: made by the operation, or made where it is written, while the flat
/// output composites and encodes beside it (their threads fill each other's idle time, and
/// the flat result is never a whole image).
#[allow(clippy::large_enum_variant)] // one a block, moved once: boxing the image buys nothing
pub(crate) enum Deep<'a> {
    /// Made by the operation.
    Image(DeepImage),
    /// To be made where it is written.
    Later(Box<dyn FnOnce() -> Result<DeepImage> + Send + 'a>),
}

impl Deep<'_> {
    /// The result as an image.
    fn made(self) -> Result<DeepImage> {
        match self {
            Deep::Image(image) => Ok(image),
            Deep::Later(make) => make(),
        }
    }
}

/// The outputs of a run: the deep and flat paths, and the model the deep one records
/// (`None`: the one the inputs call for).
pub(crate) struct Targets<'a> {
    pub deep: Option<&'a Path>,
    pub model: Option<Model>,
    pub flat: Option<&'a Path>,
    /// Called once every block is done and before any output replaces its file: an error
    /// leaves them all untouched (what the blocks showed refutes the call).
    pub verify: Option<&'a dyn Fn() -> Result<()>>,
    /// The outputs' windows are the inputs' moved by this many pixels (a translation: each
    /// block's results are its rows moved so).
    pub shift: (i32, i32),
}

impl<'a> Targets<'a> {
    pub fn of(outputs: &'a Outputs) -> Targets<'a> {
        Targets {
            deep: outputs.deep.as_deref(),
            model: None,
            flat: outputs.flat.as_deref(),
            verify: None,
            shift: (0, 0),
        }
    }
}

/// Runs `op` over every block of every part of `inputs` (the first the element, the others as
/// the call takes them), writing what it returns to `targets`, over `window` when given (each
/// block's inputs then span its rows of `window`, over their own columns), else over the union
/// of the inputs' windows. `op` gets the options the inputs call for, and `true` for the empty
/// block that finds each part's output channels (nothing it counts there is real).
pub(crate) fn run(
    inputs: &[Named],
    what: &str,
    targets: Targets,
    window: Option<Window>,
    fo: &FileOptions,
    report: &mut Reporter,
    mut op: impl for<'i> FnMut(&'i [DeepImage], &Options, bool) -> Result<Results<'i>>,
) -> Result<Summary> {
    let result_window = |sources: &[Source]| window.unwrap_or_else(|| union(sources));
    let started = Instant::now();
    let plan = parts::part_plan(inputs, &fo.part)?;
    let mut parts: Vec<Vec<Source>> = Vec::with_capacity(plan.len());
    for selectors in &plan {
        parts.push(parts::open(inputs, selectors, fo.options.threads)?);
    }
    let all = parts
        .iter()
        .flatten()
        .map(|s| (s.header(), s.name.as_str()));
    let o = fo.resolve(all, report);
    let multipart = parts.len() > 1;
    let deep_name = targets.deep.map(|p| p.display().to_string());
    let flat_name = targets.flat.map(|p| p.display().to_string());
    let deep_name = deep_name.as_deref().unwrap_or_default();
    let flat_name = flat_name.as_deref().unwrap_or_default();
    // Each part's outputs are named by the first input's part, and laid out as it is.
    let mut deep_specs = Vec::new();
    let mut flat_specs = Vec::new();
    for sources in parts.iter_mut() {
        let window = result_window(sources);
        let out_window = moved(window, targets.shift)?;
        let first = sources[0].header().clone();
        // An empty block (below the window) gives the results' channels and nothing else. It
        // is read and composited on one thread: the job's pool starts once its blocks are
        // planned, within the memory left for its threads (see `within_memory`).
        let below = window.y_max.saturating_add(1)..window.y_max.saturating_add(2);
        let probe = sources
            .iter_mut()
            .map(|s| {
                let r = read_block(&mut s.reader, below.clone(), fo.values, 1);
                r.map(|(img, _)| img).map_err(in_file(&s.name))
            })
            .collect::<Result<Vec<_>>>()?;
        let one = Options { threads: 1, ..o };
        let (deep, flat) = op(&probe, &one, true)?;
        let deep = deep.map(Deep::made).transpose()?;
        let flat = flat.map(Flat::image).transpose()?;
        if let (Some(_), Some(d)) = (targets.deep, &deep) {
            let model = targets.model.unwrap_or(o.model);
            deep_specs.push(deep_spec(out_window, &first, d, model, fo));
        }
        if let (Some(_), Some(f)) = (targets.flat, &flat) {
            let inputs: Vec<&DeepImage> = probe.iter().collect();
            flat_specs.push(flat_spec(out_window, &first, f, &inputs, fo));
        }
        report.total += window.height() as u64;
    }
    let mut read = started.elapsed();
    let (mut composite, mut write) = (Duration::ZERO, Duration::ZERO);
    let opened = Instant::now();
    let mut deep = match targets.deep {
        Some(path) if multipart => Some(DeepWriter::create_multipart(path, &deep_specs)),
        Some(path) => {
            let s = &deep_specs[0];
            Some(DeepWriter::create(path, s.window, &s.channels, &s.options))
        }
        None => None,
    }
    .transpose()
    .map_err(in_file(deep_name))?;
    let mut flat = targets
        .flat
        .map(|path| FlatSink::create(path, &flat_specs, fo))
        .transpose()
        .map_err(in_file(flat_name))?;
    write += opened.elapsed();
    let mut output_samples = 0;
    let n_parts = parts.len();
    for (k, sources) in parts.iter_mut().enumerate() {
        let window = result_window(sources);
        let label = match (multipart, sources[0].header().name.as_deref()) {
            (true, Some(name)) => format!("{what} ({name})"),
            _ => what.to_string(),
        };
        let mut state = DeepImageState::Tidy;
        each_block(sources, window, fo, report, &label, &mut read, |images| {
            let t = Instant::now();
            let (d, f) = op(images, &o, false)?;
            let spent = t.elapsed();
            crate::profile::add(crate::profile::Stage::Composite, spent, 0);
            composite += spent;
            let t = Instant::now();
            let mut made = Duration::ZERO;
            // The two outputs encode and write side by side.
            let (wrote_deep, wrote_flat) = concurrently(
                fo.options.threads,
                || match (deep.as_mut(), d) {
                    (Some(w), Some(d)) => {
                        let t = Instant::now();
                        let d = d.made()?;
                        made = t.elapsed();
                        crate::profile::add(crate::profile::Stage::Composite, made, 0);
                        state = stats::both(state, stats::image_state(&d));
                        output_samples += d.total_samples();
                        w.write_part_rows(k, &d).map_err(in_file(deep_name))
                    }
                    _ => Ok(()),
                },
                || match (flat.as_mut(), f) {
                    (Some(w), Some(f)) => w
                        .write_part(k, f, fo.empty_depth)
                        .map_err(in_file(flat_name)),
                    _ => Ok(()),
                },
            );
            wrote_deep?;
            wrote_flat?;
            composite += made;
            write += t.elapsed();
            Ok(())
        })?;
        if let (Some(w), true) = (deep.as_mut(), fo.record_state) {
            w.set_part_state(k, state).map_err(in_file(deep_name))?;
        }
    }
    // Every row is written: the last report, and the last chance to stop.
    report.done = report.total;
    report.stage(&format!("{what}: finishing the outputs"))?;
    let finishing = Instant::now();
    let mut staged = Vec::new();
    if let Some(w) = deep {
        staged.push(w.finish().map_err(in_file(deep_name))?);
    }
    if let Some(w) = flat {
        staged.push(w.finish().map_err(in_file(flat_name))?);
    }
    report.check()?;
    if let Some(verify) = targets.verify {
        verify()?;
    }
    commit_all(staged)?;
    write += finishing.elapsed();
    let mut input_samples = vec![0; inputs.len()];
    let mut repaired = vec![Report::default(); inputs.len()];
    for sources in &parts {
        for (i, s) in sources.iter().enumerate() {
            input_samples[i] += s.samples;
            add_report(&mut repaired[i], &s.report);
        }
    }
    Ok(Summary {
        input_samples,
        output_samples,
        parts: n_parts,
        repaired,
        timings: Timings {
            read,
            composite,
            write,
        },
    })
}

/// `w` moved by `(dx, dy)`, refused where a bound would leave the 32-bit range.
fn moved(w: Window, (dx, dy): (i32, i32)) -> Result<Window> {
    let far = || {
        crate::error::Error::invalid_argument(format!(
            "a translation by ({dx}, {dy}) leaves the 32-bit pixel range"
        ))
    };
    Ok(Window::new(
        w.x_min.checked_add(dx).ok_or_else(far)?,
        w.y_min.checked_add(dy).ok_or_else(far)?,
        w.x_max.checked_add(dx).ok_or_else(far)?,
        w.y_max.checked_add(dy).ok_or_else(far)?,
    ))
}

/// The union of the inputs' data windows: the window of every result.
fn union(sources: &[Source]) -> Window {
    sources
        .iter()
        .fold(Window::EMPTY, |w, s| w.union(&s.reader.window()))
}

/// The tile size of a deep output: `layout`'s, or the first input's.
pub(crate) fn tile_size(layout: Layout, first: &PartHeader) -> Option<(u32, u32)> {
    match (layout, first.storage) {
        (Layout::Tiles(w, h), _) => Some((w, h)),
        (Layout::Scanlines, _) => None,
        (Layout::AsInput, Storage::DeepTiled(t)) => Some((t.x_size, t.y_size)),
        (Layout::AsInput, _) => None,
    }
}

/// How a whole-image operation writes its tidy deep result `out` (read under `o`): the options'
/// compression and layout, `display` as its display window, the attributes of `header` (its
/// input's part) carried.
pub(crate) fn tidy_write(
    options: &FileOptions,
    o: &crate::options::Options,
    out: &DeepImage,
    header: &PartHeader,
    display: Window,
) -> WriteOptions {
    WriteOptions {
        compression: options.compression,
        display_window: Some(display),
        deep_image_state: options.record_state.then_some(DeepImageState::Tidy),
        volume_model: (out.model_under(o) == Model::Linear).then_some(Model::Linear),
        threads: o.threads,
        tile_size: tile_size(options.layout, header),
        carried: Carried::from_header(header),
    }
}

/// The deep output part over `window` with `like`'s channels, the display window, layout and
/// carried attributes of `first` (the first input's part) unless the layout says otherwise.
fn deep_spec(
    window: Window,
    first: &PartHeader,
    like: &DeepImage,
    model: Model,
    fo: &FileOptions,
) -> DeepPartSpec {
    let channels = like
        .channels()
        .iter()
        .map(|c| ChannelInfo {
            name: c.name.clone(),
            sample_type: c.sample_type,
        })
        .collect();
    DeepPartSpec {
        window,
        channels,
        options: WriteOptions {
            compression: fo.compression,
            display_window: Some(first.display_window),
            // Decided at the end; the slot is written now.
            deep_image_state: fo.record_state.then_some(DeepImageState::Messy),
            volume_model: (model == Model::Linear).then_some(model),
            threads: fo.options.threads,
            tile_size: tile_size(fo.layout, first),
            carried: Carried::from_header(first),
        },
    }
}

/// The flat output part over `window` with `like`'s channels, each in its inputs' type
/// unless [`FileOptions::flat_type`] says one, and the display window and carried attributes
/// of `first`.
fn flat_spec(
    window: Window,
    first: &PartHeader,
    like: &FlatImage,
    inputs: &[&DeepImage],
    fo: &FileOptions,
) -> FlatPartSpec {
    let (ty, channel_types) = flat_types(like, inputs, fo.flat_type);
    FlatPartSpec {
        window,
        names: like.channel_names().to_vec(),
        id_names: like.id_names().to_vec(),
        options: FlatWriteOptions {
            ty,
            channel_types,
            display_window: Some(first.display_window),
            threads: fo.options.threads,
            carried: Carried::from_header(first),
            compression: fo.flat_compression,
        },
    }
}

/// Where a flat result goes: a flat EXR (one part or several), or a PNG when the name ends in
/// `.png` (one part: see [`crate::png_out`]).
enum FlatSink {
    Exr(FlatWriter),
    Png(PngWriter),
}

impl FlatSink {
    fn create(path: &Path, specs: &[FlatPartSpec], fo: &FileOptions) -> Result<FlatSink> {
        if is_png(path) {
            let [s] = specs else {
                return Err(crate::error::Error::invalid_argument(format!(
                    "a PNG holds one image, not the {} parts of a multipart input (choose one \
                     with --part)",
                    specs.len()
                )));
            };
            let display = s.options.display_window.unwrap_or(s.window);
            let png = PngWriter::create(path, display, s.window, &s.names, fo.png_depth)?;
            return Ok(FlatSink::Png(png));
        }
        Ok(FlatSink::Exr(match specs {
            [s] => FlatWriter::create(path, s.window, &s.names, &s.id_names, &s.options)?,
            many => FlatWriter::create_multipart(path, many)?,
        }))
    }

    /// Writes the next rows of part `part`, `Z` set to `empty_depth` (when given) where
    /// nothing is seen: a composite straight from its encoding where the file takes it so,
    /// else made whole first.
    fn write_part(&mut self, part: usize, flat: Flat, empty_depth: Option<f32>) -> Result<()> {
        if let (FlatSink::Exr(w), Flat::Composite(c)) = (&mut *self, &flat) {
            let names = c.channels()?;
            let refs: Vec<&str> = names.iter().map(String::as_str).collect();
            let compose = |window: Window, out: &mut [f32]| {
                let t = Instant::now();
                c.fill(window, &refs, out)?;
                if let Some(z) = empty_depth {
                    crate::flat::set_empty_depth(out, &refs, z);
                }
                crate::profile::add(crate::profile::Stage::Composite, t.elapsed(), 0);
                Ok(())
            };
            if w.write_part_composed(part, c.window(), &names, &compose)? {
                return Ok(());
            }
        }
        let mut image = flat.image()?;
        if let Some(z) = empty_depth {
            image.set_empty_depth(z);
        }
        match self {
            FlatSink::Exr(w) => w.write_part_rows(part, &image),
            FlatSink::Png(w) => w.write_rows(&image),
        }
    }

    fn finish(self) -> Result<PendingFile> {
        match self {
            FlatSink::Exr(w) => w.finish(),
            FlatSink::Png(w) => w.finish(),
        }
    }
}

/// What a block of rows takes in memory for each byte of its inputs' unpacked samples (and
/// per-pixel bookkeeping): the samples decoded, the results, their encoded chunks and the
/// compressed chunks read, with room to spare.
const BYTES_PER_BLOCK_BYTE: u64 = 4;

/// The blocks of rows of `window` (`rows` each, else about [`DEFAULT_BLOCK_BYTES`] of input
/// samples), planned within the memory the process may still take
/// ([`memory_available`](crate::alloc::memory_available): `ulimit -v`, the cgroup's limit, the
/// machine's free memory): automatic blocks are made smaller to fit, and blocks of a given
/// size (the whole image included) that cannot fit are an `OutOfMemory` error before anything
/// is read, where an allocation failing halfway would abort the process.
fn within_memory(
    readers: &mut [&mut DeepReader],
    window: Window,
    rows: Option<usize>,
    threads: usize,
) -> Result<Vec<Range<i32>>> {
    // Room for the threads the blocks may start, each with its malloc arena and stack: the
    // job's pool (it starts after this plan), or where no pool can be built a thread per input
    // and one more for the flat output.
    let available =
        crate::alloc::memory_available_to(crate::parallel::workers(threads).max(readers.len() + 1));
    // Inputs with subpixel masks or flags: a deep result's pixels composited per subpixel are
    // assembled into a second copy of it.
    let masked = readers.iter().any(|r| {
        r.header()
            .channels
            .iter()
            .any(|c| crate::subpixel::canonical(&c.name).is_some())
    });
    let per_byte = BYTES_PER_BLOCK_BYTE + u64::from(masked);
    let budget = available.map_or(DEFAULT_BLOCK_BYTES, |a| {
        DEFAULT_BLOCK_BYTES.min(a / per_byte)
    });
    let blocks = plan_costed_blocks(readers, window, rows, budget)?;
    if let Some(a) = available {
        let (ys, largest) = blocks
            .iter()
            .max_by_key(|b| b.1)
            .cloned()
            .unwrap_or((0..0, 0));
        let need = largest.saturating_mul(per_byte);
        if need > a {
            let mib = |b: u64| b.div_ceil(1 << 20);
            return Err(Error::new(
                ErrorKind::OutOfMemory,
                format!(
                    "a block of {} rows needs about {} MiB, and this process may take about {} \
                     MiB more (its address-space limit, its cgroup's or the free memory): \
                     {}",
                    ys.end - ys.start,
                    mib(need),
                    mib(a),
                    if rows.is_some() {
                        "give fewer rows a block, or the default blocks"
                    } else {
                        "one band of the inputs' rows holds that much"
                    }
                ),
            ));
        }
    }
    Ok(blocks.into_iter().map(|(ys, _)| ys).collect())
}

/// Calls `f` with every block of rows of `window`, each input's share of it read (all inputs
/// at once) as a deep image over the block's rows; then notes repaired values per input.
pub(crate) fn each_block(
    sources: &mut [Source],
    window: Window,
    fo: &FileOptions,
    report: &mut Reporter,
    what: &str,
    read: &mut Duration,
    mut f: impl FnMut(&[DeepImage]) -> Result<()>,
) -> Result<()> {
    let rows = match fo.block_rows {
        Some(0) => Some(window.height().max(1)),
        other => other,
    };
    let blocks = {
        let mut readers: Vec<&mut DeepReader> = sources.iter_mut().map(|s| &mut s.reader).collect();
        within_memory(&mut readers, window, rows, fo.options.threads)?
    };
    let (policy, threads) = (fo.values, fo.options.threads);
    let n = blocks.len();
    for (i, ys) in blocks.into_iter().enumerate() {
        if n > 1 {
            report.stage(&format!(
                "{what}: rows {}..{} of {} (block {} of {n})",
                ys.start - window.y_min,
                ys.end - window.y_min,
                window.height(),
                i + 1
            ))?;
        } else {
            report.stage(what)?;
        }
        let t = Instant::now();
        let reads: Vec<_> = sources
            .iter_mut()
            .map(|s| {
                let ys = ys.clone();
                move || -> Result<DeepImage> {
                    let (image, repaired) =
                        read_block(&mut s.reader, ys, policy, threads).map_err(in_file(&s.name))?;
                    let image = fo.under_model(image);
                    add_report(&mut s.report, &repaired);
                    s.samples += image.total_samples();
                    Ok(image)
                }
            })
            .collect();
        let images = crate::parallel::spread(threads, reads)
            .into_iter()
            .collect::<Result<Vec<_>>>()?;
        *read += t.elapsed();
        f(&images)?;
        report.done += (ys.end - ys.start) as u64;
    }
    for s in sources.iter() {
        if let Some(line) = repaired_note(&s.name, &s.report) {
            report.note(&line);
        }
    }
    Ok(())
}

/// The note of the values repaired in `name`, if any.
pub(crate) fn repaired_note(name: &str, r: &Report) -> Option<String> {
    (!r.is_clean()).then(|| {
        format!(
            "{name}: repaired {} alpha, {} NaN colour, {} infinite colour, {} ZBack < Z",
            r.alpha_clamped, r.colour_nan_zeroed, r.colour_inf_clamped, r.zback_raised
        )
    })
}

fn add_report(total: &mut Report, r: &Report) {
    total.alpha_clamped += r.alpha_clamped;
    total.colour_nan_zeroed += r.colour_nan_zeroed;
    total.colour_inf_clamped += r.colour_inf_clamped;
    total.zback_raised += r.zback_raised;
}

/// Storage types of a flat result's channels: each in the type the inputs store it in (FLOAT
/// if any input stores it as FLOAT), coloured alphas as their inputs' A when they have none;
/// HALF for the rest. `forced` makes every channel that type.
fn flat_types(
    flat: &FlatImage,
    inputs: &[&DeepImage],
    forced: Option<FlatType>,
) -> (FlatType, Vec<(String, FlatType)>) {
    if let Some(ty) = forced {
        return (ty, Vec::new());
    }
    let stored = |name: &str| {
        let types = inputs
            .iter()
            .filter_map(|i| i.channel(name).map(|c| c.sample_type));
        types.fold(None, |acc, t| match (acc, t) {
            (Some(FlatType::Float), _) | (_, SampleType::Float) => Some(FlatType::Float),
            (_, SampleType::Half) => Some(FlatType::Half),
            (acc, SampleType::Uint) => acc,
        })
    };
    let types = flat
        .channel_names()
        .iter()
        .filter_map(|n| {
            let coloured_alpha = matches!(n.as_str(), "AR" | "AG" | "AB");
            let ty = stored(n).or_else(|| coloured_alpha.then(|| stored("A")).flatten())?;
            Some((n.clone(), ty))
        })
        .collect();
    (FlatType::Half, types)
}

/// Replaces the final names of finished outputs, only once every one of them is complete:
/// a call that fails leaves all its existing outputs untouched.
pub(crate) fn commit_all(staged: Vec<PendingFile>) -> Result<()> {
    for pending in staged {
        pending.commit()?; // the message names the file
    }
    Ok(())
}

/// Runs `a` and `b` at once on the pool of `threads` (each may be parallel inside), returning
/// both results: outputs that do not depend on each other are computed side by side.
pub(crate) fn concurrently<A: Send, B: Send>(
    threads: usize,
    a: impl FnOnce() -> A + Send,
    b: impl FnOnce() -> B + Send,
) -> (A, B) {
    crate::parallel::both(threads, a, b)
}
