//! Deep part headers: the attributes deepcut needs, parsed with bounds checks from the raw
//! bytes (the exr crate drops `deepImageState` and unknown compression ids), and written back.

use super::bytes::{format_error, put_f32, put_i32, Cursor};
use super::compression::Compression;
use crate::channel::SampleType;
use crate::error::{Error, Result};
use crate::options::Model;
use crate::window::Window;

/// File version word flags (OpenEXR file layout).
pub(crate) const FLAG_TILED: u32 = 0x200;
pub(crate) const FLAG_LONG_NAMES: u32 = 0x400;
pub(crate) const FLAG_DEEP: u32 = 0x800;
pub(crate) const FLAG_MULTIPART: u32 = 0x1000;
pub(crate) const MAGIC: [u8; 4] = [0x76, 0x2f, 0x31, 0x01];

/// How a part stores its pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Storage {
    /// `deepscanline`: one scanline per chunk.
    DeepScanline,
    /// `deeptile`, with its tile description.
    DeepTiled(TileDescription),
    /// A flat (`scanlineimage` or `tiledimage`) part of a multipart file: listed, not read.
    Flat,
}

/// Tile size and mip/rip levels of a tiled part (only level 0 is read).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TileDescription {
    /// Tile width in pixels, at least 1.
    pub x_size: u32,
    /// Tile height in pixels, at least 1.
    pub y_size: u32,
    /// Which reduced-resolution levels the part holds.
    pub levels: LevelMode,
    /// True when level sizes round up (OpenEXR ROUND_UP), false for ROUND_DOWN.
    pub round_up: bool,
}

/// Whether a tiled part holds reduced-resolution levels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LevelMode {
    /// `ONE_LEVEL`: the full resolution only.
    One,
    /// `MIPMAP_LEVELS`: levels halving width and height together.
    Mip,
    /// `RIPMAP_LEVELS`: levels halving width and height independently.
    Rip,
}

/// The order in which chunks were written (the offset table is always in y order).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LineOrder {
    /// `INCREASING_Y`: from the top row (`y_min`) down; the default, and what deepcut writes.
    IncreasingY,
    /// `DECREASING_Y`: from the bottom row (`y_max`) up.
    DecreasingY,
    /// `RANDOM_Y`: in any order (which OpenEXR allows for tiled parts only).
    RandomY,
}

/// The optional `deepImageState` claim about sample order; files may lie about it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DeepImageState {
    /// No claim: samples may be in any order and overlap.
    Messy,
    /// Each pixel's samples in (Z, ZBack) order; they may overlap.
    Sorted,
    /// No two samples of a pixel overlap in depth; they may be in any order.
    NonOverlapping,
    /// Sorted and non-overlapping.
    Tidy,
}

impl DeepImageState {
    /// The value OpenEXR stores for this state.
    pub fn id(self) -> u8 {
        match self {
            DeepImageState::Messy => 0,
            DeepImageState::Sorted => 1,
            DeepImageState::NonOverlapping => 2,
            DeepImageState::Tidy => 3,
        }
    }
}

/// The name and the type name of the `deepImageState` attribute.
const STATE: &str = "deepImageState";

/// One channel as the header lists it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ChannelInfo {
    /// The channel's name, as stored.
    pub name: String,
    /// The channel's storage type (`pixelType`).
    pub sample_type: SampleType,
}

/// The header of one part, with the attributes deep reading and writing need.
#[derive(Clone, Debug, PartialEq)]
pub struct PartHeader {
    /// `name`; required in multipart files only.
    pub name: Option<String>,
    /// `type` and `tiles`: scanline or tiled, deep or flat.
    pub storage: Storage,
    /// `compression`: how each chunk is compressed.
    pub compression: Compression,
    /// `lineOrder`: the order the chunks were written in.
    pub line_order: LineOrder,
    /// `dataWindow`: the pixels the part holds.
    pub data_window: Window,
    /// `displayWindow`: the frame the image is meant to be seen in (the data window when
    /// absent).
    pub display_window: Window,
    /// `pixelAspectRatio`: a pixel's width over its height (1 when absent).
    pub pixel_aspect_ratio: f32,
    /// `screenWindowCenter`: the centre of the screen window of the projection that made the
    /// image (0, 0 when absent).
    pub screen_window_center: [f32; 2],
    /// `screenWindowWidth`: the width of that screen window (1 when absent).
    pub screen_window_width: f32,
    /// `deepImageState` when present (absent means messy).
    pub deep_image_state: Option<DeepImageState>,
    /// `deepcutVolumeModel`: the volume model the samples are meant to be read with, when
    /// recorded (absent: the reader decides; OpenEXR's own reading is exponential).
    pub volume_model: Option<Model>,
    /// Channels in name byte order, the order of the sample data.
    pub channels: Vec<ChannelInfo>,
    /// Entries of this part's offset table (all chunks, all levels).
    pub chunk_count: usize,
    /// Every other attribute of the header (custom ones, `idManifest`, any type), as stored,
    /// in file order: carried through to the files written from this part.
    pub attributes: Vec<Attribute>,
}

