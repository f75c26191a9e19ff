//! Deep chunks: locating them through the offset table, checking their sizes against the file,
//! and decoding a chunk's sample-count table and sample data (OpenEXR deep chunk layout).

use super::bytes::{format_error, Cursor};
use super::compression::{room, unpack, Compression};
use super::header::{type_size, ChannelInfo};
use super::values::{get_floats, get_uints};
use crate::channel::SampleType;
use crate::error::{Error, Result};
use std::ops::Range;

/// One chunk's blobs inside the file and the pixels it covers (relative to the data window).
#[derive(Clone, Debug)]
pub(crate) struct ChunkRef {
    pub table: Range<usize>,
    pub data: Range<usize>,
    pub unpacked: usize,
    /// First column and row of the chunk, from the window's top-left corner.
    pub x0: usize,
    pub y0: usize,
    pub width: usize,
    pub height: usize,
    /// Pixels of a whole chunk (a full tile), which an uncompressed count table may hold.
    pub full_pixels: usize,
}

/// Where a chunk should be, as the offset table says, and what it must claim to be.
pub(crate) struct Expected {
    pub part: Option<i32>,
    /// `[y]` for scanlines, `[tile x, tile y, level x, level y]` for tiles.
    pub coords: Vec<i32>,
    pub x0: usize,
    pub y0: usize,
    pub width: usize,
    pub height: usize,
    /// Pixels of a whole chunk of this part (the tile size, or one scanline).
    pub full_pixels: usize,
}

/// Largest blob size OpenEXR accepts.
const MAX_BLOB: u64 = i32::MAX as u64;

/// Parses the chunk header at `offset`, checking identity and sizes (negative, above
/// INT32_MAX, past the end of the file, or beyond what `compression` can unpack).
pub(crate) fn locate(
    bytes: &[u8],
    offset: u64,
    want: Expected,
    compression: Compression,
) -> Result<ChunkRef> {
    let at = usize::try_from(offset)
        .ok()
        .filter(|&o| o < bytes.len())
        .ok_or_else(|| format_error(format!("chunk offset {offset} lies outside the file")))?;
    let mut c = Cursor::new(bytes, at);
    if let Some(part) = want.part {
        let got = c.i32("chunk part number")?;
        if got != part {
            return Err(format_error(format!(
                "chunk at {offset} belongs to part {got}, expected {part}"
            )));
        }
    }
    for (i, &w) in want.coords.iter().enumerate() {
        let got = c.i32("chunk coordinates")?;
        if got != w {
            return Err(format_error(format!(
                "chunk at {offset} has coordinate {i} = {got}, expected {w} (coordinates {:?})",
                want.coords
            )));
        }
    }
    let mut size = |what: &str| -> Result<usize> {
        let v = c.u64(what)?;
        if v > MAX_BLOB {
            return Err(format_error(format!(
                "{what} {v} of the chunk at {offset} is negative or above INT32_MAX"
            )));
        }
        Ok(v as usize)
    };
    let table_len = size("packed sample-count table size")?;
    let data_len = size("packed sample data size")?;
    let unpacked = size("unpacked sample data size")?;
    let table_start = c.pos();
    c.take(table_len, "a sample-count table")?;
    let data_start = c.pos();
    c.take(data_len, "sample data")?;
    let pixels = (want.width as u64) * (want.height as u64);
    let ratio = compression.max_ratio();
    if pixels * 4 > table_len as u64 * ratio {
        return Err(format_error(format!(
            "a sample-count table of {table_len} bytes cannot hold {pixels} pixels"
        )));
    }
    if unpacked as u64 > data_len as u64 * ratio {
        return Err(format_error(format!(
            "{data_len} bytes of sample data cannot unpack to {unpacked}"
        )));
    }
    Ok(ChunkRef {
        table: table_start..table_start + table_len,
        data: data_start..data_start + data_len,
        unpacked,
        x0: want.x0,
        y0: want.y0,
        width: want.width,
        height: want.height,
        full_pixels: want.full_pixels,
    })
}

/// Per-thread buffers reused from chunk to chunk.
#[derive(Default)]
pub(crate) struct Scratch {
    raw: Vec<u8>,
    tmp: Vec<u8>,
    bits: Vec<u16>,
}

