//! Dropping a lane at a time: a pixel's alphas are read once, lane after lane, into a mask
//! of the samples that go. A pixel that loses none is left as it is without summing anything;
//! one that loses some sums its kept and dropped parts a channel at a time, the same sums in
//! the same order as the sample-by-sample rule, so the same bits (tests below).

use super::Drop;
use crate::channel::LANES;
use crate::engine::{Alphas, OnAlphas};
use crate::ops::rebuild::Sink;
use std::ops::Range;

/// Per-thread memory of the fast path.
#[derive(Default)]
pub(super) struct Scratch {
    /// The pixel's alphas when a lane is a mean of others.
    alphas: Vec<f64>,
    /// Per sample, true when it goes.
    drops: Vec<bool>,
    kept: Vec<f64>,
    dropped: Vec<f64>,
}

/// Sends the samples of pixel `range` that stay to `sink`; returns the bound.
pub(super) fn pixel<S: Sink>(
    rule: &Drop,
    range: Range<usize>,
    s: &mut Scratch,
    sink: &mut S,
) -> f64 {
    let Scratch {
        alphas,
        drops,
        kept,
        dropped,
    } = s;
    let work = Pixel {
        rule,
        range: range.clone(),
        drops,
        kept,
        dropped,
        sink,
    };
    rule.samples.on_alphas(range, alphas, work)
}

/// One pixel's drop, for [`Samples::on_alphas`](crate::engine::Samples::on_alphas).
struct Pixel<'s, 'a, S> {
    rule: &'s Drop<'a>,
    range: Range<usize>,
    drops: &'s mut Vec<bool>,
    kept: &'s mut Vec<f64>,
    dropped: &'s mut Vec<f64>,
    sink: &'s mut S,
}

impl<S: Sink> OnAlphas for Pixel<'_, '_, S> {
    type Out = f64;
    fn run<const L: usize>(self, alphas: &impl Alphas) -> f64 {
        let Pixel {
            rule,
            range,
            drops,
            kept,
            dropped,
            sink,
        } = self;
        pixel_with::<L, S>(rule, alphas, range, drops, kept, dropped, sink)
    }
}

/// Marks in `drops` the `n` samples below the threshold in every lane; returns how many go.
fn mark<const L: usize>(
    rule: &Drop,
    alphas: &impl Alphas,
    n: usize,
    drops: &mut Vec<bool>,
) -> usize {
    drops.clear();
    drops.resize(n, true);
    for l in 0..L {
        for (d, &a) in drops.iter_mut().zip(alphas.lane(l)) {
            *d &= a.into() < rule.threshold;
        }
    }
    drops.iter().filter(|&&d| d).count()
}

fn pixel_with<const L: usize, S: Sink>(
    rule: &Drop,
    alphas: &impl Alphas,
    range: Range<usize>,
    drops: &mut Vec<bool>,
    kept: &mut Vec<f64>,
    dropped: &mut Vec<f64>,
    sink: &mut S,
) -> f64 {
    let gone = mark::<L>(rule, alphas, range.len(), drops);
    if gone == 0 {
        sink.copy_range(range);
        return 0.0;
    }
    // Without a branch per sample: the part that does not apply adds 0, and every sum is of
    // non-negative terms, so adding 0 (or multiplying by 1 - 0) leaves it bit for bit.
    let mut t_kept = [1.0f64; LANES];
    let mut a_dropped = [0.0f64; LANES];
    for l in 0..L {
        let (t, d) = (&mut t_kept[l], &mut a_dropped[l]);
        for (&a, &drop) in alphas.lane(l).iter().zip(drops.iter()) {
            let a: f64 = a.into();
            let (gone, stays) = if drop { (a, 0.0) } else { (0.0, a) };
            *d += gone - *d * gone;
            *t *= 1.0 - stays;
        }
    }
    kept.clear();
    dropped.clear();
    for (_, c, _) in &rule.samples.colours {
        let (mut k, mut d) = (0.0f64, 0.0f64);
        for (c, &drop) in c[range.clone()].iter().zip(drops.iter()) {
            let v = f64::from(*c).abs();
            let (gone, stays) = if drop { (v, 0.0) } else { (0.0, v) };
            d += gone;
            k += stays;
        }
        kept.push(k);
        dropped.push(d);
    }
    if gone * RUN < range.len() {
        // Few go: the rest is long runs, each copied whole.
        let mut run = range.start;
        for (i, &drop) in range.clone().zip(drops.iter()) {
            if drop {
                sink.copy_range(run..i);
                run = i + 1;
            }
        }
        sink.copy_range(run..range.end);
    } else {
        for d in drops.iter_mut() {
            *d = !*d;
        }
        sink.copy_where(range.start, drops);
    }
    rule.bound(&t_kept, &a_dropped, kept, dropped)
}

/// The mean run of kept samples above which copying runs whole beats copying by marks.
const RUN: usize = 8;

#[cfg(test)]
mod tests {
    use super::super::drop_with;
    use crate::engine::Route;
    use crate::image::DeepImage;
    use crate::options::Options;
    use crate::test_images::{assert_same_reduction, real_files, reduction_inputs};

    /// Lane by lane and sample by sample, bit for bit, from dropping nothing to everything.
    fn assert_same(img: &DeepImage, what: &str) {
        let options = Options {
            threads: 1,
            ..Options::default()
        };
        for t in [0.0, 1e-4, 0.01, 0.3, 0.7, 1.0] {
            let fast = drop_with(img, t, &options, Route::Auto).unwrap();
            let each = drop_with(img, t, &options, Route::EngineOnly).unwrap();
            assert_same_reduction(&fast, &each, &format!("{what}, {t}"));
        }
    }

    #[test]
    fn drops_are_the_sample_by_sample_rules_bit_for_bit() {
        for (img, what) in reduction_inputs(41) {
            assert_same(&img, what);
        }
    }

    #[test]
    fn real_files_are_dropped_as_sample_by_sample() {
        let Some((lowres, ids)) = real_files() else {
            return;
        };
        for img in lowres.iter().chain(&ids) {
            assert_same(img, "real file");
        }
    }
}
