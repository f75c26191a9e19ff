//! Writing single-part deep files: header, offset table and one chunk per scanline (or per
//! tile, [`super::tiles`]; both assembled by [`super::encode`]), the chunks encoded in
//! parallel; channels in name byte order, each in its own type; the attributes of an input
//! header carried through when asked.

use super::bytes::{put_i32, put_u64};
use super::compression::Compression;
use super::encode::{assemble_chunk, put_samples, ChunkBuffers};
use super::header::{
    tiles_in_level, type_size, write_single_part_header, Attribute, ChannelInfo, DeepImageState,
    LevelMode, LineOrder, PartHeader, Storage, TileDescription,
};
use super::read::DeepPart;
use super::tiles::encode_tile_rows;
use crate::channel::{Channel, ChannelData, SampleType};
use crate::error::{Error, ErrorKind, Result};
use crate::image::DeepImage;
use crate::options::Model;
use crate::window::Window;
use std::path::Path;

/// How to write a deep file.
#[derive(Clone, Debug, PartialEq)]
pub struct WriteOptions {
    /// `compression` of every chunk; ZIPS (one scanline per chunk) by default.
    pub compression: Compression,
    /// `displayWindow`; the data window when `None`.
    pub display_window: Option<Window>,
    /// `deepImageState` to record (only claim what is true), none when `None`.
    pub deep_image_state: Option<DeepImageState>,
    /// `deepcutVolumeModel` to record: the model the samples are meant to be read with.
    pub volume_model: Option<Model>,
    /// Worker threads for encoding (0: all cores); the bytes do not depend on it.
    pub threads: usize,
    /// Tiles of this width and height (one level) instead of scanlines.
    pub tile_size: Option<(u32, u32)>,
    /// Attributes carried from an input's header.
    pub carried: Carried,
}

impl Default for WriteOptions {
    fn default() -> Self {
        WriteOptions {
            compression: Compression::Zips,
            display_window: None,
            deep_image_state: None,
            volume_model: None,
            threads: 0,
            tile_size: None,
            carried: Carried::default(),
        }
    }
}

/// What an output takes from an input's header besides the display window: the part name,
/// the screen attributes and every attribute deepcut does not compute itself (custom ones,
/// `idManifest`, any type), as stored, but for claims about the input's sample order (any
/// attribute of type `deepImageState`, such as OpenImageIO's `openexr:deepImageState`): an
/// output need not keep that order, and OpenEXR 3.5's Python module refuses the type.
#[derive(Clone, Debug, PartialEq)]
pub struct Carried {
    /// The part's `name`; none written when `None` (a multipart file needs one per part).
    pub name: Option<String>,
    /// `pixelAspectRatio`: a pixel's width over its height (1 by default).
    pub pixel_aspect_ratio: f32,
    /// `screenWindowCenter` (0, 0 by default).
    pub screen_window_center: [f32; 2],
    /// `screenWindowWidth` (1 by default).
    pub screen_window_width: f32,
    /// Every other attribute to write as it was stored; reserved names are not carried.
    pub attributes: Vec<Attribute>,
}

/// The type of sample-order claims, not carried under any name.
const STATE_TYPE: &str = "deepImageState";

impl Default for Carried {
    fn default() -> Self {
        Carried {
            name: None,
            pixel_aspect_ratio: 1.0,
            screen_window_center: [0.0, 0.0],
            screen_window_width: 1.0,
            attributes: Vec::new(),
        }
    }
}

impl Carried {
    /// Everything `h` has to carry.
    pub fn from_header(h: &PartHeader) -> Carried {
        Carried {
            name: h.name.clone(),
            pixel_aspect_ratio: h.pixel_aspect_ratio,
            screen_window_center: h.screen_window_center,
            screen_window_width: h.screen_window_width,
            attributes: h
                .attributes
                .iter()
                .filter(|a| a.type_name != STATE_TYPE)
                .cloned()
                .collect(),
        }
    }
}

/// Writes `image` to `path` as a single-part deep scanline file.
pub fn write_deep(path: impl AsRef<Path>, image: &DeepImage, options: &WriteOptions) -> Result<()> {
    save(path.as_ref(), &write_deep_to_vec(image, options)?)
}

