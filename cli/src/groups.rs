//! The option groups several commands share, each flattened into the commands that take it
//! (`#[command(flatten)]`), and what each sets in the library's [`FileOptions`].

use crate::args;
use crate::paths::{DeepFile, FlatFile};
use clap::{Args, ValueEnum};
use deepcut::exr::{Compression, FlatCompression, FlatType, PartSelector};
use deepcut::files::{FileOptions, Layout, PngDepth};
use deepcut::ops::Filter;
use deepcut::{Coincidence, DepthMode, Model, Subpixel, ValuePolicy};

/// What a group sets in the file options of a command.
pub trait Apply {
    fn apply(&self, fo: &mut FileOptions);
}

/// The file options of a command's groups, applied in order over the defaults.
pub fn file_options(groups: &[&dyn Apply]) -> FileOptions {
    let mut fo = FileOptions::default();
    for g in groups {
        g.apply(&mut fo);
    }
    fo
}

/// `--model`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ModelName {
    /// Linear rise across a span: the seed's piecewise-linear representation.
    Linear,
    /// Beer–Lambert, constant density: OpenEXR's interpretation.
    Exponential,
}

impl From<ModelName> for Model {
    fn from(m: ModelName) -> Model {
        match m {
            ModelName::Linear => Model::Linear,
            ModelName::Exponential => Model::Exponential,
        }
    }
}

/// `--coincident`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum CoincidentName {
    /// Coincident thin linear volumes (the symmetric policy of the linear model).
    Midpoint,
    /// OpenEXR's log-weighted merge (the symmetric policy of the exponential model).
    Log,
    /// Over in input order, then in stored order: what oiiotool and Nuke compute.
    Ordered,
    /// The model's own symmetric policy: midpoint for linear, log for exponential.
    Symmetric,
}

/// How volume samples rise and how samples at equal depth combine.
#[derive(Args, Clone, Debug, Default)]
pub struct Volumes {
    /// How volume samples rise [default: the model the input records in
    /// deepcutVolumeModel, else exponential]
    #[arg(long, value_enum, value_name = "MODEL")]
    pub model: Option<ModelName>,
    /// Samples at equal depth: `ordered` is what oiiotool and Nuke compute [default:
    /// symmetric, the model's own]
    #[arg(long, value_enum, value_name = "POLICY")]
    pub coincident: Option<CoincidentName>,
}

impl Apply for Volumes {
    fn apply(&self, fo: &mut FileOptions) {
        if let Some(m) = self.model {
            fo.model = Some(m.into());
            fo.options.model = m.into();
        }
        if let Some(c) = self.coincident {
            fo.options.coincidence = match c {
                CoincidentName::Midpoint => Coincidence::Midpoint,
                CoincidentName::Log => Coincidence::Log,
                CoincidentName::Ordered => Coincidence::Ordered,
                CoincidentName::Symmetric => Coincidence::Symmetric,
            };
        }
    }
}

/// `--filter`, `--subpixel-filter`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FilterName {
    /// The input pixels whose centres fall in the output pixel.
    Box,
    /// Tent, radius 1.
    #[value(alias = "tent")]
    Triangle,
    /// Gaussian, exact.
    Gaussian,
    /// Catmull-Rom cubic: negative lobes (clamped when resizing).
    #[value(name = "catmull-rom", alias = "catrom")]
    CatmullRom,
    /// Mitchell-Netravali cubic: negative lobes (clamped when resizing).
    Mitchell,
    /// Lanczos, radius 3: negative lobes (clamped when resizing).
    Lanczos3,
}

impl From<FilterName> for Filter {
    fn from(f: FilterName) -> Filter {
        match f {
            FilterName::Box => Filter::Box,
            FilterName::Triangle => Filter::Triangle,
            FilterName::Gaussian => Filter::Gaussian,
            FilterName::CatmullRom => Filter::CatmullRom,
            FilterName::Mitchell => Filter::Mitchell,
            FilterName::Lanczos3 => Filter::Lanczos3,
        }
    }
}

