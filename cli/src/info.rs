//! The info command: what files hold (the library's `files::describe`), as text or as JSON
//! for scripts; one pixel's samples and accumulated functions (`files::pixel`); the
//! sample-count map of a file (`files::counts`).

use crate::args::{self, Failure};
use crate::calls::{done, with_monitor};
use crate::groups::{self, FlatCompressionName, Report, Volumes};
use crate::json::Json;
use crate::output::{self, out};
use crate::paths::{FlatFile, InFile};
use crate::progress::Progress;
use clap::{Args, ValueHint};
use deepcut::exr::{
    Compression, DeepImageState, FlatHeader, FlatType, LevelMode, LineOrder, PartHeader,
    PartSelector, Storage,
};
use deepcut::files::{self, FileDescription, FileOptions, PartDescription};
use deepcut::{SampleType, Window};
use std::time::Instant;

/// Per file and part: type, compression, channels, windows, header attributes, sample
/// statistics and depth range, whether the samples are tidy, and the objects the manifests
/// name.
///
/// The statistics (total, max and mean per pixel, volume share, nearest and farthest depth)
/// and tidiness (sorted, non-overlapping) are computed from the data, beside the file's
/// deepImageState; the manifests are objectID and OpenEXR's idManifest, with their ids.
/// --json writes all of it for scripts (the schema is in docs/cli.md); --pixel X,Y prints one
/// pixel's samples and its accumulated alpha and colour at each depth; --counts writes a flat
/// map of samples and volume samples per pixel (channels samples, volumes) of one file.
#[derive(Args, Clone, Debug)]
pub struct Info {
    /// The files to describe
    #[arg(value_name = "FILE", required = true, value_hint = ValueHint::FilePath)]
    pub inputs: Vec<InFile>,
    /// Describe only this part
    #[arg(long, value_name = "INDEX|NAME", value_parser = groups::part)]
    pub part: Option<PartSelector>,
    /// Decoding threads, 0 = every core
    #[arg(long, value_name = "N", value_parser = groups::threads)]
    pub threads: Option<usize>,
    /// Everything as one JSON document (schema in docs/cli.md)
    #[arg(long, conflicts_with_all = ["counts", "pixel"])]
    pub json: bool,
    /// Print pixel X,Y: its samples, and its accumulated alpha and colour at each depth
    #[arg(long, value_name = "X,Y", value_parser = args::pixel, conflicts_with = "counts")]
    pub pixel: Option<(i32, i32)>,
    #[command(flatten)]
    pub volumes: Volumes,
    /// Write the sample-count map of the one input (.exr or .png)
    #[arg(long, value_name = "COUNTS.exr", value_hint = ValueHint::FilePath)]
    pub counts: Option<FlatFile>,
    /// With --counts: FLOAT channels, which viewers show (oiiotool shows UINT ones black)
    #[arg(long, requires = "counts")]
    pub float: bool,
    /// With --counts: the compression of the map [default: zip]
    #[arg(long, value_enum, value_name = "NAME", requires = "counts")]
    pub compression: Option<FlatCompressionName>,
    /// With --counts: replace a read-only map (as cp --force)
    #[arg(long, requires = "counts")]
    pub force: bool,
    /// No progress, no summary
    #[arg(short, long)]
    pub quiet: bool,
}

impl Info {
    fn file_options(&self) -> FileOptions {
        let mut fo = groups::file_options(&[&self.volumes]);
        if let Some(p) = &self.part {
            fo.part = p.clone();
        }
        if let Some(t) = self.threads {
            fo.options.threads = t;
        }
        fo
    }
}

pub fn counts(a: &Info, counts: &FlatFile) -> Result<(), Failure> {
    if a.inputs.len() != 1 {
        return Err(args::usage("info", "--counts maps one file"));
    }
    let t = Instant::now();
    let mut fo = a.file_options();
    if a.float {
        fo.flat_type = Some(FlatType::Float);
    }
    if let Some(c) = a.compression {
        fo.flat_compression = c.into();
    }
    with_monitor(a.quiet, |m| files::counts(&a.inputs[0], counts, &fo, m))?;
    let what = format!("wrote the sample counts of {} to {counts}", a.inputs[0]);
    let report = Report {
        quiet: a.quiet,
        ..Report::default()
    };
    done(&report, t, what)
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

fn state_name(s: Option<DeepImageState>) -> Option<&'static str> {
    s.map(|s| match s {
        DeepImageState::Messy => "messy",
        DeepImageState::Sorted => "sorted",
        DeepImageState::NonOverlapping => "non-overlapping",
        DeepImageState::Tidy => "tidy",
    })
}

