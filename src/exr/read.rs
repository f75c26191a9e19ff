//! Reading deep parts: offset table → chunk headers → count tables (parallel) → offsets →
//! sample data (parallel, straight into the channel vectors), all sized from checked numbers.

use super::bytes::{format_error, Cursor};
use super::chunk::{
    decode_counts, decode_samples, locate, ChunkRef, Expected, OutSlice, PartData, Scratch,
};
use super::header::{read_file_header, tiles_in_level, type_size, PartHeader, Storage};
use crate::alloc::{filled, with_capacity};
use crate::channel::{Channel, ChannelData, SampleType};
use crate::error::{Error, ErrorKind, Result};
use crate::image::DeepImage;
use crate::options::Model;
use crate::validate::{Report, ValuePolicy};
use crate::window::Window;
use std::ops::Range;
use std::path::Path;

/// Which part of a file to read.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub enum PartSelector {
    /// The first deep part (the only one of a single-part file).
    #[default]
    FirstDeep,
    /// The part at this index in the file (0-based, flat parts counted).
    Index(usize),
    /// The part with this `name` attribute.
    Name(String),
}

/// One decoded deep part: its header, cumulative sample offsets and every channel (in name
/// order), whatever the channels are; [`DeepPart::to_image`] checks they make a deep image.
#[derive(Clone, Debug, PartialEq)]
pub struct DeepPart {
    index: usize,
    header: PartHeader,
    offsets: Vec<usize>,
    channels: Vec<Channel>,
}

impl DeepPart {
    /// The part's index in its file.
    pub fn index(&self) -> usize {
        self.index
    }

    /// The part's header attributes.
    pub fn header(&self) -> &PartHeader {
        &self.header
    }

    /// The volume model the file records for this part (`deepcutVolumeModel`), if any.
    pub fn volume_model(&self) -> Option<Model> {
        self.header.volume_model
    }

    /// The data window.
    pub fn window(&self) -> Window {
        self.header.data_window
    }

    /// Cumulative sample offsets, one per pixel (row-major) plus the total.
    pub fn offsets(&self) -> &[usize] {
        &self.offsets
    }

