//! The select, slice, recolour and resize commands, each a call of the library's file
//! operations.

use crate::args::{self, Failure};
use crate::calls::{done, outputs, stages, with_monitor};
use crate::commands::and;
use crate::groups::{
    file_options, Blocks, DeepOut, DeepOutput, Depth, FilterName, FlatCompressionArg, FlatOut,
    FlatOutput, Interior, Reading, Report, Shot, Subpixels, Volumes,
};
use crate::output::outln;
use crate::paths::{DeepFile, FlatFile, InFile};
use clap::{Args, ValueHint};
use deepcut::files::{self, ResizeTo, Selection};
use deepcut::ops::Filter;
use std::time::Instant;

/// The matte of objects by id, cut out by every other sample and by the holdouts, as a flat
/// image; --deep also writes it deep.
///
/// The samples whose id (--id-channel, default id, else the input's first UINT channel) is
/// one of --id (7, 3-9, 1,4,10-12) or names an object of the input's idManifest (of that
/// channel; without --id-channel, the first UINT channel it names) or objectID manifest
/// matching --name (* matches any run of characters). An --id that no sample has, or a --name
/// that no object matches, is an error. The mattes of a partition of the ids add up to the
/// flattened input.
#[derive(Args, Clone, Debug)]
pub struct Select {
    /// The deep image
    #[arg(value_name = "IN.exr", value_hint = ValueHint::FilePath)]
    pub input: InFile,
    /// Ids to select: 7, 3-9 or 1,4,10-12 (repeatable)
    #[arg(long, value_name = "IDS", value_parser = args::ids, required_unless_present = "name")]
    pub id: Vec<args::IdList>,
    /// Objects of the idManifest or objectID manifest (* matches any run of characters;
    /// repeatable)
    #[arg(long, value_name = "PATTERN")]
    pub name: Vec<String>,
    /// The UINT channel holding ids [default: id]
    #[arg(long, value_name = "NAME")]
    pub id_channel: Option<String>,
    /// A further holdout (repeatable)
    #[arg(long, value_name = "HOLDOUT.exr", value_hint = ValueHint::FilePath)]
    pub by: Vec<InFile>,
    #[command(flatten)]
    pub out: FlatOutput,
    /// Also write the deep matte (.exr)
    #[arg(long, value_name = "DEEP.exr", value_hint = ValueHint::FilePath)]
    pub deep: Option<DeepFile>,
    #[command(flatten)]
    pub interior: Interior,
    #[command(flatten)]
    pub deep_out: DeepOut,
    #[command(flatten)]
    pub flat_compression: FlatCompressionArg,
    #[command(flatten)]
    pub flat_out: FlatOut,
    #[command(flatten)]
    pub volumes: Volumes,
    #[command(flatten)]
    pub subpixels: Subpixels,
    #[command(flatten)]
    pub depth: Depth,
    #[command(flatten)]
    pub reading: Reading,
    #[command(flatten)]
    pub blocks: Blocks,
    #[command(flatten)]
    pub report: Report,
    #[command(flatten)]
    pub shot: Shot,
}

pub fn select(a: &Select) -> Result<(), Failure> {
    let out = &a.out.output;
    let t = Instant::now();
    let input = &a.input;
    let selection = Selection {
        ids: a.id.iter().flat_map(|l| l.0.iter().cloned()).collect(),
        names: a.name.clone(),
        channel: a.id_channel.clone(),
    };
    let fo = file_options(&[
        &a.interior,
        &a.deep_out,
        &a.flat_compression,
        &a.flat_out,
        &a.volumes,
        &a.subpixels,
        &a.depth,
        &a.reading,
        &a.blocks,
    ]);
    let outputs = outputs(a.deep.as_deref(), Some(out));
    let ran = with_monitor(a.report.quiet, |m| {
        files::select(input, &selection, &a.by, &outputs, &fo, m)
    })?;
    let what = if ran.named > 0 {
        format!(" ({} named in the manifest)", ran.named)
    } else {
        String::new()
    };
    let line = format!("selected by {}{what} from {input} into {out}", ran.channel);
    done(&a.report, t, line)?;
    let samples = ran.summary.input_samples.iter().sum();
    stages(&a.report, t, &ran.summary.timings, samples)
}

