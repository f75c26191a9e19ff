//! Culling a layered pixel (see `image::Layered`) without the engine: its samples are the
//! engine's events one by one, whole, so the cut is at the first sample behind which every
//! lane's transmittance is at most the threshold's, the samples up to it are kept and those
//! behind it dropped (none reaches past it), and the error is what the dropped ones add,
//! summed in the engine's order. The result is the engine's bit for bit (tests below).

use crate::engine::{Alphas, OnAlphas, Samples};
use crate::math::sum::Sum;
use std::ops::Range;

/// Per-thread memory of the fast path.
#[derive(Default)]
pub(super) struct Scratch {
    /// The pixel's alphas when a lane is a mean of others.
    alphas: Vec<f64>,
    /// The transmittance in front of each dropped sample, `L` lanes each.
    fronts: Vec<f64>,
}

/// Culls the layered pixel `range` at transmittance `clear`: how many samples stay (from the
/// front) and the error.
pub(super) fn layered(
    samples: &Samples,
    range: Range<usize>,
    clear: f64,
    s: &mut Scratch,
) -> (usize, f64) {
    let Scratch { alphas, fronts } = s;
    let work = Cut {
        samples,
        range: range.clone(),
        clear,
        fronts,
    };
    samples.on_alphas(range, alphas, work)
}

/// The cut of one pixel, for [`Samples::on_alphas`].
struct Cut<'s, 'a> {
    samples: &'s Samples<'a>,
    range: Range<usize>,
    clear: f64,
    fronts: &'s mut Vec<f64>,
}

impl OnAlphas for Cut<'_, '_> {
    type Out = (usize, f64);
    fn run<const L: usize>(self, alphas: &impl Alphas) -> (usize, f64) {
        cut::<L>(self.samples, alphas, self.range, self.clear, self.fronts)
    }
}

fn cut<const L: usize>(
    samples: &Samples,
    alphas: &impl Alphas,
    range: Range<usize>,
    clear: f64,
    fronts: &mut Vec<f64>,
) -> (usize, f64) {
    // Pixel-relative sample indices from here.
    let n = range.len();
    let mut front = [1.0f64; L];
    let mut cut = n;
    for k in 0..n {
        let mut hidden = true;
        for (l, f) in front.iter_mut().enumerate() {
            *f *= 1.0 - alphas.at(l, k);
            hidden &= *f <= clear;
        }
        if hidden {
            cut = k;
            break;
        }
    }
    let behind = cut + 1..n;
    if behind.is_empty() {
        return (n, 0.0);
    }
    fronts.clear();
    for k in behind.clone() {
        fronts.extend_from_slice(&front);
        for (l, f) in front.iter_mut().enumerate() {
            *f *= 1.0 - alphas.at(l, k);
        }
    }
    // What the dropped samples add to the flat pixel, seen through what is in front of them.
    let mut error = 0.0f64;
    for l in 0..L {
        let mut sum = Sum::default();
        for (f, &a) in fronts
            .iter()
            .skip(l)
            .step_by(L)
            .zip(&alphas.lane(l)[behind.clone()])
        {
            sum.add(f * (0.0 + a.into()));
        }
        error = error.max(sum.value().abs());
    }
    let dropped = range.start + behind.start..range.end;
    for &(_, c, lane) in &samples.colours {
        let mut sum = Sum::default();
        for (f, c) in fronts.iter().skip(lane).step_by(L).zip(&c[dropped.clone()]) {
            sum.add(f * (0.0 + f64::from(*c)));
        }
        error = error.max(sum.value().abs());
    }
    (cut + 1, error)
}

#[cfg(test)]
mod tests {
    use super::super::cull_with;
    use crate::engine::Route;
    use crate::image::DeepImage;
    use crate::options::Options;
    use crate::test_images::{
        assert_same_reduction, every_policy, layered_shares, real_files, reduction_inputs,
    };

    /// The fast path's cull of `img` and the engine's, bit for bit, at thresholds from "only
    /// what is hidden" to "everything behind the first sample", under both models; the fast
    /// path must have had pixels to do, and the engine too when `mixed`.
    fn assert_same(img: &DeepImage, mixed: bool, what: &str) {
        let (layered, other) = layered_shares(img);
        assert!(
            layered > 0 && (other > 0 || !mixed),
            "{what}: {layered} layered, {other} not"
        );
        for options in every_policy() {
            for t in [1.0, 0.999, 0.9, 0.5, 0.0] {
                let fast = cull_with(img, t, &options, Route::Auto).unwrap();
                let engine = cull_with(img, t, &options, Route::EngineOnly).unwrap();
                assert_same_reduction(&fast, &engine, &format!("{what}, {options:?}, {t}"));
            }
        }
    }

    #[test]
    fn culls_are_the_engines_bit_for_bit() {
        for (img, what) in reduction_inputs(31) {
            assert_same(&img, true, what);
        }
    }

    #[test]
    fn real_files_are_culled_as_the_engine_culls_them() {
        let Some((lowres, ids)) = real_files() else {
            return;
        };
        for img in lowres.iter().chain(&ids) {
            assert_same(img, false, "real file");
        }
        let all: Vec<&DeepImage> = lowres.iter().collect();
        let merged = crate::ops::merge(&all, &Options::default()).unwrap();
        assert_same(&merged, false, "LowRes merged");
    }
}