    /// Per-pixel sample counts, row-major.
    pub fn counts(&self) -> impl Iterator<Item = usize> + '_ {
        self.offsets.windows(2).map(|w| w[1] - w[0])
    }

    /// Total number of samples.
    pub fn total_samples(&self) -> usize {
        *self.offsets.last().unwrap_or(&0)
    }

    /// The channels in name byte order (the file's order), HALF values widened to f32.
    pub fn channels(&self) -> &[Channel] {
        &self.channels
    }

    /// A deep image of this part, refusing bad values (needs `Z` and an alpha).
    pub fn to_image(self) -> Result<DeepImage> {
        self.to_image_with(ValuePolicy::Reject).map(|(img, _)| img)
    }

    /// A deep image of this part under `policy`, with the report of repaired values.
    pub fn to_image_with(self, policy: ValuePolicy) -> Result<(DeepImage, Report)> {
        let names: Vec<&str> = self.channels.iter().map(|c| c.name.as_str()).collect();
        let label = self.label();
        let names = names.join(", ");
        let model = self.header.volume_model;
        DeepImage::from_offsets(self.header.data_window, self.offsets, self.channels, policy)
            .map(|(img, report)| (img.with_volume_model(model), report))
            .map_err(|e| {
                Error::new(
                    e.kind(),
                    format!("{label} (channels {names}) is not a deep image: {e}"),
                )
            })
    }

    /// Rows `rows` of this part (from its window's top) as a part of their own.
    pub(crate) fn crop_rows(self, rows: Range<usize>) -> DeepPart {
        let w = self.header.data_window;
        if rows.start == 0 && rows.end == w.height() {
            return self;
        }
        let width = w.width();
        let (p0, p1) = (rows.start * width, rows.end * width);
        let (s0, s1) = (self.offsets[p0], self.offsets[p1]);
        let offsets = self.offsets[p0..=p1].iter().map(|o| o - s0).collect();
        let channels = self
            .channels
            .into_iter()
            .map(|c| Channel {
                data: match c.data {
                    ChannelData::Float(v) => ChannelData::Float(v[s0..s1].to_vec()),
                    ChannelData::Uint(v) => ChannelData::Uint(v[s0..s1].to_vec()),
                },
                ..c
            })
            .collect();
        let mut header = self.header;
        header.data_window = Window::new(
            w.x_min,
            w.y_min + rows.start as i32,
            w.x_max,
            w.y_min + rows.end as i32 - 1,
        );
        DeepPart {
            index: self.index,
            header,
            offsets,
            channels,
        }
    }

    /// This part over rows `ys` (absolute, covering its own rows), the rows it lacks empty.
    pub(crate) fn pad_rows(self, ys: Range<i32>) -> Result<DeepPart> {
        let w = self.header.data_window;
        let width = w.width();
        let above = (w.y_min as i64 - ys.start as i64).max(0) as usize;
        let below = (ys.end as i64 - 1 - w.y_max as i64).max(0) as usize;
        if above == 0 && below == 0 {
            return Ok(self);
        }
        let total = self.total_samples();
        let mut offsets = with_capacity((above + below) * width + self.offsets.len())?;
        offsets.resize(above * width, 0);
        offsets.extend_from_slice(&self.offsets);
        offsets.resize(offsets.len() + below * width, total);
        let mut header = self.header;
        header.data_window = Window::new(w.x_min, ys.start, w.x_max, ys.end - 1);
        Ok(DeepPart {
            index: self.index,
            header,
            offsets,
            channels: self.channels,
        })
    }

    /// A part with `header`'s channels and no samples over its columns and rows `ys`.
    pub(crate) fn empty_rows(
        index: usize,
        header: &PartHeader,
        ys: Range<i32>,
    ) -> Result<DeepPart> {
        let mut header = header.clone();
        let w = header.data_window;
        header.data_window = Window::new(w.x_min, ys.start, w.x_max, ys.end - 1);
        let pixels = header.data_window.pixel_count()?;
        super::subpixel::check(&header.channels)?;
        let file_types = header.channels.clone();
        let mut channels: Vec<Channel> = super::subpixel::decode_types(&file_types)
            .iter()
            .map(|c| Channel {
                name: c.name.clone(),
                sample_type: c.sample_type,
                data: match c.sample_type {
                    SampleType::Uint => ChannelData::Uint(Vec::new()),
                    _ => ChannelData::Float(Vec::new()),
                },
            })
            .collect();
        let offsets = filled(pixels + 1, 0usize)?;
        super::subpixel::as_read(&mut header, &mut channels, &offsets, &file_types)?;
        Ok(DeepPart {
            index,
            header,
            offsets,
            channels,
        })
    }

    fn label(&self) -> String {
        match &self.header.name {
            Some(n) => format!("part {} ({n})", self.index),
            None => format!("part {}", self.index),
        }
    }
}

/// Every deep part of a file, in file order; flat parts of a multipart file are skipped.
#[derive(Clone, Debug, PartialEq)]
pub struct DeepFile {
    /// The deep parts, each with the index it has among all the file's parts.
    pub parts: Vec<DeepPart>,
}

/// Reads a whole file, refusing files larger than the memory limit.
pub(crate) fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    let io = |e: std::io::Error| Error::new(ErrorKind::Io, format!("{}: {e}", path.display()));
    let len = std::fs::metadata(path).map_err(io)?.len();
    if len > crate::memory_limit() {
        return Err(Error::new(
            ErrorKind::OutOfMemory,
            format!(
                "{}: {len} bytes exceed the memory limit of {} bytes",
                path.display(),
                crate::memory_limit()
            ),
        ));
    }
    std::fs::read(path).map_err(io)
}

/// The headers of every part of an in-memory file, without decoding any pixel.
pub fn read_headers(bytes: &[u8]) -> Result<Vec<PartHeader>> {
    Ok(read_file_header(bytes)?.parts)
}

/// Decodes every deep part of an in-memory file on `threads` workers (0: all cores).
pub fn read_deep_file_bytes(bytes: &[u8], threads: usize) -> Result<DeepFile> {
    let file = read_file_header(bytes)?;
    let tables = table_starts(bytes, &file.parts, file.tables_start)?;
    let mut parts = Vec::new();
    for (i, h) in file.parts.iter().enumerate() {
        if h.storage != Storage::Flat {
            let part = file.multipart.then_some(i as i32);
            parts.push(decode_part(bytes, i, h.clone(), tables[i], part, threads)?);
        }
    }
    Ok(DeepFile { parts })
}

