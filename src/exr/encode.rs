//! One deep chunk's bytes, shared by the scanline writer ([`super::write`]) and the tile
//! writer ([`super::tiles`]): the buffers a worker reuses, a chunk assembled from its count
//! table and samples, and samples appended in their file types.

use super::bytes::{put_i32, put_u64};
use super::compression::{pack, Compression};
use super::values::{put_floats, put_uints};
use crate::channel::{Channel, ChannelData, SampleType};

/// One worker's buffers, reused from chunk to chunk.
#[derive(Default)]
pub(crate) struct ChunkBuffers {
    /// The raw count table, then the raw samples.
    pub raw: Vec<u8>,
    packed: Vec<u8>,
    scratch: Vec<u8>,
    pub bits: Vec<u16>,
}

/// A deep chunk from the raw count table in `b.raw`: its `coords` (y, or tile x, y and
/// levels), the three sizes, the packed table (stored raw at `raw_table_len` bytes when
/// compression does not shrink it and it is shorter, as OpenEXR stores a partial tile's),
/// then the samples `put` appends to the raw buffer (`data_len` bytes), packed.
pub(crate) fn assemble_chunk(
    coords: &[i32],
    raw_table_len: usize,
    data_len: usize,
    compression: Compression,
    b: &mut ChunkBuffers,
    put: impl FnOnce(&mut Vec<u8>, &mut Vec<u16>),
) -> Vec<u8> {
    let ChunkBuffers {
        raw,
        packed,
        scratch,
        bits,
    } = b;
    pack(compression, raw, packed, scratch);
    if packed.len() == raw.len() && raw.len() < raw_table_len {
        packed.resize(raw_table_len, 0);
    }
    let mut chunk = Vec::with_capacity(4 * coords.len() + 24 + packed.len() + data_len / 2);
    for &c in coords {
        put_i32(&mut chunk, c);
    }
    put_u64(&mut chunk, packed.len() as u64);
    let sizes_at = chunk.len();
    put_u64(&mut chunk, 0);
    put_u64(&mut chunk, data_len as u64);
    chunk.extend_from_slice(packed);
    raw.clear();
    raw.reserve(data_len);
    crate::profile::timed(crate::profile::Stage::Pack, 0, || put(raw, bits));
    debug_assert_eq!(raw.len(), data_len);
    pack(compression, raw, packed, scratch);
    chunk[sizes_at..sizes_at + 8].copy_from_slice(&(packed.len() as u64).to_le_bytes());
    chunk.extend_from_slice(packed);
    chunk
}

/// Appends samples `range` of every channel, one channel after the other, each in its file
/// type (little-endian HALF, FLOAT or UINT).
pub(crate) fn put_samples(
    raw: &mut Vec<u8>,
    channels: &[&Channel],
    range: std::ops::Range<usize>,
    bits: &mut Vec<u16>,
) {
    for c in channels {
        match &c.data {
            ChannelData::Float(v) => put_floats(
                raw,
                &v[range.clone()],
                c.sample_type == SampleType::Half,
                bits,
            ),
            ChannelData::Uint(v) if crate::subpixel::writes_values(&c.name) => {
                put_flag_values(raw, &v[range.clone()])
            }
            ChannelData::Uint(v) => put_uints(raw, &v[range.clone()]),
        }
    }
}

/// OpenDCX's flags as FLOAT values: each integer as the float of that value (exact below
/// 2^24, which reading checks).
fn put_flag_values(raw: &mut Vec<u8>, values: &[u32]) {
    raw.reserve(values.len() * 4);
    for &v in values {
        raw.extend_from_slice(&(v as f32).to_le_bytes());
    }
}
