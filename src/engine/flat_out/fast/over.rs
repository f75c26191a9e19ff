//! The fast path's one home for a pixel's front-to-back over: `L` alpha lanes and `N`
//! colours summed sample by sample, each sample's term going into every colour's sum before
//! the transmittance moves on (the engine's order and products, so its pixels bit for bit).
// Lane `l` and colour `ch` index several arrays at once, as the formulas do.
#![allow(clippy::needless_range_loop)]

use super::{seen, write_ids};
use crate::engine::flat_out::Depth;
use crate::engine::source::Source;
use crate::flat::NO_ID;
use crate::options::DepthMode;

/// A pixel's over in progress.
pub(super) struct Over<const L: usize, const N: usize> {
    sums: [f64; N],
    /// The transmittance in front of the next sample, per lane.
    front: [f64; L],
    alpha: [f64; L],
    depth: Depth,
    /// Whether the pixel's ids are written: those of its first element sample seen.
    id_found: bool,
}

impl<const L: usize, const N: usize> Over<L, N> {
    /// An empty pixel's over, its ids (when it has id channels) set to [`NO_ID`].
    #[inline(always)]
    pub fn new(mode: DepthMode, ids: &mut [u32]) -> Self {
        let id_found = ids.is_empty();
        if !id_found {
            ids.fill(NO_ID);
        }
        Over {
            sums: [0.0; N],
            front: [1.0; L],
            alpha: [0.0; L],
            depth: Depth::new(mode),
            id_found,
        }
    }

    /// Adds element sample `i` of `src` behind what is added so far: alphas `a`, colour `ch`
    /// read by `colour(ch)` and seen through lane `colour_lanes[ch]`, depths `z` and `zb`.
    #[inline(always)]
    pub fn add(
        &mut self,
        a: &[f64; L],
        colour: impl Fn(usize) -> Option<f32>,
        colour_lanes: &[usize; N],
        (z, zb): (f32, f32),
        (src, i): (&Source, usize),
        ids: &mut [u32],
    ) {
        if !self.id_found && seen(self.front[0], a[0]) {
            write_ids(ids, src, i);
            self.id_found = true;
        }
        for ch in 0..N {
            if let Some(c) = colour(ch) {
                self.sums[ch] += self.front[colour_lanes[ch].min(L - 1)] * (0.0 + f64::from(c));
            }
        }
        for l in 0..L {
            self.alpha[l] += self.front[l] * (0.0 + a[l]);
        }
        let seen = self.front[0] * (0.0 + a[0]);
        self.depth.add(z, zb, seen, self.alpha[0]);
    }

    /// Dims what lies behind by a sample of alphas `a` (an element's, once added, or a
    /// holdout's); false when nothing behind it is seen in any lane.
    #[inline(always)]
    pub fn dim(&mut self, a: &[f64; L]) -> bool {
        for l in 0..L {
            self.front[l] *= 1.0 - a[l];
        }
        self.front.iter().any(|&f| f != 0.0)
    }

    /// Writes the pixel: its `ncol` colours, its `L` alphas and its depth.
    #[inline(always)]
    pub fn write(self, pixel: &mut [f32], ncol: usize) {
        let (colours, rest) = pixel.split_at_mut(ncol);
        for (out, sum) in colours.iter_mut().zip(self.sums) {
            *out = sum as f32;
        }
        for (o, a) in rest.iter_mut().zip(self.alpha) {
            *o = a as f32;
        }
        rest[L] = self.depth.value();
    }
}