fn line_order_name(l: LineOrder) -> &'static str {
    match l {
        LineOrder::IncreasingY => "increasingY",
        LineOrder::DecreasingY => "decreasingY",
        LineOrder::RandomY => "randomY",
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

/// The header lines of a part: attributes beyond the windows and channels, in name order.
fn attribute_lines(h: &PartHeader) -> String {
    let mut s = String::new();
    s += &format!(
        "    attributes: lineOrder {}, pixelAspectRatio {}, screenWindowCenter {}, {}, \
         screenWindowWidth {}\n",
        line_order_name(h.line_order),
        h.pixel_aspect_ratio,
        h.screen_window_center[0],
        h.screen_window_center[1],
        h.screen_window_width
    );
    let mut attrs: Vec<_> = h.attributes.iter().collect();
    attrs.sort_by(|a, b| a.name.cmp(&b.name));
    for a in attrs {
        s += &format!("      {} ({}): {}\n", a.name, a.type_name, a.value());
    }
    s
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
    s += &attribute_lines(h);
    let state = state_name(h.deep_image_state).unwrap_or("absent");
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
    if let Some((near, far)) = st.depth_range {
        s += &format!("    depth: {near} (nearest Z) to {far} (farthest ZBack)\n");
    }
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

/// The text of one file, and the error that ended its reading, if one did (the header is
/// described first).
fn info_one(path: &str, fo: &FileOptions) -> Result<(String, Option<String>), Failure> {
    let run = |e: deepcut::Error| Failure::Run(e.message().to_string());
    match files::describe(path, &fo.part, fo.options.threads).map_err(run)? {
        FileDescription::Flat(headers) => Ok((describe_flat(path, &headers), None)),
        FileDescription::Deep { parts, described } => {
            let mut s = format!("{path}: {parts} part(s)\n");
            let mut error = None;
            for d in &described {
                s += &describe(d);
                s += &crate::manifests::manifest_text(&d.header);
                if let Some(e) = &d.unreadable {
                    error.get_or_insert_with(|| format!("{path}: {e}"));
                }
            }
            Ok((s, error))
        }
    }
}

pub fn info(a: &Info) -> Result<(), Failure> {
    if let Some(c) = &a.counts {
        return counts(a, c);
    }
    if let Some((x, y)) = a.pixel {
        return pixel(a, x, y);
    }
    if a.json {
        return json(a);
    }
    let fo = a.file_options();
    let progress = Progress::new(a.quiet);
    let mut failed = false;
    for path in &a.inputs {
        // Printing is all `info` does: with the reader gone, the other files need no reading.
        if output::closed() {
            break;
        }
        progress.stage(format!("reading {path}"), 0, 0);
        match info_one(path, &fo) {
            Ok((s, error)) => {
                out!("{s}")?;
                if let Some(m) = error {
                    progress.line(&format!("deepcut: {}", m.replace('\n', "; ")));
                    failed = true;
                }
            }
            Err(Failure::Run(m) | Failure::Usage(m)) => {
                progress.line(&format!("deepcut: {}", m.replace('\n', "; ")));
                failed = true;
            }
        }
    }
    drop(progress);
    // Already reported per file; the caller only needs the exit status.
    match failed {
        true => Err(Failure::Run(String::new())),
        false => Ok(()),
    }
}

/// `info --pixel X,Y`: the pixel's samples, then its accumulated values at each depth.
fn pixel(a: &Info, x: i32, y: i32) -> Result<(), Failure> {
    let fo = a.file_options();
    let mut text = String::new();
    for path in &a.inputs {
        let r = with_monitor(a.quiet, |m| files::pixel(path, x, y, &fo, m))?;
        let w = r.header.data_window;
        let inside = (w.x_min..=w.x_max).contains(&x) && (w.y_min..=w.y_max).contains(&y);
        let place = if inside {
            ""
        } else {
            " (outside the data window)"
        };
        text += &format!(
            "{path}: pixel {x},{y}{place}: {} samples\n",
            r.samples.len()
        );
        if !r.samples.is_empty() {
            text += &format!("  {:>6}", "sample");
            for c in &r.channels {
                text += &format!(" {c:>14}");
            }
            text.push('\n');
            for (i, s) in r.samples.iter().enumerate() {
                text += &format!("  {i:>6}");
                for v in s {
                    text += &format!(" {v:>14}");
                }
                text.push('\n');
            }
        }
        let Some((_, last)) = r.accumulated.last() else {
            continue;
        };
        text += "  accumulated, front to back (everything at and in front of each depth):\n";
        text += &format!("  {:>14}", "depth");
        for c in &last.channels {
            text += &format!(" {c:>14}");
        }
        text.push('\n');
        for (d, v) in &r.accumulated {
            text += &format!("  {d:>14}");
            for x in &v.values {
                text += &format!(" {:>14}", format!("{x:.9}"));
            }
            text.push('\n');
        }
    }
    out!("{text}")
}

fn window_json(w: &Window) -> Json {
    Json::Obj(vec![
        ("x_min", Json::Int(w.x_min.into())),
        ("y_min", Json::Int(w.y_min.into())),
        ("x_max", Json::Int(w.x_max.into())),
        ("y_max", Json::Int(w.y_max.into())),
        ("width", Json::Int(w.width() as i64)),
        ("height", Json::Int(w.height() as i64)),
    ])
}

fn channels_json<'a>(channels: impl Iterator<Item = (&'a str, SampleType)>) -> Json {
    Json::Arr(
        channels
            .map(|(n, t)| {
                Json::Obj(vec![
                    ("name", Json::str(n)),
                    ("type", Json::str(type_name(t))),
                ])
            })
            .collect(),
    )
}

