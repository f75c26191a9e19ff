//! Deep tiles, written: a row of tiles (one level, row-major) encoded into its chunks in
//! parallel, each chunk its tile coordinates, the three sizes, the count table (cumulative
//! within each row of the tile, as OpenEXR stores it) and the samples row by row, channel by
//! channel. A table stored raw (uncompressed, or not shrunk by compression) is written at the
//! whole tile's size, as OpenEXR writes it: its reader takes a table of any other size for a
//! compressed one.

use super::bytes::put_i32;
use super::compression::Compression;
use super::encode::{assemble_chunk, put_samples, ChunkBuffers};
use super::header::{type_size, PartHeader, Storage};
use crate::channel::Channel;
use crate::error::{Error, Result};

/// The chunks of the tile rows that `offsets` and `channels` hold (whole rows of tiles, the
/// last may end with the window), the first being tile row `first_band`; in table order.
pub(crate) fn encode_tile_rows(
    header: &PartHeader,
    first_band: usize,
    offsets: &[usize],
    channels: &[&Channel],
    threads: usize,
) -> Result<Vec<Vec<u8>>> {
    let Storage::DeepTiled(t) = header.storage else {
        return Err(Error::invalid_argument("not a tiled part"));
    };
    let w = header.data_window;
    let width = w.width();
    let rows = (offsets.len() - 1) / width;
    let (tw, th) = (t.x_size as usize, t.y_size as usize);
    let tiles: Vec<(usize, usize)> = (0..rows.div_ceil(th))
        .flat_map(|ty| (0..width.div_ceil(tw)).map(move |tx| (tx, ty)))
        .collect();
    let compression = header.compression;
    crate::parallel::try_map(threads, tiles, ChunkBuffers::default, |b, (tx, ty)| {
        let tile = Tile {
            tx,
            ty: first_band + ty,
            x0: tx * tw,
            y0: ty * th,
            width: tw.min(width - tx * tw),
            height: th.min(rows - ty * th),
            full: tw * th,
        };
        tile.encode(offsets, width, channels, compression, b)
    })
}

/// One tile: its coordinates, its pixels (from the rows' top-left) and the full tile's size.
struct Tile {
    tx: usize,
    ty: usize,
    x0: usize,
    y0: usize,
    width: usize,
    height: usize,
    full: usize,
}

impl Tile {
    fn encode(
        &self,
        offsets: &[usize],
        width: usize,
        channels: &[&Channel],
        compression: Compression,
        b: &mut ChunkBuffers,
    ) -> Result<Vec<u8>> {
        let row = |r: usize| {
            let p = (self.y0 + r) * width + self.x0;
            offsets[p]..offsets[p + self.width]
        };
        b.raw.clear();
        let mut samples = 0usize;
        for r in 0..self.height {
            let p = (self.y0 + r) * width + self.x0;
            let start = offsets[p];
            for x in 1..=self.width {
                let n = i32::try_from(offsets[p + x] - start).map_err(|_| self.too_big())?;
                put_i32(&mut b.raw, n);
            }
            samples += row(r).len();
        }
        let bps: usize = channels.iter().map(|c| type_size(c.sample_type)).sum();
        let data_len = samples
            .checked_mul(bps)
            .filter(|&n| n <= i32::MAX as usize)
            .ok_or_else(|| self.too_big())?;
        let coords = [self.tx as i32, self.ty as i32, 0, 0];
        Ok(assemble_chunk(
            &coords,
            self.full * 4,
            data_len,
            compression,
            b,
            |raw, bits| {
                for r in 0..self.height {
                    put_samples(raw, channels, row(r), bits);
                }
            },
        ))
    }

    fn too_big(&self) -> Error {
        Error::unsupported(format!(
            "tile ({}, {}) holds more sample data than an OpenEXR chunk can (INT32_MAX bytes)",
            self.tx, self.ty
        ))
    }
}