/// A header attribute kept as stored: its name, its type's name and its value's bytes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Attribute {
    /// The attribute's name, such as `comments`.
    pub name: String,
    /// Its type's name, such as `string` or `v2f`.
    pub type_name: String,
    /// Its value as stored in the file, without the size before it.
    pub value: Vec<u8>,
}

/// Attributes the writers compute themselves: never carried from an input.
const RESERVED: &[&str] = &[
    "channels",
    "chunkCount",
    "compression",
    "dataWindow",
    "deepImageState",
    "deepcutVolumeModel",
    "displayWindow",
    "lineOrder",
    "name",
    "pixelAspectRatio",
    "screenWindowCenter",
    "screenWindowWidth",
    "tiles",
    "type",
    "version",
];

impl Attribute {
    /// True when a writer computes this attribute itself (it is never carried).
    pub fn is_reserved(name: &str) -> bool {
        RESERVED.contains(&name)
    }
}

/// Bytes per sample of a channel type.
pub(crate) fn type_size(t: SampleType) -> usize {
    match t {
        SampleType::Half => 2,
        SampleType::Uint | SampleType::Float => 4,
    }
}

/// The parsed start of a file: flags, part headers, and where the offset tables begin.
pub(crate) struct FileHeader {
    pub multipart: bool,
    pub parts: Vec<PartHeader>,
    pub tables_start: usize,
}

/// Largest data window coordinate OpenEXR accepts (it keeps sizes within int range).
const MAX_COORD: i32 = i32::MAX / 2;

/// Parses magic, version and every part header of `bytes`.
pub(crate) fn read_file_header(bytes: &[u8]) -> Result<FileHeader> {
    let mut c = Cursor::new(bytes, 0);
    if c.take(4, "magic number")? != MAGIC {
        return Err(format_error("not an OpenEXR file (bad magic number)"));
    }
    let version = c.u32("version")?;
    if version & 0xff != 2 {
        return Err(Error::unsupported(format!(
            "OpenEXR file format version {} (deep data needs version 2)",
            version & 0xff
        )));
    }
    let flags = version & !0xff;
    if flags & !(FLAG_TILED | FLAG_LONG_NAMES | FLAG_DEEP | FLAG_MULTIPART) != 0 {
        return Err(Error::unsupported(format!(
            "unknown file feature flags {:#x}",
            flags
        )));
    }
    let multipart = flags & FLAG_MULTIPART != 0;
    let deep = flags & FLAG_DEEP != 0;
    if flags & FLAG_TILED != 0 && (deep || multipart) {
        return Err(format_error(
            "the single-part tiled flag cannot be combined with deep or multipart",
        ));
    }
    if !deep && !multipart {
        return Err(Error::unsupported(
            "a flat (not deep) OpenEXR file; deep reading needs deep data",
        ));
    }
    let mut parts = Vec::new();
    if multipart {
        loop {
            if c.remaining() == 0 {
                return Err(format_error("file ends inside the header list"));
            }
            if bytes[c.pos()] == 0 {
                c.take(1, "header list end")?;
                break;
            }
            parts.push(read_part_header(&mut c, true, false)?);
        }
        if parts.is_empty() {
            return Err(format_error("multipart file without parts"));
        }
    } else {
        parts.push(read_part_header(&mut c, false, false)?);
    }
    Ok(FileHeader {
        multipart,
        parts,
        tables_start: c.pos(),
    })
}