/// The bytes of `image` as a single-part deep scanline file; `deepcutVolumeModel` records
/// the options' model, else the image's when it is linear (files without one read exponential).
pub fn write_deep_to_vec(image: &DeepImage, options: &WriteOptions) -> Result<Vec<u8>> {
    let w = image.window();
    let mut header = base_header(w, options)?;
    header.volume_model = options
        .volume_model
        .or(image.volume_model().filter(|m| *m == Model::Linear));
    encode(header, image.offsets(), image.channels(), options)
}

/// The bytes of a decoded part (any channels) as a single-part deep scanline file, keeping
/// its name, windows, screen attributes and recorded volume model (unless `options` record
/// one); `options` choose compression and state.
pub fn write_deep_part_to_vec(part: &DeepPart, options: &WriteOptions) -> Result<Vec<u8>> {
    let h = part.header();
    let options = WriteOptions {
        carried: Carried::from_header(h),
        ..options.clone()
    };
    let mut header = base_header(part.window(), &options)?;
    header.display_window = options.display_window.unwrap_or(h.display_window);
    header.volume_model = options.volume_model.or(h.volume_model);
    encode(header, part.offsets(), part.channels(), &options)
}

/// Writes a decoded part to `path` (see [`write_deep_part_to_vec`]).
pub fn write_deep_part(
    path: impl AsRef<Path>,
    part: &DeepPart,
    options: &WriteOptions,
) -> Result<()> {
    save(path.as_ref(), &write_deep_part_to_vec(part, options)?)
}

/// Through a temporary file and a rename: a crash never leaves a truncated file.
fn save(path: &Path, bytes: &[u8]) -> Result<()> {
    crate::output_file::write_atomically(path, bytes)
}

pub(crate) fn base_header(w: Window, o: &WriteOptions) -> Result<PartHeader> {
    let (storage, chunk_count) = match o.tile_size {
        None => (Storage::DeepScanline, w.height()),
        Some((x_size, y_size)) => {
            if x_size == 0 || y_size == 0 || x_size > i32::MAX as u32 || y_size > i32::MAX as u32 {
                return Err(Error::invalid_argument(format!(
                    "tiles of {x_size} x {y_size} pixels"
                )));
            }
            let t = TileDescription {
                x_size,
                y_size,
                levels: LevelMode::One,
                round_up: false,
            };
            let (nx, ny) = tiles_in_level(&w, &t, 0, 0);
            let n = usize::try_from(nx.saturating_mul(ny))
                .ok()
                .filter(|&n| n <= i32::MAX as usize)
                .ok_or_else(|| Error::invalid_argument("too many tiles for an OpenEXR file"))?;
            (Storage::DeepTiled(t), n)
        }
    };
    let c = &o.carried;
    Ok(PartHeader {
        name: c.name.clone(),
        storage,
        compression: o.compression,
        line_order: LineOrder::IncreasingY,
        data_window: w,
        display_window: o.display_window.unwrap_or(w),
        pixel_aspect_ratio: c.pixel_aspect_ratio,
        screen_window_center: c.screen_window_center,
        screen_window_width: c.screen_window_width,
        deep_image_state: o.deep_image_state,
        volume_model: o.volume_model,
        channels: Vec::new(),
        chunk_count,
        attributes: c.attributes.clone(),
    })
}

/// Encodes header, offset table and chunks; `channels` in any order (sorted here).
fn encode(
    header: PartHeader,
    offsets: &[usize],
    channels: &[Channel],
    options: &WriteOptions,
) -> Result<Vec<u8>> {
    let (sorted, header) = prepare(header, offsets, channels)?;
    let head = write_single_part_header(&header)?;
    let w = header.data_window;
    let chunks = encode_chunks(&header, 0, offsets, &sorted, options.threads)?;
    let table_len = chunks.len() * 8;
    let body: usize = chunks.iter().map(Vec::len).sum();
    let mut out = Vec::new();
    out.try_reserve_exact(head.len() + table_len + body)
        .map_err(|_| Error::new(ErrorKind::OutOfMemory, "cannot hold the encoded file"))?;
    out.extend_from_slice(&head);
    debug_assert_eq!(chunks.len(), header.chunk_count);
    let _ = w;
    let mut at = (head.len() + table_len) as u64;
    for c in &chunks {
        put_u64(&mut out, at);
        at += c.len() as u64;
    }
    for c in &chunks {
        out.extend_from_slice(c);
    }
    Ok(out)
}