fn attribute_json(a: &deepcut::exr::Attribute) -> Json {
    use deepcut::exr::AttributeValue as V;
    let value = match a.value() {
        V::Text(s) => Json::Str(s),
        V::Texts(v) => Json::Arr(v.into_iter().map(Json::Str).collect()),
        V::Int(i) => Json::Int(i),
        V::Float(x) => Json::Num(x),
        V::Ints(v) => Json::Arr(v.into_iter().map(Json::Int).collect()),
        V::Floats(v) => Json::Arr(v.into_iter().map(Json::Num).collect()),
        V::Bytes(n) => Json::Obj(vec![("bytes", Json::Int(n as i64))]),
    };
    Json::Obj(vec![
        ("name", Json::str(&a.name)),
        ("type", Json::str(&a.type_name)),
        ("value", value),
    ])
}

fn part_json(d: &PartDescription) -> Json {
    let h = &d.header;
    let tiles = match h.storage {
        Storage::DeepTiled(t) => Json::Obj(vec![
            ("x_size", Json::Int(t.x_size.into())),
            ("y_size", Json::Int(t.y_size.into())),
            (
                "levels",
                Json::str(match t.levels {
                    LevelMode::One => "one",
                    LevelMode::Mip => "mipmap",
                    LevelMode::Rip => "ripmap",
                }),
            ),
        ]),
        _ => Json::Null,
    };
    let stats = d.stats.as_ref();
    let samples = Json::or_null(stats, |st| {
        Json::Obj(vec![
            ("total", Json::Int(st.total as i64)),
            ("max_per_pixel", Json::Int(st.max as i64)),
            ("mean_per_pixel", Json::Num(st.mean())),
            ("pixels", Json::Int(st.pixels as i64)),
            ("volumes", Json::Int(st.volumes as i64)),
        ])
    });
    let depth = Json::or_null(stats.and_then(|s| s.depth_range), |(near, far)| {
        Json::Obj(vec![
            ("min", Json::Num(near.into())),
            ("max", Json::Num(far.into())),
        ])
    });
    let tidy = Json::or_null(stats, |st| {
        Json::Obj(vec![
            (
                "tidy",
                if st.has_depth {
                    Json::Bool(st.tidy())
                } else {
                    Json::Null
                },
            ),
            ("unsorted_pixels", Json::Int(st.unsorted as i64)),
            ("overlapping_pixels", Json::Int(st.overlapping as i64)),
            ("coincident_pixels", Json::Int(st.coincident as i64)),
        ])
    });
    let objects = Json::or_null(crate::manifests::distinct_objects(h), |(o, _)| {
        Json::Arr(
            o.into_iter()
                .map(|(name, id)| {
                    Json::Obj(vec![
                        ("id", Json::Int(id.into())),
                        ("name", Json::Str(name)),
                    ])
                })
                .collect(),
        )
    });
    Json::Obj(vec![
        ("index", Json::Int(d.index as i64)),
        ("name", Json::or_null(h.name.as_deref(), Json::str)),
        (
            "type",
            Json::str(
                storage_name(&h.storage)
                    .split(' ')
                    .next()
                    .unwrap_or_default(),
            ),
        ),
        ("tiles", tiles),
        ("compression", Json::str(compression_name(h.compression))),
        ("data_window", window_json(&h.data_window)),
        ("display_window", window_json(&h.display_window)),
        ("line_order", Json::str(line_order_name(h.line_order))),
        ("pixel_aspect_ratio", Json::Num(h.pixel_aspect_ratio.into())),
        (
            "screen_window_center",
            Json::Arr(
                h.screen_window_center
                    .iter()
                    .map(|&c| Json::Num(c.into()))
                    .collect(),
            ),
        ),
        (
            "screen_window_width",
            Json::Num(h.screen_window_width.into()),
        ),
        ("chunk_count", Json::Int(h.chunk_count as i64)),
        (
            "channels",
            channels_json(h.channels.iter().map(|c| (c.name.as_str(), c.sample_type))),
        ),
        (
            "deep_image_state",
            Json::or_null(state_name(h.deep_image_state), Json::str),
        ),
        (
            "volume_model",
            Json::or_null(h.volume_model, |m| Json::str(m.name())),
        ),
        ("samples", samples),
        ("depth", depth),
        ("tidy", tidy),
        ("objects", objects),
        (
            "attributes",
            Json::Arr(h.attributes.iter().map(attribute_json).collect()),
        ),
        ("error", Json::or_null(d.unreadable.as_deref(), Json::str)),
    ])
}