/// The header of the single-part flat file (scanlines or tiles) that starts `bytes`: its
/// windows and the attributes a deep file made from it carries.
pub(crate) fn read_flat_file_header(bytes: &[u8]) -> Result<PartHeader> {
    let mut c = Cursor::new(bytes, 0);
    if c.take(4, "magic number")? != MAGIC {
        return Err(format_error("not an OpenEXR file (bad magic number)"));
    }
    let version = c.u32("version")?;
    if version & 0xff != 2 {
        return Err(Error::unsupported(format!(
            "OpenEXR file format version {}",
            version & 0xff
        )));
    }
    if version & (FLAG_DEEP | FLAG_MULTIPART) != 0 {
        return Err(Error::invalid_argument(
            "a deep or multipart file, not a single-part flat one",
        ));
    }
    read_part_header(&mut c, false, true)
}

fn utf8(b: &[u8], what: &str) -> Result<String> {
    String::from_utf8(b.to_vec()).map_err(|_| format_error(format!("{what} is not UTF-8")))
}

fn read_window(v: &[u8], name: &str) -> Result<Window> {
    let mut c = Cursor::new(v, 0);
    let w = Window::new(c.i32(name)?, c.i32(name)?, c.i32(name)?, c.i32(name)?);
    let ok = |v: i32| (-MAX_COORD..=MAX_COORD).contains(&v);
    if w.is_empty() || ![w.x_min, w.y_min, w.x_max, w.y_max].into_iter().all(ok) {
        return Err(format_error(format!(
            "invalid {name} ({}, {}) - ({}, {})",
            w.x_min, w.y_min, w.x_max, w.y_max
        )));
    }
    Ok(w)
}

fn read_channels(v: &[u8]) -> Result<Vec<ChannelInfo>> {
    let mut c = Cursor::new(v, 0);
    let mut out: Vec<ChannelInfo> = Vec::new();
    loop {
        let name = c.cstr(255, "channel name")?;
        if name.is_empty() {
            break;
        }
        let name = utf8(name, "channel name")?;
        let sample_type = match c.i32("channel type")? {
            0 => SampleType::Uint,
            1 => SampleType::Half,
            2 => SampleType::Float,
            t => {
                return Err(format_error(format!(
                    "channel {name}: unknown pixel type {t}"
                )))
            }
        };
        c.take(4, "channel flags")?;
        let (xs, ys) = (c.i32("x sampling")?, c.i32("y sampling")?);
        if xs != 1 || ys != 1 {
            return Err(format_error(format!(
                "channel {name}: deep channels need x/y sampling 1, found {xs}/{ys}"
            )));
        }
        out.push(ChannelInfo { name, sample_type });
    }
    out.sort_by(|a, b| a.name.as_bytes().cmp(b.name.as_bytes()));
    if let Some(w) = out.windows(2).find(|w| w[0].name == w[1].name) {
        return Err(format_error(format!(
            "channel {} is listed twice",
            w[0].name
        )));
    }
    Ok(out)
}