/// Checks `channels` against the window and the sample count, and sorts them into the file's
/// order (name bytes), recording them in `header`.
pub(crate) fn prepare<'a>(
    mut header: PartHeader,
    offsets: &[usize],
    channels: &'a [Channel],
) -> Result<(Vec<&'a Channel>, PartHeader)> {
    if header.data_window.is_empty() {
        return Err(Error::invalid_argument(
            "OpenEXR cannot store an empty data window",
        ));
    }
    let sorted = sorted_channels(offsets, channels)?;
    header.channels = sorted
        .iter()
        .map(|c| ChannelInfo {
            name: c.name.clone(),
            sample_type: c.sample_type,
        })
        .collect();
    Ok((sorted, header))
}

/// `channels` in name byte order, refusing duplicates and data that do not match their type
/// or the sample count `offsets` end with.
pub(crate) fn sorted_channels<'a>(
    offsets: &[usize],
    channels: &'a [Channel],
) -> Result<Vec<&'a Channel>> {
    let mut sorted: Vec<&Channel> = channels.iter().collect();
    sorted.sort_by(|a, b| a.name.as_bytes().cmp(b.name.as_bytes()));
    if let Some(p) = sorted.windows(2).find(|p| p[0].name == p[1].name) {
        return Err(Error::invalid_argument(format!(
            "channel {} appears twice",
            p[0].name
        )));
    }
    for c in &sorted {
        let ok = matches!(
            (c.sample_type, &c.data),
            (SampleType::Uint, ChannelData::Uint(_))
                | (SampleType::Half | SampleType::Float, ChannelData::Float(_))
        );
        if !ok || c.data.len() != *offsets.last().unwrap_or(&0) {
            return Err(Error::invalid_argument(format!(
                "channel {}: data do not match its type or the sample counts",
                c.name
            )));
        }
    }
    Ok(sorted)
}

/// The chunks of rows `first_row..` of `header`'s window (from its top): one per scanline, or
/// the tiles of whole rows of tiles (`first_row` then starts one), in table order.
pub(crate) fn encode_chunks(
    header: &PartHeader,
    first_row: usize,
    offsets: &[usize],
    channels: &[&Channel],
    threads: usize,
) -> Result<Vec<Vec<u8>>> {
    match header.storage {
        Storage::DeepTiled(t) => {
            let band = first_row / t.y_size as usize;
            encode_tile_rows(header, band, offsets, channels, threads)
        }
        _ => encode_rows(header, first_row, offsets, channels, threads),
    }
}

/// The chunks of rows `first_row..` of `header`'s window (from its top), one per scanline,
/// encoded in parallel; `offsets` and `channels` hold just those rows.
pub(crate) fn encode_rows(
    header: &PartHeader,
    first_row: usize,
    offsets: &[usize],
    channels: &[&Channel],
    threads: usize,
) -> Result<Vec<Vec<u8>>> {
    let w = header.data_window;
    let width = w.width();
    let compression = header.compression;
    let rows: Vec<usize> = (0..(offsets.len() - 1) / width).collect();
    crate::parallel::try_map(threads, rows, ChunkBuffers::default, |b, row| {
        let px = &offsets[row * width..=(row + 1) * width];
        let y = w.y_min + (first_row + row) as i32;
        encode_row(y, px, channels, compression, b)
    })
}

/// One scanline chunk: y, the three sizes, the packed count table and packed sample data.
fn encode_row(
    y: i32,
    px: &[usize],
    channels: &[&Channel],
    compression: Compression,
    b: &mut ChunkBuffers,
) -> Result<Vec<u8>> {
    let (first, last) = (px[0], px[px.len() - 1]);
    let n = last - first;
    let bps: usize = channels.iter().map(|c| type_size(c.sample_type)).sum();
    let too_big = || {
        Error::unsupported(format!(
            "row {y} holds more sample data than an OpenEXR chunk can (INT32_MAX bytes)"
        ))
    };
    let data_len = n.checked_mul(bps).filter(|&b| b <= i32::MAX as usize);
    let data_len = data_len.ok_or_else(too_big)?;
    b.raw.clear();
    for &o in &px[1..] {
        put_i32(&mut b.raw, (o - first) as i32);
    }
    Ok(assemble_chunk(
        &[y],
        0,
        data_len,
        compression,
        b,
        |raw, bits| put_samples(raw, channels, first..last, bits),
    ))
}
