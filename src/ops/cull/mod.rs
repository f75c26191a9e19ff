//! Occlusion culling: per pixel, drop every sample that lies entirely behind the depth at which
//! the accumulated alpha reaches a threshold in every lane.

mod fast;

use super::rebuild::{rebuild, Pixel, Rule, Sink};
use crate::channel::LANES;
use crate::engine::{Part, Route, Samples, Scratch, Sweep};
use crate::error::Result;
use crate::image::DeepImage;
use crate::math::sum::Sum;
use crate::options::Options;
use crate::reduction::Reduction;
use std::ops::Range;

/// Where a pixel is cut: the depth of the event at which the threshold was reached, and
/// whether that event was a group of points (kept) or a span ending there (points at its end
/// come after it).
#[derive(Clone, Copy, Debug, Default)]
struct Cut {
    depth: f32,
    by_points: bool,
    any: bool,
}

impl Cut {
    /// True when a sample starting at `z` (a point when `!volume`) contributed at or before
    /// the cut: everything else lies entirely behind it.
    fn keeps(&self, z: f32, volume: bool) -> bool {
        !self.any || z < self.depth || (z == self.depth && self.by_points && !volume)
    }
}

struct Cull<'a> {
    sweep: Sweep<'a>,
    samples: Samples<'a>,
    image: &'a DeepImage,
    /// Largest transmittance at which a lane counts as hidden: `1 - alpha_threshold`.
    clear: f64,
    /// Layered pixels by the fast path ([`Route::Auto`]) or all by the engine (the reference).
    route: Route,
}

/// Per-thread memory: the sweep's, the fast path's, and what lies behind the cut per lane
/// and colour.
struct CullScratch {
    sweep: Scratch,
    layered: fast::Scratch,
    colour: Vec<Sum>,
    dropped: Vec<f64>,
    tails: Vec<f64>,
}

impl Rule for Cull<'_> {
    type Scratch = CullScratch;

    fn scratch(&self) -> CullScratch {
        CullScratch {
            sweep: Scratch::default(),
            layered: fast::Scratch::default(),
            colour: Vec::new(),
            dropped: Vec::new(),
            tails: Vec::new(),
        }
    }

    fn pixel<S: Sink>(
        &self,
        s: &mut CullScratch,
        at: Pixel,
        range: Range<usize>,
        sink: &mut S,
    ) -> f64 {
        if self.route.fast_paths() && self.image.layered().at(at.index) {
            let (kept, error) =
                fast::layered(&self.samples, range.clone(), self.clear, &mut s.layered);
            sink.copy_range(range.start..range.start + kept);
            return error;
        }
        let (cut, error) = self.engine(s, at, range.clone());
        if !cut.any {
            sink.copy_range(range);
            return error;
        }
        for i in range {
            if cut.keeps(self.samples.z[i], self.samples.is_volume(i)) {
                sink.copy(i);
            }
        }
        error
    }
}

impl Cull<'_> {
    /// The engine's cut of pixel `at` (input samples `range`) and the error it introduces.
    fn engine(&self, s: &mut CullScratch, at: Pixel, range: Range<usize>) -> (Cut, f64) {
        let lanes = self.samples.lanes;
        let ncol = self.samples.colours.len();
        let mut cut = Cut::default();
        let mut t_cut = [1.0f64; LANES];
        let mut alpha = [Sum::default(); LANES];
        s.colour.clear();
        s.colour.resize(ncol, Sum::default());
        let colour_lanes = &self.samples.colours;
        let colour = &mut s.colour;
        // One walk: find the cut, then sum what the rest adds to the flat pixel (seen through
        // the transmittance at the cut), which is the error when nothing kept reaches past it.
        self.sweep.pixel(at.x, at.y, &mut s.sweep, |g, front| {
            if cut.any {
                for l in 0..lanes {
                    alpha[l].add(front[l] * g.visible[l]);
                }
                for (ch, c) in colour.iter_mut().enumerate() {
                    c.add(front[colour_lanes[ch].2] * g.colour[ch]);
                }
                return;
            }
            let mut hidden = true;
            for l in 0..lanes {
                t_cut[l] = front[l] * g.trans[l];
                hidden &= t_cut[l] <= self.clear;
            }
            if hidden {
                cut = Cut {
                    depth: g.zback,
                    by_points: g.z == g.zback,
                    any: true,
                };
            }
        });
        let mut tails = false;
        s.dropped.clear();
        s.dropped.resize(ncol, 0.0);
        s.tails.clear();
        s.tails.resize(ncol, 0.0);
        for i in range {
            let volume = self.samples.is_volume(i);
            let keep = cut.keeps(self.samples.z[i], volume);
            let reaches_past = keep && cut.any && self.samples.zback(i) > cut.depth;
            tails |= reaches_past;
            let sums = if keep { &mut s.tails } else { &mut s.dropped };
            if keep && !reaches_past {
                continue;
            }
            for (sum, (_, c, _)) in sums.iter_mut().zip(&self.samples.colours) {
                *sum += f64::from(c[i]).abs();
            }
        }
        let mut error = 0.0f64;
        // Alpha: the rest's seen alpha is exact without reaching volumes and an upper bound
        // with them (they only lose what the dropped samples hid: T_K (1 - T_D) <= 1 - T_K T_D).
        for a in alpha.iter().take(lanes) {
            error = error.max(a.value().abs());
        }
        for (ch, c) in s.colour.iter().enumerate() {
            let e = if tails {
                // The dropped samples add at most their colour, and the kept volumes' pieces
                // behind the cut lose at most theirs, both seen through T_cut.
                t_cut[colour_lanes[ch].2] * (s.dropped[ch] + s.tails[ch])
            } else {
                c.value().abs()
            };
            error = error.max(e);
        }
        (cut, error)
    }
}

/// Occlusion culling: per pixel, drops every sample that lies entirely behind the depth at
/// which the accumulated alpha reaches `alpha_threshold` (in `[0, 1]`) in every lane; samples
/// that straddle that depth are kept whole. At 1 only what is fully hidden goes, and the
/// flattened result is unchanged.
///
/// `max_error` is the largest change of the flattened pixel (every colour channel and alpha):
/// exact (to f64 rounding) where no kept volume reaches past the cut — it is then what the
/// dropped samples added, seen through the transmittance at the cut — and otherwise a proven
/// upper bound (`T_cut` times the colour of the dropped samples and of the kept volumes).
pub fn cull(
    image: &DeepImage,
    alpha_threshold: f64,
    options: &Options,
) -> Result<(DeepImage, Reduction)> {
    crate::subpixel::refuse_masks(image, options, "cull")?;
    cull_with(image, alpha_threshold, options, Route::Auto)
}

/// [`cull`] by the paths of `route`: layered pixels by the fast path, or all by the engine.
pub(super) fn cull_with(
    image: &DeepImage,
    alpha_threshold: f64,
    options: &Options,
    route: Route,
) -> Result<(DeepImage, Reduction)> {
    super::rebuild::check_unit("alpha threshold", alpha_threshold)?;
    let rule = Cull {
        sweep: Sweep::routed(&[(image, Part::Element)], options, route)?,
        samples: Samples::new(image)?,
        image,
        clear: 1.0 - alpha_threshold,
        route,
    };
    rebuild(image, &rule, options.threads)
}
