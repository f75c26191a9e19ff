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
    if let [(a, ra), (b, rb)] = active {
        return merge_two(
            &sources[*a as usize],
            *a,
            ra,
            &sources[*b as usize],
            *b,
            rb,
            out,
        );
    }
    let mut layering = Layering::default();
    loop {
        let heads = active
            .iter()
            .map(|(input, range)| range.clone().next().map(|i| sources[*input as usize].z[i]));
        let Some((k, z)) = nearest(heads) else {
            return true;
        };
        let (input, range) = &mut active[k];
        let i = range.start;
        range.start += 1;
        if !layering.next(z, sources[*input as usize].zback_at(i)) {
            return false;
        }
        out.push((*input, i));
    }
}

/// [`merge_layered`] of two inputs' samples, `ra` of input `a` and `rb` of input `b`, by
/// a walk of both lists at once (the nearest first, `a`'s of equal depths).
fn merge_two(
    sa: &Source,
    a: u32,
    ra: &mut Range<usize>,
    sb: &Source,
    b: u32,
    rb: &mut Range<usize>,
    out: &mut Vec<(u32, usize)>,
) -> bool {
    let mut layering = Layering::default();
    loop {
        let (src, input, range) = match (ra.clone().next(), rb.clone().next()) {
            (None, None) => return true,
            (Some(i), Some(j)) if sb.z[j] < sa.z[i] => (sb, b, &mut *rb),
            (Some(_), _) => (sa, a, &mut *ra),
            (None, Some(_)) => (sb, b, &mut *rb),
        };
        let i = range.start;
        range.start += 1;
        if !layering.next(src.z[i], src.zback_at(i)) {
            return false;
        }
        out.push((input, i));
    }
}

/// Which input's next sample comes next: the index and depth of the nearest of `heads` (each
/// input's next depth, none when it has no sample left), the first of equal ones.
#[inline]
pub(crate) fn nearest(heads: impl Iterator<Item = Option<f32>>) -> Option<(usize, f32)> {
    let mut best: Option<(usize, f32)> = None;
    for (k, z) in heads.enumerate() {
        if let Some(z) = z {
            if best.is_none_or(|(_, bz)| z < bz) {
                best = Some((k, z));
            }
        }
    }
    best
}

/// The last sample of a merge in depth order, against which the next is checked.
#[derive(Default)]
pub(crate) struct Layering {
    last: Option<(f32, f32)>,
}

impl Layering {
    /// Takes the next sample, over [`z`, `zback`]: false when it shares the last one's depth
    /// or begins before the last one ends (the pixel is then not layered).
    #[inline]
    pub fn next(&mut self, z: f32, zback: f32) -> bool {
        // Depths are never NaN, so `>=` and `>` are the negations of `<` and `<=`.
        if let Some((last_z, last_back)) = self.last {
            if last_z >= z || last_back > z {
                return false;
            }
        }
        self.last = Some((z, zback));
        true
    }
}