/// OpenDCX's subpixel masks and flags (deepabuf.sp1, deepabuf.sp2, deepmeta.flags).
#[derive(Args, Clone, Debug, Default)]
pub struct Subpixels {
    /// Take every sample to cover its whole pixel, ignoring OpenDCX subpixel masks and flags
    /// [default: where a pixel's samples carry partial masks or flags, each of its 64
    /// subpixels is composited from the samples covering it]
    #[arg(long)]
    pub no_subpixel: bool,
    /// How subpixels weigh into their flat pixel: the filter's weights at their centres
    /// [default: box, their mean]
    #[arg(long, value_enum, value_name = "NAME", conflicts_with = "no_subpixel")]
    pub subpixel_filter: Option<FilterName>,
}

impl Apply for Subpixels {
    fn apply(&self, fo: &mut FileOptions) {
        fo.options.subpixel = if self.no_subpixel {
            Subpixel::Off
        } else {
            Subpixel::On(self.subpixel_filter.map_or(Filter::Box, Filter::from))
        };
    }
}

/// `--model` alone (commands that read no coincident samples together).
#[derive(Args, Clone, Debug, Default)]
pub struct ModelOnly {
    /// How volume samples rise [default: the model the input records in
    /// deepcutVolumeModel, else exponential]
    #[arg(long, value_enum, value_name = "MODEL")]
    pub model: Option<ModelName>,
}

impl Apply for ModelOnly {
    fn apply(&self, fo: &mut FileOptions) {
        Volumes {
            model: self.model,
            coincident: None,
        }
        .apply(fo)
    }
}

/// `--depth`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum DepthName {
    /// The front-most depth with visible alpha.
    Front,
    /// The first depth by which the visible alpha reaches 1.
    Opaque,
    /// The visible-alpha-weighted mean depth.
    Weighted,
}

/// The depth of a flattened pixel.
#[derive(Args, Clone, Debug, Default)]
pub struct Depth {
    /// The depth of a flattened pixel [default: front]
    #[arg(long, value_enum, value_name = "MODE")]
    pub depth: Option<DepthName>,
}

impl Apply for Depth {
    fn apply(&self, fo: &mut FileOptions) {
        if let Some(d) = self.depth {
            fo.options.depth = match d {
                DepthName::Front => DepthMode::Front,
                DepthName::Opaque => DepthMode::Opaque,
                DepthName::Weighted => DepthMode::Weighted,
            };
        }
    }
}

/// `--part INDEX|NAME`.
pub fn part(value: &str) -> Result<PartSelector, args::Expected> {
    match value.parse::<usize>() {
        Ok(i) => Ok(PartSelector::Index(i)),
        Err(_) if !value.is_empty() => Ok(PartSelector::Name(value.to_string())),
        Err(_) => Err(args::Expected("a part index or name")),
    }
}

/// `--threads N`.
pub fn threads(value: &str) -> Result<usize, args::Expected> {
    value
        .parse()
        .map_err(|_| args::Expected("a number of threads (0: every core)"))
}

/// Which part of each input, what to do with bad values, and the threads.
#[derive(Args, Clone, Debug, Default)]
pub struct Reading {
    /// Which part of each input [default: every deep part of a multipart input]
    #[arg(long, value_name = "INDEX|NAME", value_parser = part)]
    pub part: Option<PartSelector>,
    /// Repair bad sample values and report them, instead of refusing the file
    #[arg(long, visible_alias = "sanitize")]
    pub sanitise: bool,
    /// Worker threads, 0 = every core (results do not depend on it)
    #[arg(long, value_name = "N", value_parser = threads)]
    pub threads: Option<usize>,
}

impl Apply for Reading {
    fn apply(&self, fo: &mut FileOptions) {
        if let Some(p) = &self.part {
            fo.part = p.clone();
        }
        if self.sanitise {
            fo.values = ValuePolicy::Sanitise;
        }
        if let Some(t) = self.threads {
            fo.options.threads = t;
        }
    }
}

/// `--block-rows N`.
#[derive(Args, Clone, Debug, Default)]
pub struct Blocks {
    /// Rows read, composited and written at a time [default: as many as hold about 8 MiB
    /// of input samples; 0: the whole image at once]; results do not depend on it
    #[arg(long, value_name = "N", value_parser = block_rows)]
    pub block_rows: Option<usize>,
}

