//! Dropping nearly transparent samples: every sample whose alpha is below a threshold in every
//! lane goes, with a bound on what that changes in the flattened pixel.

mod fast;

use super::rebuild::{rebuild, Pixel, Rule, Sink};
use crate::channel::LANES;
use crate::engine::{Route, Samples};
use crate::error::Result;
use crate::image::DeepImage;
use crate::options::Options;
use crate::reduction::Reduction;
use std::ops::Range;

pub(super) struct Drop<'a> {
    pub samples: Samples<'a>,
    pub threshold: f64,
    /// Whole lanes at a time ([`Route::Auto`]) or sample by sample (the reference).
    route: Route,
}

impl Drop<'_> {
    fn drops(&self, i: usize) -> bool {
        (0..self.samples.lanes).all(|l| self.samples.alpha(l, i) < self.threshold)
    }

    /// The bound on a pixel's change from the kept samples' transmittance and the dropped
    /// ones' combined alpha per lane, and the absolute colour of each per channel.
    pub(super) fn bound(
        &self,
        t_kept: &[f64; LANES],
        a_dropped: &[f64; LANES],
        kept: &[f64],
        dropped: &[f64],
    ) -> f64 {
        // Flat alpha is 1 - Π(1 - α) whatever the order, so it changes by exactly
        // T_kept · α_dropped. A colour changes by what the dropped samples showed (at most
        // their colour) plus what they hid of the kept ones (at most α_dropped of theirs).
        let mut error = 0.0f64;
        for l in 0..self.samples.lanes {
            error = error.max(t_kept[l] * a_dropped[l]);
        }
        for (ch, (_, _, l)) in self.samples.colours.iter().enumerate() {
            error = error.max(dropped[ch] + a_dropped[*l] * kept[ch]);
        }
        error
    }
}

/// Per-thread memory: the absolute colour of the kept and of the dropped samples, and the
/// fast path's.
#[derive(Default)]
pub(super) struct DropScratch {
    kept: Vec<f64>,
    dropped: Vec<f64>,
    lanes: fast::Scratch,
}

impl Rule for Drop<'_> {
    type Scratch = DropScratch;

    fn scratch(&self) -> DropScratch {
        DropScratch::default()
    }

    fn pixel<S: Sink>(
        &self,
        s: &mut DropScratch,
        _: Pixel,
        range: Range<usize>,
        sink: &mut S,
    ) -> f64 {
        if self.route.fast_paths() {
            return fast::pixel(self, range, &mut s.lanes, sink);
        }
        let lanes = self.samples.lanes;
        let ncol = self.samples.colours.len();
        s.kept.clear();
        s.kept.resize(ncol, 0.0);
        s.dropped.clear();
        s.dropped.resize(ncol, 0.0);
        // Transmittance of the kept samples and combined alpha of the dropped ones, per lane
        // (OpenEXR's `a + x - a x`, which keeps tiny alphas).
        let mut t_kept = [1.0f64; LANES];
        let mut a_dropped = [0.0f64; LANES];
        let mut kept = 0;
        for i in range.clone() {
            let drop = self.drops(i);
            kept += usize::from(!drop);
            for l in 0..lanes {
                let a = self.samples.alpha(l, i);
                if drop {
                    a_dropped[l] += a - a_dropped[l] * a;
                } else {
                    t_kept[l] *= 1.0 - a;
                }
            }
            let sums = if drop { &mut s.dropped } else { &mut s.kept };
            for (sum, (_, c, _)) in sums.iter_mut().zip(&self.samples.colours) {
                *sum += f64::from(c[i]).abs();
            }
        }
        let error = self.bound(&t_kept, &a_dropped, &s.kept, &s.dropped);
        if kept == range.len() {
            sink.copy_range(range);
        } else {
            for i in range.filter(|&i| !self.drops(i)) {
                sink.copy(i);
            }
        }
        error
    }
}

/// Drops every sample whose alpha is below `alpha_threshold` (in `[0, 1]`) in every lane; 0
/// drops nothing. Alpha-0 emitters (additive glow) go too and their light with them.
///
/// `max_error` bounds the change of the flattened pixel over every colour channel and alpha:
/// exact for alpha (`T_kept · α_dropped`, to f64 rounding), and for colour a proven upper bound
/// (the dropped samples' colour plus `α_dropped` times the kept samples' colour).
pub fn drop_transparent(
    image: &DeepImage,
    alpha_threshold: f64,
    options: &Options,
) -> Result<(DeepImage, Reduction)> {
    crate::subpixel::refuse_masks(image, options, "drop")?;
    drop_with(image, alpha_threshold, options, Route::Auto)
}

/// [`drop_transparent`] by the paths of `route`: whole lanes at a time, or sample by sample.
pub(super) fn drop_with(
    image: &DeepImage,
    alpha_threshold: f64,
    options: &Options,
    route: Route,
) -> Result<(DeepImage, Reduction)> {
    super::rebuild::check_unit("alpha threshold", alpha_threshold)?;
    let rule = Drop {
        samples: Samples::new(image)?,
        threshold: alpha_threshold,
        route,
    };
    rebuild(image, &rule, options.threads)
}