/// What lies in [near, far): point samples with near <= Z < far, volumes cut at near and far
/// under the volume model; a deep image, and with --flat its flatten.
///
/// The piece of a volume inside keeps its share of alpha and colour. Slices of a partition of
/// depth merge back to the input.
#[derive(Args, Clone, Debug)]
pub struct Slice {
    /// The deep image
    #[arg(value_name = "IN.exr", value_hint = ValueHint::FilePath)]
    pub input: InFile,
    /// The near end of the depth range kept (a number, inf or -inf) [default: -inf]
    #[arg(long, value_name = "Z", value_parser = args::depth)]
    pub near: Option<f32>,
    /// The far end, not included [default: inf]
    #[arg(long, value_name = "Z", value_parser = args::depth)]
    pub far: Option<f32>,
    #[command(flatten)]
    pub out: DeepOutput,
    /// Also write the slice flattened (.exr or .png)
    #[arg(long, value_name = "FLAT.exr", value_hint = ValueHint::FilePath)]
    pub flat: Option<FlatFile>,
    #[command(flatten)]
    pub deep: DeepOut,
    #[command(flatten)]
    pub flat_compression: FlatCompressionArg,
    #[command(flatten)]
    pub flat_out: FlatOut,
    #[command(flatten)]
    pub volumes: Volumes,
    #[command(flatten)]
    pub subpixels: Subpixels,
    #[command(flatten)]
    pub depth: Depth,
    #[command(flatten)]
    pub reading: Reading,
    #[command(flatten)]
    pub blocks: Blocks,
    #[command(flatten)]
    pub report: Report,
    #[command(flatten)]
    pub shot: Shot,
}

pub fn slice(a: &Slice) -> Result<(), Failure> {
    let out = &a.out.output;
    let (near, far) = (
        a.near.unwrap_or(f32::NEG_INFINITY),
        a.far.unwrap_or(f32::INFINITY),
    );
    if near >= far {
        return Err(args::usage(
            "slice",
            format!("--near {near} must be below --far {far}"),
        ));
    }
    let t = Instant::now();
    let fo = file_options(&[
        &a.deep,
        &a.flat_compression,
        &a.flat_out,
        &a.volumes,
        &a.subpixels,
        &a.depth,
        &a.reading,
        &a.blocks,
    ]);
    let outputs = outputs(Some(out), a.flat.as_deref());
    let ran = with_monitor(a.report.quiet, |m| {
        files::slice(&a.input, near, far, &outputs, &fo, m)
    })?;
    let what = format!(
        "kept {} of {} samples in [{near}, {far}) into {out}{}",
        ran.output_samples,
        ran.input_samples[0],
        and(&a.flat)
    );
    done(&a.report, t, what)?;
    stages(&a.report, t, &ran.timings, ran.input_samples[0])
}

/// Gives the deep samples the colour of a flat image, so that the result flattens to it (to
/// float rounding).
///
/// Each sample's colour is its alpha times the flat pixel's colour over the deep pixel's
/// flattened alpha. --match-alpha first raises every alpha of a pixel to one power so that
/// its flattened alpha is the flat image's (each sample keeps its share of the optical
/// depth); pixels that cannot be matched are counted. Colour channels of the flat image the
/// deep one lacks are added.
#[derive(Args, Clone, Debug)]
pub struct Recolour {
    /// The deep image
    #[arg(value_name = "DEEP.exr", value_hint = ValueHint::FilePath)]
    pub input: InFile,
    /// The flat image whose colour to take
    #[arg(long, value_name = "FLAT.exr", required = true, value_hint = ValueHint::FilePath)]
    pub from: InFile,
    /// Match its alpha too
    #[arg(long)]
    pub match_alpha: bool,
    #[command(flatten)]
    pub out: DeepOutput,
    #[command(flatten)]
    pub deep: DeepOut,
    #[command(flatten)]
    pub volumes: Volumes,
    #[command(flatten)]
    pub subpixels: Subpixels,
    #[command(flatten)]
    pub reading: Reading,
    #[command(flatten)]
    pub blocks: Blocks,
    #[command(flatten)]
    pub report: Report,
    #[command(flatten)]
    pub shot: Shot,
}

pub fn recolour(a: &Recolour) -> Result<(), Failure> {
    let out = &a.out.output;
    let from = &a.from;
    let t = Instant::now();
    let fo = file_options(&[&a.deep, &a.volumes, &a.subpixels, &a.reading, &a.blocks]);
    let ran = with_monitor(a.report.quiet, |m| {
        files::recolour(&a.input, from, a.match_alpha, out, &fo, m)
    })?;
    let unmatched = if ran.unmatched > 0 {
        format!(" ({} pixels could not be matched)", ran.unmatched)
    } else {
        String::new()
    };
    let what = format!("recoloured {} from {from} into {out}{unmatched}", a.input);
    done(&a.report, t, what)?;
    let samples = ran.summary.input_samples[0];
    stages(&a.report, t, &ran.summary.timings, samples)
}