fn block_rows(value: &str) -> Result<usize, args::Expected> {
    value
        .parse()
        .map_err(|_| args::Expected("a number of rows (0: the whole image)"))
}

impl Apply for Blocks {
    fn apply(&self, fo: &mut FileOptions) {
        fo.block_rows = self.block_rows;
    }
}

/// What the command tells: a summary line, or nothing; the time of each stage.
#[derive(Args, Clone, Debug, Default)]
pub struct Report {
    /// No summary, no progress
    #[arg(short, long)]
    pub quiet: bool,
    /// Also print each stage's time (read, composite, write) and the samples per second
    #[arg(short, long, conflicts_with = "quiet")]
    pub verbose: bool,
    /// Replace an existing output that is read-only (as cp --force)
    #[arg(long)]
    pub force: bool,
    /// Flush each output and its folder to the disk around its rename, so that it survives a
    /// power cut too (a device round trip per file; a killed run never leaves a partial
    /// output either way)
    #[arg(long)]
    pub sync: bool,
}

/// The compression of deep outputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum DeepCompression {
    /// Stored as is.
    None,
    /// Run-length encoded.
    Rle,
    /// zlib, one scanline per block.
    Zips,
}

impl From<DeepCompression> for Compression {
    fn from(c: DeepCompression) -> Compression {
        match c {
            DeepCompression::None => Compression::None,
            DeepCompression::Rle => Compression::Rle,
            DeepCompression::Zips => Compression::Zips,
        }
    }
}

/// How deep outputs are stored.
#[derive(Args, Clone, Debug, Default)]
pub struct DeepOut {
    /// Compression of deep outputs [default: zips]
    #[arg(long, value_enum, value_name = "NAME")]
    pub compression: Option<DeepCompression>,
    /// Deep outputs in tiles of WxH (or NxN) pixels, or in scanlines (none) [default: as
    /// the first input is stored]
    #[arg(long, value_name = "WxH|N|none", value_parser = args::tiles)]
    pub tiles: Option<args::Tiles>,
}

impl Apply for DeepOut {
    fn apply(&self, fo: &mut FileOptions) {
        if let Some(c) = self.compression {
            fo.compression = c.into();
        }
        fo.layout = match self.tiles {
            None => Layout::AsInput,
            Some(args::Tiles(None)) => Layout::Scanlines,
            Some(args::Tiles(Some((w, h)))) => Layout::Tiles(w, h),
        };
    }
}

/// The compression of flat EXR outputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FlatCompressionName {
    /// Stored as is.
    None,
    /// Run-length encoded.
    Rle,
    /// zlib, one scanline per block.
    Zips,
    /// zlib, 16 scanlines per block.
    Zip,
    /// Wavelet and Huffman, 32 scanlines per block (lossless).
    Piz,
}

impl From<FlatCompressionName> for FlatCompression {
    fn from(c: FlatCompressionName) -> FlatCompression {
        match c {
            FlatCompressionName::None => FlatCompression::None,
            FlatCompressionName::Rle => FlatCompression::Rle,
            FlatCompressionName::Zips => FlatCompression::Zips,
            FlatCompressionName::Zip => FlatCompression::Zip,
            FlatCompressionName::Piz => FlatCompression::Piz,
        }
    }
}

/// `--png-bits`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum PngBits {
    /// 8 bits per channel.
    #[default]
    #[value(name = "8")]
    Eight,
    /// 16 bits per channel.
    #[value(name = "16")]
    Sixteen,
}

/// How flat outputs are stored (their compression is the command's own option: see
/// [`FlatCompressionArg`]).
#[derive(Args, Clone, Debug, Default)]
pub struct FlatOut {
    /// Write every flat channel as HALF [default: each channel in its input's type, e.g.
    /// HALF colour, FLOAT Z]
    #[arg(long, conflicts_with = "float")]
    pub half: bool,
    /// Write every flat channel as FLOAT
    #[arg(long)]
    pub float: bool,
    /// Flattened Z where nothing is seen [default: inf; oiiotool writes 1e30]
    #[arg(long, value_name = "Z", value_parser = args::empty_depth)]
    pub empty_depth: Option<f32>,
    /// Bits per channel of a flat output named .png (sRGB-encoded colour, alpha kept)
    #[arg(long, value_enum, value_name = "BITS", default_value = "8")]
    pub png_bits: PngBits,
}

