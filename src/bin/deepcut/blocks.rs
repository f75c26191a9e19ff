//! The file commands' streaming: inputs opened (headers and offset tables only), read a block
//! of rows at a time, each block composited and appended to the outputs, so memory follows a
//! block, not the image. The outputs' bytes are those of the whole image processed at once
//! (`--block-rows 0`): every operation here treats each pixel on its own.
//!
//! Parts: `--part` runs on the part it names. Without it, when the first input has several
//! deep parts (a stereo render), every one of them is processed, each with the part of the
//! same name of every other input (or that input's only deep part), and the outputs have the
//! same parts, under the same names.

use crate::args::{Common, Failure, Parsed};
use crate::commands::{in_file, options_from, under_model};
use crate::progress::Progress;
use crate::stats::{self, Stats};
use deepcut::exr::{
    plan_blocks, read_block, read_part_headers, Carried, ChannelInfo, DeepImageState, DeepPartSpec,
    DeepReader, DeepWriter, FlatPartSpec, FlatType, FlatWriteOptions, FlatWriter, PartHeader,
    PartSelector, Storage, WriteOptions, DEFAULT_BLOCK_BYTES,
};
use deepcut::output_file::PendingFile;
use deepcut::{DeepImage, FlatImage, Model, Options, SampleType, ValuePolicy, Window};

/// One opened input part.
pub(crate) struct Source {
    pub reader: DeepReader,
    pub path: String,
    pub report: deepcut::Report,
    pub samples: usize,
}

impl Source {
    pub fn header(&self) -> &PartHeader {
        self.reader.header()
    }
}

/// What one block of inputs gives: a deep result, a flat result, or both.
pub(crate) type Results = (Option<DeepImage>, Option<FlatImage>);

/// The outputs a command writes: a deep file, the model it records (`None`: the one the inputs
/// call for), a flat file.
pub(crate) struct Outputs<'a> {
    pub deep: Option<&'a str>,
    pub model: Option<Model>,
    pub flat: Option<&'a str>,
}

/// What a finished command reports: input samples (per input, all parts) and output samples.
pub(crate) struct Done {
    pub input_samples: Vec<usize>,
    pub output_samples: usize,
    pub parts: usize,
}

/// The part of every input for each part to process (see the module docs).
fn part_plan(paths: &[String], common: &Common) -> Result<Vec<Vec<PartSelector>>, Failure> {
    let single = || vec![vec![common.part.clone(); paths.len()]];
    if common.part != PartSelector::FirstDeep {
        return Ok(single());
    }
    let headers = |path: &String| read_part_headers(path).map_err(in_file(path));
    let first = headers(&paths[0])?;
    let deep: Vec<&PartHeader> = first
        .iter()
        .filter(|h| h.storage != Storage::Flat)
        .collect();
    if deep.len() < 2 {
        return Ok(single());
    }
    let others = paths[1..]
        .iter()
        .map(headers)
        .collect::<Result<Vec<_>, _>>()?;
    let mut plan = Vec::with_capacity(deep.len());
    for h in deep {
        let name = h.name.clone().expect("multipart parts are named");
        let mut row = vec![PartSelector::Name(name.clone())];
        for (path, parts) in paths[1..].iter().zip(&others) {
            let deep_parts = parts.iter().filter(|p| p.storage != Storage::Flat).count();
            row.push(
                if parts
                    .iter()
                    .any(|p| p.name.as_deref() == Some(name.as_str()))
                {
                    PartSelector::Name(name.clone())
                } else if deep_parts == 1 {
                    PartSelector::FirstDeep
                } else {
                    return Err(Failure::Run(format!(
                    "{path} has no part named {name:?} (the parts of {} are processed one by one; \
                     choose one with --part)",
                    paths[0]
                )));
                },
            );
        }
        plan.push(row);
    }
    Ok(plan)
}

/// Opens the parts `selectors` of `paths` (headers and offset tables only).
fn open(paths: &[String], selectors: &[PartSelector]) -> Result<Vec<Source>, Failure> {
    paths
        .iter()
        .zip(selectors)
        .map(|(path, selector)| {
            let reader = DeepReader::open(path, selector).map_err(in_file(path))?;
            Ok(Source {
                reader,
                path: path.clone(),
                report: deepcut::Report::default(),
                samples: 0,
            })
        })
        .collect()
}

/// The union of the inputs' data windows: the window of every result.
fn union(sources: &[Source]) -> Window {
    sources
        .iter()
        .fold(Window::EMPTY, |w, s| w.union(&s.reader.window()))
}

fn policy(common: &Common) -> ValuePolicy {
    if common.sanitise {
        ValuePolicy::Sanitise
    } else {
        ValuePolicy::Reject
    }
}

/// Runs `op` over every block of every part of `paths` (the first the element, the others as
/// the command takes them), writing what it returns to `outputs`. `op` gets the options the
/// inputs call for, and `true` for the empty block that finds each part's output channels
/// (nothing it counts there is real).
pub(crate) fn run(
    p: &Parsed,
    paths: &[String],
    what: &str,
    outputs: Outputs,
    op: impl FnMut(&[DeepImage], &Options, bool) -> Result<Results, Failure>,
) -> Result<Done, Failure> {
    run_over(p, paths, what, outputs, None, op)
}