/// Reads one header (attributes up to the terminating 0 byte).
/// One part's header; `flat_file`: the only part of a single-part flat file, which needs no
/// `type` attribute.
fn read_part_header(c: &mut Cursor, multipart: bool, flat_file: bool) -> Result<PartHeader> {
    let mut name = None;
    let mut kind = None;
    let mut tiles = None;
    let mut compression = None;
    let mut line_order = LineOrder::IncreasingY;
    let mut data_window = None;
    let mut display_window = None;
    let mut pixel_aspect_ratio = 1.0;
    let mut screen_window_center = [0.0, 0.0];
    let mut screen_window_width = 1.0;
    let mut deep_image_state = None;
    let mut volume_model = None;
    let mut channels = None;
    let mut chunk_count = None;
    let mut attributes = Vec::new();
    loop {
        let attr = c.cstr(255, "attribute name")?;
        if attr.is_empty() {
            break;
        }
        let ty = c.cstr(255, "attribute type")?;
        let size = c.i32("attribute size")?;
        let size = usize::try_from(size)
            .map_err(|_| format_error(format!("attribute size {size} is negative")))?;
        let v = c.take(size, "an attribute value")?;
        let mut vc = Cursor::new(v, 0);
        let label = String::from_utf8_lossy(attr).into_owned();
        match (attr, ty) {
            (b"channels", b"chlist") => channels = Some(read_channels(v)?),
            (b"compression", b"compression") => compression = Some(vc.u8(&label)?),
            (b"dataWindow", b"box2i") => data_window = Some(read_window(v, "dataWindow")?),
            (b"displayWindow", b"box2i") => display_window = Some(read_window(v, "displayWindow")?),
            (b"lineOrder", b"lineOrder") => {
                line_order = match vc.u8(&label)? {
                    0 => LineOrder::IncreasingY,
                    1 => LineOrder::DecreasingY,
                    2 => LineOrder::RandomY,
                    o => return Err(format_error(format!("unknown line order {o}"))),
                }
            }
            (b"pixelAspectRatio", b"float") => pixel_aspect_ratio = vc.f32(&label)?,
            (b"screenWindowCenter", b"v2f") => {
                screen_window_center = [vc.f32(&label)?, vc.f32(&label)?]
            }
            (b"screenWindowWidth", b"float") => screen_window_width = vc.f32(&label)?,
            (b"type", b"string") => kind = Some(v.to_vec()),
            (b"name", b"string") => name = Some(utf8(v, "part name")?),
            (b"chunkCount", b"int") => chunk_count = Some(vc.i32(&label)?),
            (b"tiles", b"tiledesc") => {
                let (x_size, y_size, mode) = (vc.u32(&label)?, vc.u32(&label)?, vc.u8(&label)?);
                let levels = match mode & 0xf {
                    0 => LevelMode::One,
                    1 => LevelMode::Mip,
                    2 => LevelMode::Rip,
                    m => return Err(format_error(format!("unknown tile level mode {m}"))),
                };
                if mode >> 4 > 1 {
                    return Err(format_error(format!(
                        "unknown tile rounding mode {}",
                        mode >> 4
                    )));
                }
                let max = (MAX_COORD as u32) + 1;
                if x_size == 0 || y_size == 0 || x_size > max || y_size > max {
                    return Err(format_error(format!(
                        "invalid tile size {x_size} × {y_size}"
                    )));
                }
                tiles = Some(TileDescription {
                    x_size,
                    y_size,
                    levels,
                    round_up: mode >> 4 == 1,
                });
            }
            (b"deepImageState", b"deepImageState") => {
                deep_image_state = Some(match vc.u8(&label)? {
                    0 => DeepImageState::Messy,
                    1 => DeepImageState::Sorted,
                    2 => DeepImageState::NonOverlapping,
                    3 => DeepImageState::Tidy,
                    s => return Err(format_error(format!("unknown deepImageState {s}"))),
                })
            }
            (VOLUME_MODEL, b"string") => volume_model = Some(read_volume_model(v)?),
            _ => {
                let name = String::from_utf8_lossy(attr).into_owned();
                if !Attribute::is_reserved(&name) {
                    attributes.push(Attribute {
                        name,
                        type_name: String::from_utf8_lossy(ty).into_owned(),
                        value: v.to_vec(),
                    });
                }
            }
        }
    }
    let missing = |what: &str| format_error(format!("the header has no {what} attribute"));
    let data_window = data_window.ok_or_else(|| missing("dataWindow"))?;
    let display_window = display_window.unwrap_or(data_window);
    let channels = channels.ok_or_else(|| missing("channels"))?;
    let compression_id = compression.ok_or_else(|| missing("compression"))?;
    let storage = match kind.as_deref() {
        Some(b"deepscanline") => Storage::DeepScanline,
        Some(b"deeptile") => Storage::DeepTiled(tiles.ok_or_else(|| missing("tiles"))?),
        Some(b"scanlineimage") | Some(b"tiledimage") if multipart || flat_file => Storage::Flat,
        None if flat_file => Storage::Flat,
        Some(other) => {
            return Err(format_error(format!(
                "part type {:?} is not deepscanline or deeptile",
                String::from_utf8_lossy(other)
            )))
        }
        None => return Err(missing("type")),
    };
    if multipart && name.is_none() {
        return Err(missing("name (required in multipart files)"));
    }
    let compression = match storage {
        // A flat part may use any compression; it is never decoded here.
        Storage::Flat => Compression::from_id(compression_id).unwrap_or(Compression::None),
        _ => Compression::from_id(compression_id)?,
    };
    let computed = match storage {
        Storage::DeepScanline => Some(data_window.height()),
        Storage::DeepTiled(t) => Some(tile_chunk_count(&data_window, &t)?),
        Storage::Flat => None,
    };
    let chunk_count = match (chunk_count, computed) {
        (Some(n), Some(m)) if usize::try_from(n).ok() != Some(m) => {
            return Err(format_error(format!(
                "chunkCount {n} does not match the {m} chunks of the data window"
            )))
        }
        (_, Some(m)) => m,
        (Some(n), None) => {
            usize::try_from(n).map_err(|_| format_error(format!("chunkCount {n} is negative")))?
        }
        (None, None) => return Err(missing("chunkCount (required in multipart files)")),
    };
    Ok(PartHeader {
        name,
        storage,
        compression,
        line_order,
        data_window,
        display_window,
        pixel_aspect_ratio,
        screen_window_center,
        screen_window_width,
        deep_image_state,
        volume_model,
        channels,
        chunk_count,
        attributes,
    })
}