/// Decodes the selected deep part of an in-memory file on `threads` workers (0: all cores).
pub fn read_deep_part_bytes(
    bytes: &[u8],
    selector: &PartSelector,
    threads: usize,
) -> Result<DeepPart> {
    let file = read_file_header(bytes)?;
    let tables = table_starts(bytes, &file.parts, file.tables_start)?;
    let index = select_part(&file.parts, selector)?;
    let h = file.parts[index].clone();
    let part = file.multipart.then_some(index as i32);
    decode_part(bytes, index, h, tables[index], part, threads)
}

/// The index of the deep part `selector` names among `parts`.
pub(crate) fn select_part(parts: &[PartHeader], selector: &PartSelector) -> Result<usize> {
    let index = match selector {
        PartSelector::FirstDeep => parts
            .iter()
            .position(|h| h.storage != Storage::Flat)
            .ok_or_else(|| Error::unsupported("the file has no deep part"))?,
        PartSelector::Index(i) if *i < parts.len() => *i,
        PartSelector::Index(i) => {
            return Err(Error::invalid_argument(format!(
                "part {i} requested, the file has {}",
                parts.len()
            )))
        }
        PartSelector::Name(n) => parts
            .iter()
            .position(|h| h.name.as_deref() == Some(n.as_str()))
            .ok_or_else(|| Error::invalid_argument(format!("the file has no part named {n:?}")))?,
    };
    if parts[index].storage == Storage::Flat {
        return Err(Error::unsupported(format!(
            "part {index} is a flat image, not deep"
        )));
    }
    Ok(index)
}

/// Where each part's offset table starts, after checking all tables fit in the file.
fn table_starts(bytes: &[u8], parts: &[PartHeader], start: usize) -> Result<Vec<usize>> {
    let mut at = start;
    let mut out = Vec::with_capacity(parts.len());
    for h in parts {
        out.push(at);
        at = h
            .chunk_count
            .checked_mul(8)
            .and_then(|n| n.checked_add(at))
            .filter(|&end| end <= bytes.len())
            .ok_or_else(|| {
                format_error(format!(
                    "the offset table of {} chunks does not fit in the file",
                    h.chunk_count
                ))
            })?;
    }
    Ok(out)
}

/// How the chunks of level 0 tile a part's rows: bands of `rows` whole rows (one scanline, or
/// one row of tiles), `chunks` chunks per band, `count` bands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Bands {
    pub rows: usize,
    pub chunks: usize,
    pub count: usize,
}

impl Bands {
    pub(crate) fn of(h: &PartHeader) -> Result<Bands> {
        let w = h.data_window;
        match h.storage {
            Storage::DeepScanline => Ok(Bands {
                rows: 1,
                chunks: 1,
                count: w.height(),
            }),
            Storage::DeepTiled(t) => {
                let (nx, ny) = tiles_in_level(&w, &t, 0, 0);
                Ok(Bands {
                    rows: t.y_size as usize,
                    chunks: nx as usize,
                    count: ny as usize,
                })
            }
            Storage::Flat => Err(Error::unsupported("a flat part cannot be read as deep")),
        }
    }
}

/// The level-0 chunk offsets of a part, in table order, from its table at `table`.
fn level0_offsets(bytes: &[u8], h: &PartHeader, table: usize) -> Result<Vec<u64>> {
    let b = Bands::of(h)?;
    let n = b.count.saturating_mul(b.chunks);
    let mut c = Cursor::new(bytes, table);
    let mut offsets = with_capacity(n)?;
    for _ in 0..n {
        offsets.push(c.u64("offset table")?);
    }
    Ok(offsets)
}