/// What every chunk of a part shares: the file, the compression and the channels.
pub(crate) struct PartData<'a> {
    pub bytes: &'a [u8],
    pub compression: Compression,
    pub channels: &'a [ChannelInfo],
    pub bytes_per_sample: usize,
}

/// Decodes a chunk's count table into `counts` (rows of `row_stride` pixels starting at the
/// band's first row); returns the chunk's total samples after checking it against the data size.
pub(crate) fn decode_counts(
    part: &PartData,
    chunk: &ChunkRef,
    counts: &mut [usize],
    row_stride: usize,
    s: &mut Scratch,
) -> Result<u64> {
    let (at, bytes_per_sample) = (chunk.x0, part.bytes_per_sample);
    let needed = chunk.width * chunk.height * 4;
    let raw = room(&mut s.raw, needed);
    let mut table = &part.bytes[chunk.table.clone()];
    // OpenEXR stores a partial tile's count table raw (uncompressed, or not shrunk by its
    // compression) at the full tile's size, its own rows first: read those. A compressed
    // table is always shorter than `needed`, so a longer one is raw.
    if table.len() > needed && table.len() <= chunk.full_pixels * 4 {
        table = &table[..needed];
    }
    unpack(
        part.compression,
        table,
        raw,
        &mut s.tmp,
        "a sample-count table",
    )?;
    let mut total = 0u64;
    for (r, row) in raw.chunks_exact(chunk.width * 4).enumerate() {
        let out = &mut counts[at + r * row_stride..][..chunk.width];
        let mut prev = 0i32;
        for (o, b) in out.iter_mut().zip(row.chunks_exact(4)) {
            let t = i32::from_le_bytes([b[0], b[1], b[2], b[3]]);
            if t < prev {
                return Err(format_error(format!(
                    "sample-count table decreases ({prev} then {t}) in row {} of a chunk",
                    chunk.y0 + r
                )));
            }
            *o = (t - prev) as usize;
            prev = t;
        }
        total += prev as u64;
    }
    if total * bytes_per_sample as u64 != chunk.unpacked as u64 {
        return Err(format_error(format!(
            "chunk at row {} holds {total} samples of {bytes_per_sample} bytes but {} bytes of data",
            chunk.y0, chunk.unpacked
        )));
    }
    Ok(total)
}

/// Where one channel's decoded samples go: the samples of a band of rows.
pub(crate) enum OutSlice<'a> {
    Float(&'a mut [f32]),
    Uint(&'a mut [u32]),
}

/// Decodes a chunk's sample data into the band's channel slices. `offsets` are the image's
/// cumulative offsets; `band_base` is the first sample index of the band; `width` the window's.
pub(crate) fn decode_samples(
    part: &PartData,
    chunk: &ChunkRef,
    offsets: &[usize],
    width: usize,
    band_base: usize,
    out: &mut [OutSlice],
    s: &mut Scratch,
) -> Result<()> {
    let raw = room(&mut s.raw, chunk.unpacked);
    let data = &part.bytes[chunk.data.clone()];
    unpack(part.compression, data, raw, &mut s.tmp, "sample data")?;
    let t = std::time::Instant::now();
    let mut pos = 0;
    for r in 0..chunk.height {
        let p = (chunk.y0 + r) * width + chunk.x0;
        let start = offsets[p] - band_base;
        let n = offsets[p + chunk.width] - offsets[p];
        for (info, o) in part.channels.iter().zip(out.iter_mut()) {
            let len = n * type_size(info.sample_type);
            let src = &raw[pos..pos + len];
            pos += len;
            convert(info.sample_type, src, o, start..start + n, &mut s.bits)?;
        }
    }
    crate::profile::add(crate::profile::Stage::Unpack, t.elapsed(), 0);
    Ok(())
}

/// Converts the little-endian samples of type `t` in `src` into `out[at]`.
fn convert(
    t: SampleType,
    src: &[u8],
    out: &mut OutSlice,
    at: Range<usize>,
    bits: &mut Vec<u16>,
) -> Result<()> {
    match (t, out) {
        (SampleType::Half | SampleType::Float, OutSlice::Float(o)) => {
            get_floats(src, &mut o[at], t == SampleType::Half, bits)
        }
        (SampleType::Uint, OutSlice::Uint(o)) => get_uints(src, &mut o[at]),
        _ => return Err(Error::invalid_argument("channel buffer of the wrong type")),
    }
    Ok(())
}