/// Name of the string attribute recording the volume model.
const VOLUME_MODEL: &[u8] = b"deepcutVolumeModel";

/// The model a `deepcutVolumeModel` value names; any other value is an error, since guessing
/// would composite the samples with the wrong curve.
fn read_volume_model(v: &[u8]) -> Result<Model> {
    std::str::from_utf8(v)
        .ok()
        .and_then(Model::from_name)
        .ok_or_else(|| {
            format_error(format!(
                "unknown deepcutVolumeModel {:?} (expected linear or exponential)",
                String::from_utf8_lossy(v)
            ))
        })
}

/// Size of level `l` of an axis of `full` pixels (OpenEXR levelSize).
fn level_size(full: u64, l: u32, round_up: bool) -> u64 {
    let d = 1u64 << l;
    let s = if round_up { full.div_ceil(d) } else { full / d };
    s.max(1)
}

/// Number of levels of an axis of `full` pixels (OpenEXR roundLog2 + 1).
fn level_count(full: u64, round_up: bool) -> u32 {
    let floor = 63 - full.leading_zeros();
    let log = if round_up && !full.is_power_of_two() {
        floor + 1
    } else {
        floor
    };
    log + 1
}

/// The number of tiles of level (`lx`, `ly`) as (x count, y count).
pub(crate) fn tiles_in_level(w: &Window, t: &TileDescription, lx: u32, ly: u32) -> (u64, u64) {
    let lw = level_size(w.width() as u64, lx, t.round_up);
    let lh = level_size(w.height() as u64, ly, t.round_up);
    (
        lw.div_ceil(u64::from(t.x_size)),
        lh.div_ceil(u64::from(t.y_size)),
    )
}

/// The offset-table length of a deep tiled part: tiles of every level.
fn tile_chunk_count(w: &Window, t: &TileDescription) -> Result<usize> {
    let (wx, wy) = (w.width() as u64, w.height() as u64);
    let mut total = 0u64;
    let mut add = |lx, ly| {
        let (nx, ny) = tiles_in_level(w, t, lx, ly);
        total = total.saturating_add(nx.saturating_mul(ny));
    };
    match t.levels {
        LevelMode::One => add(0, 0),
        LevelMode::Mip => {
            for l in 0..level_count(wx.max(wy), t.round_up) {
                add(l, l)
            }
        }
        LevelMode::Rip => {
            for ly in 0..level_count(wy, t.round_up) {
                for lx in 0..level_count(wx, t.round_up) {
                    add(lx, ly)
                }
            }
        }
    }
    usize::try_from(total).map_err(|_| Error::overflow("tile count"))
}

/// Appends one attribute: name, type, size, value.
fn put_attr(out: &mut Vec<u8>, name: &str, ty: &str, value: &[u8]) {
    out.extend_from_slice(name.as_bytes());
    out.push(0);
    out.extend_from_slice(ty.as_bytes());
    out.push(0);
    put_i32(out, value.len() as i32);
    out.extend_from_slice(value);
}

fn window_bytes(w: &Window) -> Vec<u8> {
    let mut v = Vec::with_capacity(16);
    for x in [w.x_min, w.y_min, w.x_max, w.y_max] {
        put_i32(&mut v, x);
    }
    v
}