/// The chunks of `bands` (of level 0), grouped band by band, rows counted from the first
/// band's top; `offsets` are those bands' chunks, in table order, into `bytes`.
pub(crate) fn locate_chunks(
    bytes: &[u8],
    h: &PartHeader,
    offsets: &[u64],
    bands: Range<usize>,
    part: Option<i32>,
) -> Result<Vec<Vec<ChunkRef>>> {
    let w = h.data_window;
    let (width, height) = (w.width(), w.height());
    let b = Bands::of(h)?;
    let mut out = with_capacity(bands.len())?;
    let mut next = offsets.iter().copied();
    let mut offset = || {
        next.next()
            .ok_or_else(|| format_error("the offset table ends early"))
    };
    for (i, band) in bands.enumerate() {
        let mut chunks = with_capacity(b.chunks)?;
        match h.storage {
            Storage::DeepScanline => {
                let want = Expected {
                    part,
                    coords: vec![w.y_min + band as i32],
                    x0: 0,
                    y0: i,
                    width,
                    height: 1,
                    full_pixels: width,
                };
                chunks.push(locate(bytes, offset()?, want, h.compression)?);
            }
            Storage::DeepTiled(t) => {
                let (tw, th) = (t.x_size as usize, t.y_size as usize);
                for tx in 0..b.chunks {
                    let x0 = tx * tw;
                    let want = Expected {
                        part,
                        coords: vec![tx as i32, band as i32, 0, 0],
                        x0,
                        y0: i * th,
                        width: tw.min(width - x0),
                        height: th.min(height - band * th),
                        full_pixels: tw.saturating_mul(th),
                    };
                    chunks.push(locate(bytes, offset()?, want, h.compression)?);
                }
            }
            Storage::Flat => return Err(Error::unsupported("a flat part cannot be read as deep")),
        }
        out.push(chunks);
    }
    Ok(out)
}

fn decode_part(
    bytes: &[u8],
    index: usize,
    header: PartHeader,
    table: usize,
    part: Option<i32>,
    threads: usize,
) -> Result<DeepPart> {
    let offsets = level0_offsets(bytes, &header, table)?;
    let count = Bands::of(&header)?.count;
    decode_bands(bytes, index, header, &offsets, 0..count, part, threads)
}

/// Decodes `bands` of a part (level 0) into a part whose data window holds just their rows;
/// `offsets` are those bands' chunks, in table order, into `bytes`.
pub(crate) fn decode_bands(
    bytes: &[u8],
    index: usize,
    mut header: PartHeader,
    offsets: &[u64],
    band_range: Range<usize>,
    part: Option<i32>,
    threads: usize,
) -> Result<DeepPart> {
    let band_rows = Bands::of(&header)?.rows;
    let bands = locate_chunks(bytes, &header, offsets, band_range.clone(), part)?;
    let full = header.data_window;
    let first = full.y_min as i64 + (band_range.start * band_rows) as i64;
    let last = (full.y_min as i64 + (band_range.end * band_rows) as i64 - 1).min(full.y_max as i64);
    header.data_window = Window::new(full.x_min, first as i32, full.x_max, last as i32);
    let w = header.data_window;
    let width = w.width();
    let pixels = w.pixel_count()?;
    super::subpixel::check(&header.channels)?;
    let file_types = header.channels.clone();
    let types = super::subpixel::decode_types(&file_types);
    let ctx = PartData {
        bytes,
        compression: header.compression,
        channels: &types,
        bytes_per_sample: types.iter().map(|c| type_size(c.sample_type)).sum(),
    };

    // Pass 1: count tables, band by band, into the offsets' array (row-major), with each
    // band's total; then each band's counts made its offsets, in place, from the totals before
    // it (the buffer filled and summed in parallel: on a large sparse frame these are most of
    // the reading).
    let band_pixels = band_rows * width;
    let mut offsets = crate::parallel::filled(threads, pixels + 1, 0usize)?;
    let items: Vec<_> = offsets[..pixels]
        .chunks_mut(band_pixels)
        .zip(&bands)
        .collect();
    let totals =
        crate::parallel::try_map(threads, items, Scratch::default, |s, (counts, band)| {
            let mut total = 0u64;
            for chunk in band {
                total += decode_counts(&ctx, chunk, counts, width, s)?;
            }
            Ok::<u64, Error>(total)
        })?;
    let mut bases = Vec::with_capacity(totals.len());
    let mut total = 0usize;
    for t in totals {
        bases.push(total);
        total = usize::try_from(t)
            .ok()
            .and_then(|t| total.checked_add(t))
            .ok_or_else(|| Error::overflow("total sample count"))?;
    }
    offsets[pixels] = total;
    let items: Vec<_> = offsets[..pixels]
        .chunks_mut(band_pixels)
        .zip(bases)
        .collect();
    crate::parallel::try_map(
        threads,
        items,
        || (),
        |_, (offsets, base)| {
            let mut at = base;
            for o in offsets.iter_mut() {
                let n = *o;
                *o = at;
                at += n;
            }
            Ok::<(), Error>(())
        },
    )?;

    // Pass 2: sample data, each band writing its own slice of every channel.
    let mut data: Vec<ChannelData> = Vec::with_capacity(types.len());
    for c in &types {
        data.push(match c.sample_type {
            SampleType::Uint => ChannelData::Uint(crate::parallel::filled(threads, total, 0u32)?),
            _ => ChannelData::Float(crate::parallel::filled(threads, total, 0f32)?),
        });
    }
    let bounds: Vec<usize> = (0..=bands.len())
        .map(|b| offsets[(b * band_pixels).min(pixels)])
        .collect();
    let mut outs: Vec<Vec<OutSlice>> = bands.iter().map(|_| Vec::new()).collect();
    for d in data.iter_mut() {
        match d {
            ChannelData::Float(v) => split(v, &bounds, &mut outs, OutSlice::Float),
            ChannelData::Uint(v) => split(v, &bounds, &mut outs, OutSlice::Uint),
        }
    }
    let items: Vec<_> = outs.into_iter().zip(&bands).zip(&bounds).collect();
    let offs = &offsets;
    crate::parallel::try_map(
        threads,
        items,
        Scratch::default,
        |s, ((mut out, band), &base)| {
            for chunk in band {
                decode_samples(&ctx, chunk, offs, width, base, &mut out, s)?;
            }
            Ok::<(), Error>(())
        },
    )?;
    let mut channels: Vec<Channel> = types
        .iter()
        .zip(data)
        .map(|(info, data)| Channel {
            name: info.name.clone(),
            sample_type: info.sample_type,
            data,
        })
        .collect();
    super::subpixel::as_read(&mut header, &mut channels, &offsets, &file_types)?;
    Ok(DeepPart {
        index,
        header,
        offsets,
        channels,
    })
}