/// [`run`] with the results over `window` when given (each block's inputs then span its rows
/// of `window`, over their own columns), else over the union of the inputs' windows.
pub(crate) fn run_over(
    p: &Parsed,
    paths: &[String],
    what: &str,
    outputs: Outputs,
    window: Option<Window>,
    mut op: impl FnMut(&[DeepImage], &Options, bool) -> Result<Results, Failure>,
) -> Result<Done, Failure> {
    let result_window = |sources: &[Source]| window.unwrap_or_else(|| union(sources));
    let common = &p.common;
    let progress = Progress::new(common.quiet);
    let plan = part_plan(paths, common)?;
    let mut parts: Vec<Vec<Source>> = Vec::with_capacity(plan.len());
    for selectors in &plan {
        parts.push(open(paths, selectors)?);
    }
    let all = parts
        .iter()
        .flatten()
        .map(|s| (s.header(), s.path.as_str()));
    let o = options_from(common, all)?;
    let multipart = parts.len() > 1;
    // Each part's outputs are named by the first input's part, and laid out as it is.
    let mut deep_specs = Vec::new();
    let mut flat_specs = Vec::new();
    for sources in parts.iter_mut() {
        let window = result_window(sources);
        let first = sources[0].header().clone();
        // An empty block (below the window) gives the results' channels and nothing else.
        let below = window.y_max.saturating_add(1)..window.y_max.saturating_add(2);
        let probe = sources
            .iter_mut()
            .map(|s| {
                let r = read_block(&mut s.reader, below.clone(), policy(common), 1);
                r.map(|(img, _)| img).map_err(in_file(&s.path))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let (deep, flat) = op(&probe, &o, true)?;
        if let (Some(_), Some(d)) = (outputs.deep, &deep) {
            deep_specs.push(deep_spec(
                window,
                &first,
                d,
                outputs.model.unwrap_or(o.model),
                p,
            ));
        }
        if let (Some(_), Some(f)) = (outputs.flat, &flat) {
            let inputs: Vec<&DeepImage> = probe.iter().collect();
            flat_specs.push(flat_spec(window, &first, f, &inputs, p));
        }
    }
    let mut deep = match outputs.deep {
        Some(path) if multipart => Some(DeepWriter::create_multipart(path, &deep_specs)),
        Some(path) => {
            let s = &deep_specs[0];
            Some(DeepWriter::create(path, s.window, &s.channels, &s.options))
        }
        None => None,
    }
    .transpose()
    .map_err(in_file(outputs.deep.unwrap_or_default()))?;
    let mut flat = match outputs.flat {
        Some(path) if multipart => Some(FlatWriter::create_multipart(path, &flat_specs)),
        Some(path) => {
            let s = &flat_specs[0];
            Some(FlatWriter::create(
                path,
                s.window,
                &s.names,
                &s.id_names,
                &s.options,
            ))
        }
        None => None,
    }
    .transpose()
    .map_err(in_file(outputs.flat.unwrap_or_default()))?;
    let mut output_samples = 0;
    let n_parts = parts.len();
    for (k, sources) in parts.iter_mut().enumerate() {
        let window = result_window(sources);
        let label = match (multipart, sources[0].header().name.as_deref()) {
            (true, Some(name)) => format!("{what} ({name})"),
            _ => what.to_string(),
        };
        let mut st = Stats::default();
        each_block(sources, window, p, &progress, &label, |images| {
            let (d, f) = op(images, &o, false)?;
            if let (Some(w), Some(d)) = (deep.as_mut(), d) {
                st.add(&stats::compute(d.offsets(), d.float("Z"), d.float("ZBack")));
                output_samples += d.total_samples();
                w.write_part_rows(k, &d)
                    .map_err(in_file(outputs.deep.unwrap_or_default()))?;
            }
            if let (Some(w), Some(mut f)) = (flat.as_mut(), f) {
                if let Some(z) = p.empty_depth {
                    f.set_empty_depth(z);
                }
                w.write_part_rows(k, &f)
                    .map_err(in_file(outputs.flat.unwrap_or_default()))?;
            }
            Ok(())
        })?;
        if let Some(w) = deep.as_mut() {
            let state = if st.tidy() {
                DeepImageState::Tidy
            } else if st.sorted() {
                DeepImageState::Sorted
            } else {
                DeepImageState::Messy
            };
            w.set_part_state(k, state)
                .map_err(in_file(outputs.deep.unwrap_or_default()))?;
        }
    }
    let mut staged = Vec::new();
    if let (Some(w), Some(path)) = (deep, outputs.deep) {
        staged.push(w.finish().map_err(in_file(path))?);
    }
    if let (Some(w), Some(path)) = (flat, outputs.flat) {
        staged.push(w.finish().map_err(in_file(path))?);
    }
    commit_all(staged)?;
    drop(progress);
    let mut input_samples = vec![0; paths.len()];
    for sources in &parts {
        for (i, s) in sources.iter().enumerate() {
            input_samples[i] += s.samples;
        }
    }
    Ok(Done {
        input_samples,
        output_samples,
        parts: n_parts,
    })
}

/// The deep output part over `window` with `like`'s channels, the display window, layout and
/// carried attributes of `first` (the first input's part) unless `--tiles` says otherwise.
fn deep_spec(
    window: Window,
    first: &PartHeader,
    like: &DeepImage,
    model: Model,
    p: &Parsed,
) -> DeepPartSpec {
    let common = &p.common;
    let tile_size = match (p.tiles, first.storage) {
        (Some(t), _) => t,
        (None, Storage::DeepTiled(t)) => Some((t.x_size, t.y_size)),
        (None, _) => None,
    };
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
            compression: common.compression,
            display_window: Some(first.display_window),
            // Decided at the end; the slot is written now.
            deep_image_state: Some(DeepImageState::Messy),
            volume_model: (model == Model::Linear).then_some(model),
            threads: common.options.threads,
            tile_size,
            carried: Carried::from_header(first),
        },
    }
}

