//! The samples of several inputs' layered pixels (see `image::Layered`) in front-to-back
//! order, by a k-way merge of their already sorted lists instead of a sort; the merged list is
//! checked to be layered too (no equal depths, no overlaps across inputs), else the pixel is
//! the engine's.

use super::source::Source;
use std::ops::Range;

/// One input's samples at a pixel: its index and the range of its samples there.
pub(crate) type Active = (u32, Range<usize>);

/// Writes the samples of `active` (each input layered at the pixel, each range non-empty) to
/// `out` as (input, sample) in front-to-back order, consuming the ranges. Returns false, with
/// `out` unspecified, when two samples share a depth or one reaches into the next: the engine
/// then groups or splits them. Ties between inputs are found as a depth equal to the last.
pub(crate) fn merge_layered(
    sources: &[Source],
    active: &mut [Active],
    out: &mut Vec<(u32, usize)>,
) -> bool {
    out.clear();
    // Depths are never NaN, so `>=` and `>` are the negations of `<` and `<=`.
    let mut last: Option<(f32, f32)> = None;
    loop {
        let mut best: Option<(usize, f32)> = None;
        for (k, (input, range)) in active.iter().enumerate() {
            if let Some(i) = range.clone().next() {
                let z = sources[*input as usize].z[i];
                if best.is_none_or(|(_, bz)| z < bz) {
                    best = Some((k, z));
                }
            }
        }
        let Some((k, z)) = best else {
            return true;
        };
        let (input, range) = &mut active[k];
        let i = range.start;
        range.start += 1;
        if let Some((last_z, last_back)) = last {
            if last_z >= z || last_back > z {
                return false;
            }
        }
        last = Some((z, sources[*input as usize].zback_at(i)));
        out.push((*input, i));
    }
}