impl Apply for FlatOut {
    fn apply(&self, fo: &mut FileOptions) {
        if self.half {
            fo.flat_type = Some(FlatType::Half);
        }
        if self.float {
            fo.flat_type = Some(FlatType::Float);
        }
        fo.empty_depth = self.empty_depth;
        fo.png_depth = match self.png_bits {
            PngBits::Eight => PngDepth::Eight,
            PngBits::Sixteen => PngDepth::Sixteen,
        };
    }
}

/// `--flat-compression`, of commands that write a deep and a flat output.
#[derive(Args, Clone, Debug, Default)]
pub struct FlatCompressionArg {
    /// Compression of the flat EXR output [default: zip]
    #[arg(long, value_enum, value_name = "NAME")]
    pub flat_compression: Option<FlatCompressionName>,
}

impl Apply for FlatCompressionArg {
    fn apply(&self, fo: &mut FileOptions) {
        if let Some(c) = self.flat_compression {
            fo.flat_compression = c.into();
        }
    }
}

/// The deep outputs' interior error: `--tolerance` of the commands that composite deep.
#[derive(Args, Clone, Debug, Default)]
pub struct Interior {
    /// The largest error allowed inside a stored volume sample of the deep output, where
    /// the composite inside a span is not of the model's own shape (0: no subdivision)
    /// [default: 1e-4]
    #[arg(long, value_name = "T", value_parser = args::non_negative)]
    pub tolerance: Option<f64>,
}

impl Apply for Interior {
    fn apply(&self, fo: &mut FileOptions) {
        if let Some(t) = self.tolerance {
            fo.options.tolerance = t;
        }
    }
}

/// The options of a command run on a shot.
#[derive(Args, Clone, Debug, Default)]
pub struct Shot {
    /// Run on every frame of LIST (1-240, 1-240x2, 1,5,9-12, -5--1): file names carry #
    /// (4 digits), @ (1 digit each), %04d or %d, as oiiotool's
    #[arg(long, value_name = "LIST")]
    pub frames: Option<String>,
    /// Frames at once [default: one per core, fewer when the inputs are large]
    #[arg(long, value_name = "N", value_parser = frame_jobs)]
    pub frame_jobs: Option<usize>,
    /// Skip a frame whose input is missing [default: it fails]
    #[arg(long)]
    pub skip_missing: bool,
    /// Skip a frame whose outputs all exist
    #[arg(long)]
    pub skip_existing: bool,
}

fn frame_jobs(value: &str) -> Result<usize, args::Expected> {
    match value.parse::<usize>() {
        Ok(0) => Err(args::Expected("at least 1 frame at a time")),
        Ok(n) => Ok(n),
        Err(_) => Err(args::Expected("a number of frames")),
    }
}

impl Shot {
    /// True when an option of a shot was given.
    pub fn given(&self) -> bool {
        self.frames.is_some()
            || self.frame_jobs.is_some()
            || self.skip_missing
            || self.skip_existing
    }
}

/// `-o OUT.exr` of a command whose main output is deep.
#[derive(Args, Clone, Debug)]
pub struct DeepOutput {
    /// The deep output (.exr)
    #[arg(short = 'o', visible_alias = "output", value_name = "OUT.exr", required = true, value_hint = clap::ValueHint::FilePath)]
    pub output: DeepFile,
}

/// `-o OUT.exr` of a command whose main output is flat.
#[derive(Args, Clone, Debug)]
pub struct FlatOutput {
    /// The flat output (.exr, or .png: sRGB colour and alpha)
    #[arg(short = 'o', visible_alias = "output", value_name = "OUT.exr", required = true, value_hint = clap::ValueHint::FilePath)]
    pub output: FlatFile,
}