fn flat_part_json(i: usize, h: &FlatHeader) -> Json {
    Json::Obj(vec![
        ("index", Json::Int(i as i64)),
        ("name", Json::or_null(h.name.as_deref(), Json::str)),
        (
            "type",
            Json::str(if h.tiled {
                "tiledimage"
            } else {
                "scanlineimage"
            }),
        ),
        ("compression", Json::str(&h.compression)),
        ("data_window", window_json(&h.data_window)),
        (
            "channels",
            channels_json(h.channels.iter().map(|(n, t)| (n.as_str(), *t))),
        ),
    ])
}

/// `info --json`: one document for every file (schema in docs/cli.md).
fn json(a: &Info) -> Result<(), Failure> {
    let fo = a.file_options();
    let mut docs = Vec::new();
    let mut failed = false;
    for path in &a.inputs {
        let mut fields = vec![("path", Json::str(path.as_str()))];
        match files::describe(path, &fo.part, fo.options.threads) {
            Ok(FileDescription::Flat(headers)) => {
                fields.push(("deep", Json::Bool(false)));
                fields.push(("part_count", Json::Int(headers.len() as i64)));
                let parts = headers
                    .iter()
                    .enumerate()
                    .map(|(i, h)| flat_part_json(i, h));
                fields.push(("parts", Json::Arr(parts.collect())));
                fields.push(("error", Json::Null));
            }
            Ok(FileDescription::Deep { parts, described }) => {
                let error = described.iter().find_map(|d| d.unreadable.clone());
                failed |= error.is_some();
                fields.push(("deep", Json::Bool(true)));
                fields.push(("part_count", Json::Int(parts as i64)));
                fields.push((
                    "parts",
                    Json::Arr(described.iter().map(part_json).collect()),
                ));
                fields.push(("error", Json::or_null(error, Json::Str)));
            }
            Err(e) => {
                failed = true;
                fields.push(("error", Json::str(e.message())));
            }
        }
        docs.push(Json::Obj(fields));
    }
    let mut text = String::new();
    Json::Obj(vec![("files", Json::Arr(docs))]).write(&mut text, 0);
    out!("{text}\n")?;
    match failed {
        true => Err(Failure::Run(String::new())),
        false => Ok(()),
    }
}