/// The flat output part over `window` with `like`'s channels, each in its inputs' type
/// unless `--half` / `--float`, and the display window and carried attributes of `first`.
fn flat_spec(
    window: Window,
    first: &PartHeader,
    like: &FlatImage,
    inputs: &[&DeepImage],
    p: &Parsed,
) -> FlatPartSpec {
    let (ty, channel_types) = flat_types(like, inputs, p.flat_type);
    FlatPartSpec {
        window,
        names: like.channel_names().to_vec(),
        id_names: like.id_names().to_vec(),
        options: FlatWriteOptions {
            ty,
            channel_types,
            display_window: Some(first.display_window),
            threads: p.common.options.threads,
            carried: Carried::from_header(first),
        },
    }
}

/// Calls `f` with every block of rows of `window`, each input's share of it read (all inputs
/// at once) as a deep image over the block's rows; then reports repaired values per input.
fn each_block(
    sources: &mut [Source],
    window: Window,
    p: &Parsed,
    progress: &Progress,
    what: &str,
    mut f: impl FnMut(&[DeepImage]) -> Result<(), Failure>,
) -> Result<(), Failure> {
    let common = &p.common;
    let rows = match p.block_rows {
        Some(0) => Some(window.height().max(1)),
        other => other,
    };
    let blocks = {
        let mut readers: Vec<&mut DeepReader> = sources.iter_mut().map(|s| &mut s.reader).collect();
        plan_blocks(&mut readers, window, rows, DEFAULT_BLOCK_BYTES)?
    };
    let policy = policy(common);
    let threads = common.options.threads;
    let n = blocks.len();
    for (i, ys) in blocks.into_iter().enumerate() {
        if n > 1 {
            progress.stage(format!(
                "{what}: rows {}..{} of {} (block {} of {n})",
                ys.start - window.y_min,
                ys.end - window.y_min,
                window.height(),
                i + 1
            ));
        } else {
            progress.stage(what.to_string());
        }
        let images = std::thread::scope(|scope| {
            let reads: Vec<_> = sources
                .iter_mut()
                .map(|s| {
                    let ys = ys.clone();
                    scope.spawn(move || -> Result<DeepImage, Failure> {
                        let (image, report) = read_block(&mut s.reader, ys, policy, threads)
                            .map_err(in_file(&s.path))?;
                        let image = under_model(common, image);
                        add_report(&mut s.report, &report);
                        s.samples += image.total_samples();
                        Ok(image)
                    })
                })
                .collect();
            reads
                .into_iter()
                .map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
                .collect::<Result<Vec<_>, Failure>>()
        })?;
        f(&images)?;
    }
    if !common.quiet {
        for s in sources.iter() {
            let r = &s.report;
            if !r.is_clean() {
                eprintln!(
                    "deepcut: {}: repaired {} alpha, {} NaN colour, {} infinite colour, {} ZBack < Z",
                    s.path, r.alpha_clamped, r.colour_nan_zeroed, r.colour_inf_clamped, r.zback_raised
                );
            }
        }
    }
    Ok(())
}

fn add_report(total: &mut deepcut::Report, r: &deepcut::Report) {
    total.alpha_clamped += r.alpha_clamped;
    total.colour_nan_zeroed += r.colour_nan_zeroed;
    total.colour_inf_clamped += r.colour_inf_clamped;
    total.zback_raised += r.zback_raised;
}

/// Storage types of a flat result's channels: each in the type the inputs store it in (FLOAT
/// if any input stores it as FLOAT), coloured alphas as their inputs' A when they have none;
/// HALF for the rest. `--half` / `--float` make every channel that type.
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
/// a command that fails leaves all its existing outputs untouched.
fn commit_all(staged: Vec<PendingFile>) -> Result<(), Failure> {
    for pending in staged {
        pending.commit()?; // the message names the file
    }
    Ok(())
}
