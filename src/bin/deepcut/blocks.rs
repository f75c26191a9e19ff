//! The file commands' streaming: inputs opened (headers and offset tables only), read a block
//! of rows at a time, each block composited and appended to the outputs, so memory follows a
//! block, not the image. The outputs' bytes are those of the whole image processed at once
//! (`--block-rows 0`): every operation here treats each pixel on its own.

use crate::args::{Common, Failure, Parsed};
use crate::commands::in_file;
use crate::progress::Progress;
use crate::stats::{self, Stats};
use deepcut::exr::{
    plan_blocks, read_block, Carried, ChannelInfo, DeepImageState, DeepReader, DeepWriter,
    FlatType, FlatWriteOptions, FlatWriter, PartHeader, Storage, WriteOptions, DEFAULT_BLOCK_BYTES,
};
use deepcut::output_file::PendingFile;
use deepcut::{DeepImage, FlatImage, Model, SampleType, ValuePolicy, Window};

/// One opened input.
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

/// Opens the selected part of every file of `paths` (headers and offset tables only).
pub(crate) fn open(paths: &[String], common: &Common) -> Result<Vec<Source>, Failure> {
    paths
        .iter()
        .map(|path| {
            let reader = DeepReader::open(path, &common.part).map_err(in_file(path))?;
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
pub(crate) fn union(sources: &[Source]) -> Window {
    sources
        .iter()
        .fold(Window::EMPTY, |w, s| w.union(&s.reader.window()))
}

/// Calls `f` with every block of rows of `window`, each input's share of it read (all inputs
/// at once) as a deep image over the block's rows; then reports repaired values per input.
pub(crate) fn each_block(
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
    let policy = if common.sanitise {
        ValuePolicy::Sanitise
    } else {
        ValuePolicy::Reject
    };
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

/// A deep output written block by block, claiming in `deepImageState` what the data of all
/// blocks show, and recording `model` in `deepcutVolumeModel` when it is linear.
pub(crate) struct DeepOut {
    path: String,
    window: Window,
    options: WriteOptions,
    writer: Option<DeepWriter>,
    stats: Stats,
    pub samples: usize,
}

impl DeepOut {
    /// The deep output at `path` over `window`, with the display window, layout and carried
    /// attributes of `first` (the first input) unless `--tiles` says otherwise.
    pub fn new(path: &str, window: Window, first: &PartHeader, model: Model, p: &Parsed) -> Self {
        let common = &p.common;
        let tile_size = match (p.tiles, first.storage) {
            (Some(t), _) => t,
            (None, Storage::DeepTiled(t)) => Some((t.x_size, t.y_size)),
            (None, _) => None,
        };
        DeepOut {
            path: path.to_string(),
            window,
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
            writer: None,
            stats: Stats::default(),
            samples: 0,
        }
    }

    /// Appends the next block's rows (the file is created with the first block's channels).
    pub fn write(&mut self, image: &DeepImage) -> Result<(), Failure> {
        let st = stats::compute(image.offsets(), image.float("Z"), image.float("ZBack"));
        self.stats.add(&st);
        self.samples += image.total_samples();
        if self.writer.is_none() {
            let channels: Vec<ChannelInfo> = image
                .channels()
                .iter()
                .map(|c| ChannelInfo {
                    name: c.name.clone(),
                    sample_type: c.sample_type,
                })
                .collect();
            let w = DeepWriter::create(&self.path, self.window, &channels, &self.options)
                .map_err(in_file(&self.path))?;
            self.writer = Some(w);
        }
        let w = self.writer.as_mut().expect("created above");
        w.write_rows(image).map_err(in_file(&self.path))
    }

    /// The complete file, flushed under its temporary name.
    pub fn finish(self) -> Result<PendingFile, Failure> {
        let path = self.path;
        let mut w = self
            .writer
            .ok_or_else(|| Failure::Run(format!("{path}: nothing was written")))?;
        let state = if self.stats.tidy() {
            DeepImageState::Tidy
        } else if self.stats.sorted() {
            DeepImageState::Sorted
        } else {
            DeepImageState::Messy
        };
        w.set_deep_image_state(state).map_err(in_file(&path))?;
        w.finish().map_err(in_file(&path))
    }
}

/// A flat output written block by block: each channel in the type its inputs store it in
/// unless `--half` / `--float`, `--empty-depth` where nothing is seen.
pub(crate) struct FlatOut {
    path: String,
    window: Window,
    display: Window,
    carried: Carried,
    writer: Option<FlatWriter>,
}

impl FlatOut {
    /// The flat output at `path` over `window`, with the display window and carried
    /// attributes of `first` (the first input).
    pub fn new(path: &str, window: Window, first: &PartHeader) -> Self {
        FlatOut {
            path: path.to_string(),
            window,
            display: first.display_window,
            carried: Carried::from_header(first),
            writer: None,
        }
    }

    /// Appends the next block's rows; `inputs` are the images they came from (for types).
    pub fn write(
        &mut self,
        mut image: FlatImage,
        inputs: &[&DeepImage],
        p: &Parsed,
    ) -> Result<(), Failure> {
        if let Some(z) = p.empty_depth {
            image.set_empty_depth(z);
        }
        if self.writer.is_none() {
            let (ty, channel_types) = flat_types(&image, inputs, p.flat_type);
            let options = FlatWriteOptions {
                ty,
                channel_types,
                display_window: Some(self.display),
                threads: p.common.options.threads,
                carried: self.carried.clone(),
            };
            let w = FlatWriter::create(
                &self.path,
                self.window,
                image.channel_names(),
                image.id_names(),
                &options,
            )
            .map_err(in_file(&self.path))?;
            self.writer = Some(w);
        }
        let w = self.writer.as_mut().expect("created above");
        w.write_rows(&image).map_err(in_file(&self.path))
    }

    /// The complete file, flushed under its temporary name.
    pub fn finish(self) -> Result<PendingFile, Failure> {
        let path = self.path;
        let w = self
            .writer
            .ok_or_else(|| Failure::Run(format!("{path}: nothing was written")))?;
        w.finish().map_err(in_file(&path))
    }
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
pub(crate) fn commit_all(staged: Vec<PendingFile>) -> Result<(), Failure> {
    for pending in staged {
        pending.commit()?; // the message names the file
    }
    Ok(())
}