/// The channel list attribute of `channels` (in the order given, which must be name byte
/// order). Refuses names OpenEXR cannot store.
fn channel_list(channels: &[ChannelInfo]) -> Result<Vec<u8>> {
    let mut chlist = Vec::new();
    for ch in channels {
        let n = ch.name.len();
        if n == 0 || n > 255 || ch.name.as_bytes().contains(&0) {
            return Err(Error::invalid_argument(format!(
                "channel name {:?} cannot be stored (1 to 255 bytes, no NUL)",
                ch.name
            )));
        }
        chlist.extend_from_slice(ch.name.as_bytes());
        chlist.push(0);
        put_i32(
            &mut chlist,
            match crate::subpixel::file_type(&ch.name, ch.sample_type) {
                SampleType::Uint => 0,
                SampleType::Half => 1,
                SampleType::Float => 2,
            },
        );
        // pLinear 0 and three reserved bytes, then x and y sampling 1.
        chlist.extend_from_slice(&[0, 0, 0, 0]);
        put_i32(&mut chlist, 1);
        put_i32(&mut chlist, 1);
    }
    chlist.push(0);
    Ok(chlist)
}

/// An attribute as it is written: name, type and value bytes.
type Written = (String, String, Vec<u8>);

fn attr(name: &str, ty: &str, value: Vec<u8>) -> Written {
    (name.to_string(), ty.to_string(), value)
}

/// The attributes every scanline part carries, deep or flat: channels, chunkCount,
/// compression, both windows, lineOrder, the screen attributes and type.
fn common_attributes(h: &PartHeader, compression_id: u8, kind: &str) -> Result<Vec<Written>> {
    let chunk_count = i32::try_from(h.chunk_count)
        .map_err(|_| Error::invalid_argument("too many chunks for an OpenEXR file"))?;
    let mut center = Vec::new();
    put_f32(&mut center, h.screen_window_center[0]);
    put_f32(&mut center, h.screen_window_center[1]);
    let line_order = match h.line_order {
        LineOrder::IncreasingY => 0u8,
        LineOrder::DecreasingY => 1,
        LineOrder::RandomY => 2,
    };
    let float = |v: f32| v.to_le_bytes().to_vec();
    let mut out = vec![
        attr("channels", "chlist", channel_list(&h.channels)?),
        attr("chunkCount", "int", chunk_count.to_le_bytes().to_vec()),
        attr("compression", "compression", vec![compression_id]),
        attr("dataWindow", "box2i", window_bytes(&h.data_window)),
        attr("displayWindow", "box2i", window_bytes(&h.display_window)),
        attr("lineOrder", "lineOrder", vec![line_order]),
        attr("pixelAspectRatio", "float", float(h.pixel_aspect_ratio)),
        attr("screenWindowCenter", "v2f", center),
        attr("screenWindowWidth", "float", float(h.screen_window_width)),
        attr("type", "string", kind.as_bytes().to_vec()),
    ];
    for a in &h.attributes {
        if Attribute::is_reserved(&a.name) || out.iter().any(|w| w.0 == a.name) {
            continue;
        }
        if a.name.is_empty()
            || a.name.len() > 255
            || a.type_name.is_empty()
            || a.type_name.len() > 255
        {
            return Err(Error::invalid_argument(format!(
                "attribute {:?} of type {:?} cannot be stored (names of 1 to 255 bytes)",
                a.name, a.type_name
            )));
        }
        if i32::try_from(a.value.len()).is_err() {
            return Err(Error::invalid_argument(format!(
                "attribute {} is too large",
                a.name
            )));
        }
        out.push((a.name.clone(), a.type_name.clone(), a.value.clone()));
    }
    Ok(out)
}

/// True when a name of `h` or of `attrs` is longer than 31 bytes (OpenEXR's long-name flag).
fn long_names(h: &PartHeader, attrs: &[Written]) -> bool {
    h.channels.iter().any(|c| c.name.len() > 31)
        || h.name.as_ref().is_some_and(|n| n.len() > 31)
        || attrs.iter().any(|a| a.0.len() > 31 || a.1.len() > 31)
}