/// The compression of what a resize's filter spreads, when --tolerance is not given.
pub const RESIZE_TOLERANCE: f64 = 1e-3;

/// Resamples a deep image with a filter of non-negative weights, so that its flatten is the
/// resized flatten (to float rounding), in the frame of its display window as oiiotool
/// --resize does.
///
/// Each output pixel's accumulated functions are the weighted sum of its footprint's.
/// --width/--height or --scale give the new display window (frame) size; the data window's
/// origin and size scale with it (as oiiotool: the origin rounded down, the size up), so the
/// result lines up with plates of that size. Filters with negative lobes (catmull-rom,
/// mitchell, lanczos3) have their weights clamped at 0; the command prints the error that
/// introduces, the largest difference of the flattened result from the true filter on the
/// flattened input. A filter spreads every sample over its footprint, so the samples grow
/// (the command says by how much); the result is then compressed to within --tolerance of its
/// accumulated functions (as deepcut compress: recorded as the linear model), 0 keeps it
/// exact. Volume samples are resized when read linear (each span one linear volume, exact);
/// exponential volumes are refused (compress them first). The whole image is held in memory.
#[derive(Args, Clone, Debug)]
pub struct Resize {
    /// The deep image
    #[arg(value_name = "IN.exr", value_hint = ValueHint::FilePath)]
    pub input: InFile,
    #[command(flatten)]
    pub out: DeepOutput,
    /// The new display window's width in pixels (with --height)
    #[arg(long, value_name = "W", value_parser = args::size, requires = "height", conflicts_with = "scale")]
    pub width: Option<usize>,
    /// The new display window's height in pixels (with --width)
    #[arg(long, value_name = "H", value_parser = args::size, requires = "width", conflicts_with = "scale")]
    pub height: Option<usize>,
    /// Or a factor on both (0.5: half size)
    #[arg(long, value_name = "S", value_parser = args::factor)]
    pub scale: Option<f64>,
    /// The filter: box, triangle, gaussian (exact), catmull-rom, mitchell, lanczos3
    /// (clamped)
    #[arg(long, value_enum, value_name = "NAME", default_value = "triangle")]
    pub filter: FilterName,
    /// Compress the result to within T of its accumulated functions, 0: exact (no
    /// compression)
    #[arg(long, value_name = "T", value_parser = args::non_negative, default_value_t = RESIZE_TOLERANCE)]
    pub tolerance: f64,
    #[command(flatten)]
    pub deep: DeepOut,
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

pub fn resize(a: &Resize) -> Result<(), Failure> {
    let out = &a.out.output;
    let t = Instant::now();
    let input = &a.input;
    let to = match (a.width, a.height, a.scale) {
        (Some(w), Some(h), None) => ResizeTo::Size(w, h),
        (None, None, Some(s)) => ResizeTo::Scale(s),
        _ => {
            return Err(args::usage(
                "resize",
                "give --width and --height, or --scale",
            ))
        }
    };
    let filter = Filter::from(a.filter);
    let fo = file_options(&[&a.deep, &a.volumes, &a.subpixels, &a.reading]);
    let tolerance = (a.tolerance > 0.0).then_some(a.tolerance);
    let r = with_monitor(a.report.quiet, |m| {
        files::resize(input, to, filter, tolerance, out, &fo, m)
    })?;
    if filter.has_negative_lobes() && !a.report.quiet {
        outln!(
            "negative lobes clamped: max error {:.3e} (flattened, against the true filter)",
            r.clamp_error
        )?;
    }
    let ((w, h, n), (width, height, m)) = (r.input, r.output);
    let grew = if n > 0 {
        r.resized_samples as f64 / n as f64
    } else {
        1.0
    };
    let made = format!(
        "the filter made {} samples, {grew:.2} times the input's",
        r.resized_samples
    );
    let compressed = match r.compressed {
        Some((before, error)) => format!(
            "; compressed from {before} to {m} within {error:.3e} (--tolerance {}; recorded \
             as the linear model)",
            a.tolerance
        ),
        None => "; not compressed (--tolerance 0)".to_string(),
    };
    let (from, to) = r.display;
    let d = r.data_window;
    let what = format!(
        "resized {input} ({w} x {h}, {n} samples, in a {} x {} frame) to {width} x {height} at \
         {},{} in a {} x {} frame ({m} samples: {made}{compressed}) into {out}",
        from.width(),
        from.height(),
        d.x_min,
        d.y_min,
        to.width(),
        to.height()
    );
    done(&a.report, t, what)?;
    stages(&a.report, t, &r.timings, n)
}