/// Splits `v` at `bounds` (band starts plus the end) and appends each piece to its band.
fn split<'a, T>(
    mut v: &'a mut [T],
    bounds: &[usize],
    outs: &mut [Vec<OutSlice<'a>>],
    wrap: fn(&'a mut [T]) -> OutSlice<'a>,
) {
    for (b, out) in outs.iter_mut().enumerate() {
        let (piece, rest) = std::mem::take(&mut v).split_at_mut(bounds[b + 1] - bounds[b]);
        out.push(wrap(piece));
        v = rest;
    }
}

/// `e` with the file's path in front.
pub(crate) fn named(path: &Path, e: Error) -> Error {
    Error::new(e.kind(), format!("{}: {}", path.display(), e.message()))
}

/// Reads the selected part of the file at `path` as a deep image.
pub fn read_deep(path: impl AsRef<Path>, selector: PartSelector) -> Result<DeepImage> {
    let path = path.as_ref();
    let bytes = read_bytes(path)?;
    read_deep_part_bytes(&bytes, &selector, 0)
        .and_then(DeepPart::to_image)
        .map_err(|e| named(path, e))
}

/// Reads the selected part of an in-memory file as a deep image.
pub fn read_deep_bytes(bytes: &[u8], selector: PartSelector) -> Result<DeepImage> {
    read_deep_part_bytes(bytes, &selector, 0)?.to_image()
}

/// Reads the selected deep part of the file at `path`, whatever its channels.
pub fn read_deep_part(path: impl AsRef<Path>, selector: PartSelector) -> Result<DeepPart> {
    let path = path.as_ref();
    read_deep_part_bytes(&read_bytes(path)?, &selector, 0).map_err(|e| named(path, e))
}

/// Reads every deep part of the file at `path`.
pub fn read_deep_file(path: impl AsRef<Path>) -> Result<DeepFile> {
    let path = path.as_ref();
    read_deep_file_bytes(&read_bytes(path)?, 0).map_err(|e| named(path, e))
}
