//! Images in blocks of rows: which rows go together so that a block's samples stay within a
//! byte budget, and each input's share of a block as a deep image over the block's rows. An
//! operation that treats each pixel on its own (every composite, tidy and reduction) gives
//! the same values block by block as on the whole image, so a file of any size is processed
//! in memory proportional to a block.

use super::read::DeepPart;
use super::stream_read::DeepReader;
use crate::error::{Error, Result};
use crate::image::DeepImage;
use crate::validate::{Report, ValuePolicy};
use crate::window::Window;
use std::ops::Range;

/// Unpacked sample bytes of every input together that a block aims to stay under, unless one
/// band of rows alone holds more: small enough that a block's buffers, freed, are reused by
/// the next instead of new memory being touched (which costs more than a block's compositing
/// on a large frame), large enough that its chunks keep every thread busy.
pub const DEFAULT_BLOCK_BYTES: u64 = 8 << 20;

/// Rows an automatic block of scanline inputs is cut at a multiple of (from the window's top):
/// whole chunks of every flat compression (PIZ's 32 rows, ZIP's 16), so that no block leaves
/// part of a flat chunk to the next.
const OUTPUT_BAND: usize = 32;

/// What a pixel costs in a block besides its samples (its offset and count, in and out).
const PIXEL_BYTES: u64 = 24;

/// Blocks of rows (absolute `y` ranges, top to bottom) covering `window`: `rows` rows each
/// when given, else as many as keep the inputs' unpacked sample data (read from their chunk
/// headers) and per-pixel bookkeeping under `budget` bytes, cut where the first tiled input's
/// tile rows begin when one lies in the block, else at a multiple of 32 rows (whole chunks of
/// every flat compression).
pub fn plan_blocks(
    readers: &mut [&mut DeepReader],
    window: Window,
    rows: Option<usize>,
    budget: u64,
) -> Result<Vec<Range<i32>>> {
    Ok(plan_costed_blocks(readers, window, rows, budget)?
        .into_iter()
        .map(|(ys, _)| ys)
        .collect())
}

/// [`plan_blocks`], with what each block holds of the inputs: their unpacked sample data and
/// per-pixel bookkeeping, in bytes.
pub fn plan_costed_blocks(
    readers: &mut [&mut DeepReader],
    window: Window,
    rows: Option<usize>,
    budget: u64,
) -> Result<Vec<(Range<i32>, u64)>> {
    let height = window.height();
    if height == 0 {
        return Ok(Vec::new());
    }
    if rows == Some(0) {
        return Err(Error::invalid_argument("a block needs at least one row"));
    }
    // Each row's cost: every input's bands spread over their rows, plus its pixels.
    let mut cost = crate::alloc::filled(height, 0u64)?;
    let mut align: Option<(i32, usize)> = None;
    for reader in readers.iter_mut() {
        let w = reader.window();
        let band = reader.band_rows();
        if band > 1 && align.is_none() {
            align = Some((w.y_min, band));
        }
        let pixel = w.width() as u64 * PIXEL_BYTES;
        for start in (0..w.height()).step_by(band) {
            let end = (start + band).min(w.height());
            let per_row = reader.sample_bytes(start..end)? / (end - start) as u64;
            for r in start..end {
                let y = w.y_min as i64 + r as i64;
                if let Some(i) = y.checked_sub(window.y_min as i64).filter(|&i| i >= 0) {
                    if let Some(c) = cost.get_mut(i as usize) {
                        *c += per_row + pixel;
                    }
                }
            }
        }
    }
    let sum = |range: std::ops::Range<usize>| cost[range].iter().sum::<u64>();
    if let Some(n) = rows {
        return Ok((0..height)
            .step_by(n)
            .map(|r| {
                let end = (r + n).min(height);
                (row_range(window, r, end), sum(r..end))
            })
            .collect());
    }
    let starts_band = |r: usize| match align {
        Some((top, band)) => {
            (window.y_min as i64 + r as i64 - top as i64).rem_euclid(band as i64) == 0
        }
        None => r % OUTPUT_BAND == 0,
    };
    let mut blocks = Vec::new();
    let (mut start, mut total) = (0usize, 0u64);
    for (r, &c) in cost.iter().enumerate() {
        if r > start && total + c > budget {
            // Back to the last band start inside the block, when there is one.
            let cut = (start + 1..=r).rev().find(|&k| starts_band(k)).unwrap_or(r);
            blocks.push((row_range(window, start, cut), sum(start..cut)));
            total = sum(cut..r);
            start = cut;
        }
        total += c;
    }
    blocks.push((row_range(window, start, height), sum(start..height)));
    Ok(blocks)
}

fn row_range(w: Window, start: usize, end: usize) -> Range<i32> {
    w.y_min + start as i32..w.y_min + end as i32
}

/// `reader`'s share of the block of rows `ys`: a deep image over its columns and all of `ys`
/// (rows outside its window empty), its values checked under `policy`.
pub fn read_block(
    reader: &mut DeepReader,
    ys: Range<i32>,
    policy: ValuePolicy,
    threads: usize,
) -> Result<(DeepImage, Report)> {
    let w = reader.window();
    let (lo, hi) = (ys.start.max(w.y_min), ys.end.min(w.y_max.saturating_add(1)));
    let part = if lo < hi {
        let rows = (lo - w.y_min) as usize..(hi - w.y_min) as usize;
        reader.read_rows(rows, threads)?.pad_rows(ys)?
    } else {
        DeepPart::empty_rows(reader.index(), reader.header(), ys)?
    };
    part.to_image_with(policy)
}