/// Appends a header: the attributes in name order and the terminating 0; returns where the
/// value of its `deepImageState`, if it has one, lies in `out`.
fn put_header(out: &mut Vec<u8>, mut attrs: Vec<Written>) -> Option<usize> {
    attrs.sort_by(|a, b| a.0.as_bytes().cmp(b.0.as_bytes()));
    let mut state = None;
    for (name, ty, value) in &attrs {
        put_attr(out, name, ty, value);
        if name == STATE {
            state = Some(out.len() - value.len());
        }
    }
    out.push(0);
    state
}

/// Magic, version word (2 with `flags`, plus 0x400 when a channel or part name is longer than
/// 31 bytes), the attributes in name order and the terminating 0.
fn single_part_bytes(h: &PartHeader, flags: u32, attrs: Vec<Written>) -> (Vec<u8>, Option<usize>) {
    let long = long_names(h, &attrs);
    let mut out = MAGIC.to_vec();
    let flags = 2 | flags | if long { FLAG_LONG_NAMES } else { 0 };
    out.extend_from_slice(&flags.to_le_bytes());
    let state = put_header(&mut out, attrs);
    (out, state)
}

/// The attributes of a deep part, scanline or tiled.
fn deep_attributes(h: &PartHeader) -> Result<Vec<Written>> {
    let kind = match h.storage {
        Storage::DeepTiled(_) => "deeptile",
        _ => "deepscanline",
    };
    let mut attrs = common_attributes(h, h.compression.id(), kind)?;
    attrs.push(attr("version", "int", 1i32.to_le_bytes().to_vec()));
    if let Storage::DeepTiled(t) = h.storage {
        let mut v = Vec::with_capacity(9);
        v.extend_from_slice(&t.x_size.to_le_bytes());
        v.extend_from_slice(&t.y_size.to_le_bytes());
        let levels = match t.levels {
            LevelMode::One => 0u8,
            LevelMode::Mip => 1,
            LevelMode::Rip => 2,
        };
        v.push(levels | (u8::from(t.round_up) << 4));
        attrs.push(attr("tiles", "tiledesc", v));
    }
    if let Some(s) = h.deep_image_state {
        attrs.push(attr(STATE, STATE, vec![s.id()]));
    }
    if let Some(m) = h.volume_model {
        attrs.push(attr(
            "deepcutVolumeModel",
            "string",
            m.name().as_bytes().to_vec(),
        ));
    }
    if let Some(n) = &h.name {
        attrs.push(attr("name", "string", n.as_bytes().to_vec()));
    }
    Ok(attrs)
}

/// The attributes of a flat scanline part of compression `compression_id`.
fn flat_attributes(h: &PartHeader, compression_id: u8) -> Result<Vec<Written>> {
    let mut attrs = common_attributes(h, compression_id, "scanlineimage")?;
    if let Some(n) = &h.name {
        attrs.push(attr("name", "string", n.as_bytes().to_vec()));
    }
    Ok(attrs)
}

/// The bytes of a single-part deep file (scanline or tiled) up to the offset table: magic,
/// version word (0x800, plus 0x400 for long names), attributes in name order, terminating 0.
pub(crate) fn write_single_part_header(h: &PartHeader) -> Result<Vec<u8>> {
    Ok(single_part_bytes(h, FLAG_DEEP, deep_attributes(h)?).0)
}

/// [`write_single_part_header`], with where its `deepImageState` value lies, if it has one.
pub(crate) fn write_single_part_header_at(h: &PartHeader) -> Result<(Vec<u8>, Option<usize>)> {
    Ok(single_part_bytes(h, FLAG_DEEP, deep_attributes(h)?))
}

