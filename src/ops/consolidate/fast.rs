//! Consolidating a layered pixel (see `image::Layered`): its points are at distinct depths,
//! so every coincident group is one point, whose weight is 1 under every policy, and a run
//! never reaches past a volume (the next point lies behind its back). Each run is composited
//! as it grows, without the groups' buffers, and emitted as the general rule emits it
//! (`Consolidate::emit_run`). Bit for bit the general rule's results (tests below).

use super::{Consolidate, ConsolidateScratch, Piece};
use crate::channel::LANES;
use crate::engine::{Alphas, OnAlphas};
use crate::math::coincident;
use crate::ops::rebuild::Sink;
use std::ops::Range;

/// The combined alpha and transmittance of one point (a group of one) in each of `L` lanes;
/// `k` counts from the pixel's first sample.
#[inline]
fn point<const L: usize>(alphas: &impl Alphas, k: usize) -> ([f64; L], [f64; L]) {
    let (mut a, mut t) = ([0.0; L], [1.0; L]);
    for l in 0..L {
        (a[l], t[l]) = coincident::combine(&[alphas.at(l, k)]);
    }
    (a, t)
}

/// `a` over `x`, OpenEXR's merge of alphas (see [`coincident::combine`]), per lane.
#[inline]
fn over<const L: usize>(a: &[f64; L], x: &[f64; L]) -> [f64; L] {
    std::array::from_fn(|l| a[l] + x[l] - a[l] * x[l])
}

/// Calls `visit(first, end)` for every stretch of consecutive points of `range`.
fn stretches(rule: &Consolidate, range: Range<usize>, mut visit: impl FnMut(usize, usize)) {
    if rule.samples.zback.is_none() {
        visit(range.start, range.end);
        return;
    }
    let mut start = range.start;
    for i in range.clone() {
        if rule.samples.is_volume(i) {
            if start < i {
                visit(start, i);
            }
            start = i + 1;
        }
    }
    if start < range.end {
        visit(start, range.end);
    }
}

/// Layered pixel `range`, to be sent to `sink` (its volumes, then its points and runs front
/// to back) by [`Samples::on_alphas`](crate::engine::Samples::on_alphas), which returns the
/// error it introduces.
pub(super) struct Pixel<'r, 'a, S> {
    pub rule: &'r Consolidate<'a>,
    pub range: Range<usize>,
    pub s: &'r mut ConsolidateScratch,
    pub sink: &'r mut S,
}

impl<S: Sink> OnAlphas for Pixel<'_, '_, S> {
    type Out = f64;
    fn run<const L: usize>(self, alphas: &impl Alphas) -> f64 {
        pixel::<L, S>(self.rule, alphas, self.range, self.s, self.sink)
    }
}

fn pixel<const L: usize, S: Sink>(
    rule: &Consolidate,
    alphas: &impl Alphas,
    range: Range<usize>,
    s: &mut ConsolidateScratch,
    sink: &mut S,
) -> f64 {
    let samples = &rule.samples;
    if samples.zback.is_some() {
        for i in range.clone().filter(|&i| samples.is_volume(i)) {
            sink.copy(i);
        }
    }
    let colours = &samples.colours;
    s.error_alpha = [0.0; LANES];
    s.error_colour.clear();
    s.error_colour.resize(colours.len(), 0.0);
    // What a change of a run's alpha can reach, found at the first run.
    let mut reach = false;
    let (z, start) = (samples.z, range.start);
    stretches(rule, range.clone(), |first, stretch| {
        let mut k = first;
        while k < stretch {
            // The run from `k`: the points less than the depth tolerance behind it whose
            // alpha keeps the run's within the alpha tolerance of its first's, each put behind
            // the others as it joins (the first once a second joins: a point alone is copied).
            let front = f64::from(z[k]);
            let (a0, t0) = point::<L>(alphas, k - start);
            let first = over(&[0.0; L], &a0);
            let mut run = first;
            let mut end = k + 1;
            while end < stretch && f64::from(z[end]) - front < rule.depth_tolerance {
                let (a, t) = point::<L>(alphas, end - start);
                let next = over(&run, &a);
                if (0..L).any(|l| next[l] - first[l] > rule.alpha_tolerance) {
                    break;
                }
                if end == k + 1 {
                    s.run.clear(colours.len());
                    join::<L>(rule, alphas, k, start, &first, &t0, &mut s.run);
                }
                join::<L>(rule, alphas, end, start, &next, &t, &mut s.run);
                run = next;
                end += 1;
            }
            if end - k == 1 {
                sink.copy(k);
            } else {
                if !reach {
                    s.reach.clear();
                    for (_, c, _) in colours {
                        s.reach.push(
                            c[range.clone()]
                                .iter()
                                .fold(0.0, |r, c| r + f64::from(*c).abs()),
                        );
                    }
                    reach = true;
                }
                rule.emit_run(s, z[k], sink);
            }
            k = end;
        }
    });
    s.error_alpha[..L]
        .iter()
        .chain(&s.error_colour)
        .fold(0.0, |m, e| m.max(*e))
}

/// Puts point `i` (transmittance `t`) of the pixel starting at sample `start` behind the run
/// `r`, as `Consolidate::commit` puts a group of one; `alpha` is the run's alpha with it.
#[inline]
fn join<const L: usize>(
    rule: &Consolidate,
    alphas: &impl Alphas,
    i: usize,
    start: usize,
    alpha: &[f64; L],
    t: &[f64; L],
    r: &mut Piece,
) {
    for (c, (_, v, l)) in r.colour.iter_mut().zip(&rule.samples.colours) {
        *c += r.trans[*l] * (0.0 + f64::from(v[i]));
    }
    let seen = 1.0 * alphas.at(0, i - start);
    if r.trans[0] * seen > r.seen {
        r.seen = r.trans[0] * seen;
        r.best = i;
    }
    r.alpha[..L].copy_from_slice(alpha);
    for (r, t) in r.trans.iter_mut().zip(t) {
        *r *= t;
    }
    r.members += 1;
}

#[cfg(test)]
mod tests {
    use super::super::consolidate_with;
    use crate::engine::Route;
    use crate::image::DeepImage;
    use crate::test_images::{
        assert_same_reduction, every_policy, layered_shares, real_files, reduction_inputs,
    };

    /// The fast path's consolidation of `img` and the general rule's, bit for bit, from
    /// tolerances that merge nothing to ones that merge whole pixels, with and without an
    /// alpha limit, under every resolved policy; the fast path must have had pixels to do,
    /// and the general rule too when `mixed`.
    fn assert_same(img: &DeepImage, mixed: bool, what: &str) {
        let (layered, other) = layered_shares(img);
        assert!(
            layered > 0 && (other > 0 || !mixed),
            "{what}: {layered} layered, {other} not"
        );
        for options in every_policy() {
            for (dz, da) in [
                (0.0, 1.0),
                (0.01, 1.0),
                (0.1, 1.0),
                (0.5, 0.05),
                (1.0, 1.0),
                (4.0, 0.2),
                (f64::INFINITY, 1.0),
                (f64::INFINITY, 0.0),
            ] {
                let fast = consolidate_with(img, dz, da, &options, Route::Auto).unwrap();
                let rule = consolidate_with(img, dz, da, &options, Route::EngineOnly).unwrap();
                let what = format!("{what}, {options:?}, {dz}:{da}");
                assert_same_reduction(&fast, &rule, &what);
            }
        }
    }

    #[test]
    fn consolidations_are_the_general_rules_bit_for_bit() {
        for (img, what) in reduction_inputs(61) {
            assert_same(&img, true, what);
        }
    }

    #[test]
    fn real_files_are_consolidated_as_the_general_rule_does() {
        let Some((lowres, ids)) = real_files() else {
            return;
        };
        for img in lowres.iter().chain(&ids) {
            assert_same(img, false, "real file");
        }
    }
}