/// The bytes of a multipart file up to its offset tables: magic, version word (0x1000, plus
/// 0x800 when a part is deep and 0x400 for long names), every part's header (deep or flat as
/// its storage says; each named, names distinct), the empty header that ends the list; with
/// where each part's `deepImageState` value lies, when it has one. A flat part `i` is of
/// OpenEXR compression `flat_ids[i]` (ZIP when not given).
pub(crate) fn write_multipart_header(
    parts: &[PartHeader],
    flat_ids: &[u8],
) -> Result<(Vec<u8>, Vec<Option<usize>>)> {
    let mut names: Vec<&str> = Vec::with_capacity(parts.len());
    for h in parts {
        let n = h.name.as_deref().ok_or_else(|| {
            Error::invalid_argument("every part of a multipart file needs a name")
        })?;
        if names.contains(&n) {
            return Err(Error::invalid_argument(format!(
                "two parts are named {n:?}"
            )));
        }
        names.push(n);
    }
    // OpenEXR refuses a multipart file whose parts differ in these.
    if let Some(h) = parts.iter().find(|h| {
        h.display_window != parts[0].display_window
            || h.pixel_aspect_ratio != parts[0].pixel_aspect_ratio
    }) {
        return Err(Error::invalid_argument(format!(
            "part {:?} differs from the first in displayWindow or pixelAspectRatio, which the \
             parts of a multipart file share",
            h.name.as_deref().unwrap_or_default()
        )));
    }
    let mut bodies = Vec::with_capacity(parts.len());
    let mut long = false;
    for (i, h) in parts.iter().enumerate() {
        let attrs = match h.storage {
            Storage::Flat => flat_attributes(h, flat_ids.get(i).copied().unwrap_or(3))?,
            _ => deep_attributes(h)?,
        };
        long |= long_names(h, &attrs);
        bodies.push(attrs);
    }
    let deep = parts.iter().any(|h| h.storage != Storage::Flat);
    let flags = 2
        | FLAG_MULTIPART
        | if deep { FLAG_DEEP } else { 0 }
        | if long { FLAG_LONG_NAMES } else { 0 };
    let mut out = MAGIC.to_vec();
    out.extend_from_slice(&flags.to_le_bytes());
    let mut states = Vec::with_capacity(parts.len());
    for attrs in bodies {
        states.push(put_header(&mut out, attrs));
    }
    out.push(0);
    Ok((out, states))
}

/// The bytes of a single-part flat scanline file up to the offset table, of OpenEXR
/// compression `compression_id`, with the attributes of `h` that flat files have (no deep
/// state, volume model or version).
pub(crate) fn write_flat_header(h: &PartHeader, compression_id: u8) -> Result<Vec<u8>> {
    Ok(single_part_bytes(h, 0, flat_attributes(h, compression_id)?).0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn level_counts_follow_openexr() {
        assert_eq!(level_count(1, false), 1);
        assert_eq!(level_count(8, false), 4);
        assert_eq!(level_count(9, false), 4);
        assert_eq!(level_count(9, true), 5);
        assert_eq!(level_size(9, 1, false), 4);
        assert_eq!(level_size(9, 1, true), 5);
        assert_eq!(level_size(9, 10, true), 1);
        let t = TileDescription {
            x_size: 4,
            y_size: 4,
            levels: LevelMode::Mip,
            round_up: false,
        };
        // 10 × 6: levels 10×6 (3×2 tiles), 5×3 (2×1), 2×1 (1×1), 1×1 (1×1).
        assert_eq!(tile_chunk_count(&Window::new(0, 0, 9, 5), &t).unwrap(), 10);
    }

    #[test]
    fn written_headers_parse_back() {
        let h = PartHeader {
            name: None,
            storage: Storage::DeepScanline,
            compression: Compression::Zips,
            line_order: LineOrder::IncreasingY,
            data_window: Window::new(-2, 3, 5, 9),
            display_window: Window::new(0, 0, 9, 9),
            pixel_aspect_ratio: 1.0,
            screen_window_center: [0.0, 0.0],
            screen_window_width: 1.0,
            deep_image_state: Some(DeepImageState::Tidy),
            volume_model: Some(Model::Linear),
            attributes: vec![Attribute {
                name: "comments".into(),
                type_name: "string".into(),
                value: b"kept".to_vec(),
            }],
            channels: vec![
                ChannelInfo {
                    name: "A".into(),
                    sample_type: SampleType::Half,
                },
                ChannelInfo {
                    name: "Z".into(),
                    sample_type: SampleType::Float,
                },
            ],
            chunk_count: 7,
        };
        let bytes = write_single_part_header(&h).unwrap();
        let f = read_file_header(&bytes).unwrap();
        assert!(!f.multipart);
        assert_eq!(f.tables_start, bytes.len());
        assert_eq!(f.parts, vec![h]);
    }
}
