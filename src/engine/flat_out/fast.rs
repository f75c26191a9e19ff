//! The flat fast path: a pixel whose inputs are layered there (see `image::Layered`), and
//! stay layered when merged, is composited by a plain front-to-back over of its samples, with
//! no keys, sort or groups; an empty pixel costs its output only. Every other pixel, and every
//! pixel longer than [`PLAIN_MAX`] samples, is the engine's. The result is the engine's bit for
//! bit (tests below): the engine evaluates such a pixel sample by sample with the same
//! products, sums and order. Its ids are those of the first element sample whose
//! transmittance in front times alpha (lane 0) is positive, the same product the engine tests;
//! without id channels nothing of that is done.

use super::{Depth, RowOut};
use crate::engine::rows::RowScan;
use crate::engine::source::{Lane, Source};
use crate::engine::sweep::Sweep;
use crate::flat::NO_ID;
use crate::math::sum::PLAIN_MAX;
use crate::options::DepthMode;

/// Per-thread memory of the fast path, reused from row to row.
#[derive(Default)]
pub(super) struct Scratch<'a> {
    scan: RowScan<'a>,
    /// The transmittance in front of each sample of the pixel, `L` lanes each.
    weights: Vec<f64>,
}

/// The fast path, bound to a sweep's inputs.
pub(super) struct FlatFast<'s, 'a> {
    sweep: &'s Sweep<'a>,
    mode: DepthMode,
}

impl<'s, 'a> FlatFast<'s, 'a> {
    pub fn new(sweep: &'s Sweep<'a>, mode: DepthMode) -> Self {
        FlatFast { sweep, mode }
    }

    /// Composites `columns` of row `y` of the output window into `out` (each pixel's flat
    /// channels: colours, alpha lanes, depth; and its id channels, when `out` takes them),
    /// handing the pixels it cannot take to `engine(x, pixel, pixel_ids)`.
    pub fn row(
        &self,
        y: i32,
        columns: std::ops::Range<usize>,
        out: &mut impl RowOut,
        s: &mut Scratch<'a>,
        mut engine: impl FnMut(i32, &mut [f32], &mut [u32]),
    ) {
        let plan = &self.sweep.plan;
        if !s.scan.start(self.sweep, y) {
            out.empty(columns.start, columns.end);
            return;
        }
        // Empty pixels are written a run at a time, when the run ends.
        let mut run = columns.start;
        let Scratch { scan, weights } = s;
        scan.each_column_in(columns.clone(), |scan, px, n| {
            out.empty(run, px);
            run = px + 1;
            let (pixel, pixel_ids) = out.pixel(px);
            let done = match n {
                Some(1) if plan.lanes == 1 => self.one::<1>(scan, pixel, pixel_ids),
                Some(1) => self.one::<4>(scan, pixel, pixel_ids),
                Some(n) if n <= PLAIN_MAX && scan.merge(self.sweep) => {
                    if plan.lanes == 1 {
                        self.over::<1>(scan, weights, pixel, pixel_ids)
                    } else {
                        self.over::<4>(scan, weights, pixel, pixel_ids)
                    }
                }
                _ => false,
            };
            if !done {
                engine(plan.window.x_min + px as i32, pixel, pixel_ids);
            }
            out.done(px);
        });
        out.empty(run, columns.end);
    }

    /// A pixel of one sample, with `L` alpha lanes: [`FlatFast::over`] of it, without its
    /// set-up. In front of it the transmittance is 1, which leaves every product and sum
    /// exact: the result is the sample's own values (a holdout's: nothing).
    fn one<const L: usize>(&self, scan: &RowScan<'a>, pixel: &mut [f32], ids: &mut [u32]) -> bool {
        let (input, range) = &scan.active[0];
        let (src, i) = (&self.sweep.sources()[*input as usize], range.start);
        let plan = &self.sweep.plan;
        let ncol = plan.colour_names.len();
        if src.holdout {
            empty(pixel, ncol + L + 1);
            if !ids.is_empty() {
                ids.fill(NO_ID);
            }
            return true;
        }
        if !ids.is_empty() {
            first_seen(ids, std::iter::once((src, i, 1.0)));
        }
        for (out, c) in pixel.iter_mut().zip(&src.colours) {
            *out = c.map_or(0.0, |c| (0.0 + f64::from(c[i])) as f32);
        }
        let mut a0 = 0.0;
        for l in 0..L {
            let a = 0.0 + src.lanes[l].at(i);
            pixel[ncol + l] = a as f32;
            if l == 0 {
                a0 = a;
            }
        }
        let mut depth = Depth::new(self.mode);
        depth.add(src.z[i], src.zback_at(i), a0, a0);
        pixel[ncol + L] = depth.value();
        true
    }

    /// Front-to-back over of the gathered samples with `L` alpha lanes, written to `pixel`;
    /// false when the pixel turns out to be the engine's. Volumes are taken whole (what the
    /// engine does with a layered pixel), unless holdout samples share the pixel. A first
    /// pass finds the transmittance in front of each sample (and alpha and depth); then each
    /// colour is a sum over the samples in the same order, as the engine adds them.
    fn over<const L: usize>(
        &self,
        scan: &RowScan<'a>,
        weights: &mut Vec<f64>,
        pixel: &mut [f32],
        ids: &mut [u32],
    ) -> bool {
        if let [(input, range)] = &scan.active[..] {
            let src = &self.sweep.sources()[*input as usize];
            if let Some(lanes) = single_lanes::<L>(src) {
                self.over_input(src, lanes, range.clone(), weights, pixel, ids);
                return true;
            }
        }
        let sources = self.sweep.sources();
        let plan = &self.sweep.plan;
        let holdouts = scan
            .active
            .iter()
            .any(|(k, _)| sources[*k as usize].holdout);
        weights.clear();
        let mut front = [1.0f64; L];
        let mut alpha = [0.0f64; L];
        let mut depth = Depth::new(self.mode);
        let mut engine = false;
        // Samples behind the first whose transmittance is 0 in every lane add nothing.
        let mut seen = 0;
        scan.each(|input, i| {
            let src: &Source = &sources[input as usize];
            let (z, zb) = (src.z[i], src.zback_at(i));
            if holdouts && zb > z {
                engine = true;
                return false;
            }
            let mut a = [0.0f64; L];
            for (l, a) in a.iter_mut().enumerate() {
                *a = src.lanes[l].at(i);
            }
            weights.extend_from_slice(&front);
            if !src.holdout {
                for l in 0..L {
                    alpha[l] += front[l] * (0.0 + a[l]);
                }
                depth.add(z, zb, front[0] * (0.0 + a[0]), alpha[0]);
            }
            for l in 0..L {
                front[l] *= 1.0 - a[l];
            }
            seen += 1;
            front.iter().any(|&f| f != 0.0)
        });
        if engine {
            return false;
        }
        if !ids.is_empty() {
            let fronts = weights.chunks_exact(L).map(|w| w[0]);
            if let [(input, range)] = &scan.active[..] {
                let src = &sources[*input as usize];
                first_seen(ids, fronts.zip(range.clone()).map(|(f, i)| (src, i, f)));
            } else {
                let samples = scan.merged.iter().map(|&(k, i)| (&sources[k as usize], i));
                first_seen(ids, samples.zip(fronts).map(|((s, i), f)| (s, i, f)));
            }
        }
        let (colours, rest) = pixel.split_at_mut(plan.colour_names.len());
        for (ch, out) in colours.iter_mut().enumerate() {
            let lane = plan.colour_lanes[ch];
            let mut sum = 0.0f64;
            if let [(input, range)] = &scan.active[..] {
                let src = &sources[*input as usize];
                if let (Some(c), false) = (src.colours[ch], src.holdout) {
                    let w = weights.chunks_exact(L).map(|w| w[lane]);
                    for (w, c) in w.zip(&c[range.start..range.start + seen]) {
                        sum += w * (0.0 + f64::from(*c));
                    }
                }
            } else {
                let w = weights.chunks_exact(L).map(|w| w[lane]);
                for (w, &(input, i)) in w.zip(&scan.merged) {
                    let src = &sources[input as usize];
                    if let (Some(c), false) = (src.colours[ch], src.holdout) {
                        sum += w * (0.0 + f64::from(c[i]));
                    }
                }
            }
            *out = sum as f32;
        }
        for (o, a) in rest.iter_mut().zip(alpha) {
            *o = a as f32;
        }
        rest[L] = depth.value();
        true
    }
}

impl<'a> FlatFast<'_, 'a> {
    /// [`FlatFast::over`] of the samples `range` of one input whose `L` lanes are channels
    /// of their own (`lanes`): the same operations in the same order, on slices, with nothing
    /// looked up per sample. One input alone holds no holdout samples beside its own: a
    /// holdout input leaves the pixel empty, and an element's volumes are taken whole.
    fn over_input<const L: usize>(
        &self,
        src: &Source<'a>,
        lanes: [&'a [f32]; L],
        range: std::ops::Range<usize>,
        weights: &mut Vec<f64>,
        pixel: &mut [f32],
        ids: &mut [u32],
    ) {
        let plan = &self.sweep.plan;
        let ncol = plan.colour_names.len();
        if src.holdout {
            empty(pixel, ncol + L + 1);
            if !ids.is_empty() {
                ids.fill(NO_ID);
            }
            return;
        }
        let (z, zb) = (&src.z[range.clone()], &src.zback[range.clone()]);
        let lanes = lanes.map(|a| &a[range.clone()]);
        weights.clear();
        weights.resize(range.len() * L, 0.0);
        let mut front = [1.0f64; L];
        let mut alpha = [0.0f64; L];
        let mut depth = Depth::new(self.mode);
        let mut seen = 0;
        for (k, w) in weights.chunks_exact_mut(L).enumerate() {
            w.copy_from_slice(&front);
            let mut a = [0.0f64; L];
            for l in 0..L {
                a[l] = f64::from(lanes[l][k]);
                alpha[l] += front[l] * (0.0 + a[l]);
            }
            depth.add(z[k], zb[k], front[0] * (0.0 + a[0]), alpha[0]);
            for l in 0..L {
                front[l] *= 1.0 - a[l];
            }
            seen = k + 1;
            if front.iter().all(|&f| f == 0.0) {
                break;
            }
        }
        if !ids.is_empty() {
            let fronts = weights[..seen * L].chunks_exact(L).map(|w| w[0]);
            first_seen(ids, fronts.zip(range.clone()).map(|(f, i)| (src, i, f)));
        }
        let (colours, rest) = pixel.split_at_mut(ncol);
        for ((out, c), &lane) in colours.iter_mut().zip(&src.colours).zip(&plan.colour_lanes) {
            let mut sum = 0.0f64;
            if let Some(c) = c {
                let w = weights[..seen * L].chunks_exact(L).map(|w| w[lane]);
                for (w, c) in w.zip(&c[range.clone()]) {
                    sum += w * (0.0 + f64::from(*c));
                }
            }
            *out = sum as f32;
        }
        for (o, a) in rest.iter_mut().zip(alpha) {
            *o = a as f32;
        }
        rest[L] = depth.value();
    }
}

/// Writes to `ids` the ids of the first of `samples` (source, sample, transmittance in front,
/// lane 0) that is seen: an element whose transmittance times alpha is positive, as the
/// engine tests it; [`NO_ID`] when none is, and where the source lacks a channel.
fn first_seen<'s, 'a: 's>(
    ids: &mut [u32],
    samples: impl Iterator<Item = (&'s Source<'a>, usize, f64)>,
) {
    ids.fill(NO_ID);
    for (src, i, front) in samples {
        if !src.holdout && front * (0.0 + src.lanes[0].at(i)) > 0.0 {
            for (d, c) in ids.iter_mut().zip(&src.ids) {
                *d = c.map_or(NO_ID, |c| c[i]);
            }
            return;
        }
    }
}

/// The `L` alpha lanes of `src` as channels of their own, when none is a mean of others.
fn single_lanes<'a, const L: usize>(src: &Source<'a>) -> Option<[&'a [f32]; L]> {
    let mut out = [&[][..]; L];
    for (o, lane) in out.iter_mut().zip(&src.lanes) {
        match lane {
            Lane::One(a) => *o = a,
            Lane::Mean(_) => return None,
        }
    }
    Some(out)
}

/// Empty pixels of `nch` channels: no colour, no alpha, depth `+inf`.
#[inline]
pub(super) fn empty(pixels: &mut [f32], nch: usize) {
    if pixels.is_empty() {
        return;
    }
    pixels.fill(0.0);
    for depth in pixels.iter_mut().skip(nch - 1).step_by(nch) {
        *depth = f32::INFINITY;
    }
}

#[cfg(test)]
mod tests {
    use super::super::{composite, ImageRow};
    use super::{FlatFast, Scratch};
    use crate::engine::plan::Part;
    use crate::engine::sweep::Sweep;
    use crate::engine::Route;
    use crate::image::DeepImage;
    use crate::options::{Coincidence, DepthMode, Model, Options};
    use crate::test_images::{real_files, varied, Channels};
    use crate::window::Window;

    /// How many pixels of `inputs` the fast path takes, and how many it leaves to the engine.
    fn shares(inputs: &[(&DeepImage, Part)], options: &Options) -> (usize, usize) {
        let sweep = Sweep::new(inputs, options).unwrap();
        let path = FlatFast::new(&sweep, options.depth);
        let w = sweep.plan.window;
        let nch = sweep.plan.colour_names.len() + sweep.plan.lanes + 1;
        let nid = sweep.plan.id_names.len();
        let mut values = vec![0.0; w.width() * nch];
        let mut ids = vec![0; w.width() * nid];
        let mut engine = 0;
        for y in w.y_min..=w.y_max {
            let mut out = ImageRow {
                values: &mut values,
                ids: &mut ids,
                nch,
                nid,
            };
            let each = |_: i32, _: &mut [f32], _: &mut [u32]| engine += 1;
            path.row(y, 0..w.width(), &mut out, &mut Scratch::default(), each);
        }
        (w.width() * w.height() - engine, engine)
    }

    /// The fast path's result and the engine's, bit for bit, for every option that reaches
    /// the flat consumer; the fast path must have had pixels to do, and the engine too when
    /// `mixed`.
    fn assert_same(inputs: &[(&DeepImage, Part)], mixed: bool, what: &str) {
        let (fast, engine) = shares(inputs, &Options::default());
        assert!(
            fast > 0 && (engine > 0 || !mixed),
            "{what}: {fast} fast, {engine} engine"
        );
        for model in [Model::Exponential, Model::Linear] {
            for coincidence in [Coincidence::Symmetric, Coincidence::Ordered] {
                for depth in [DepthMode::Front, DepthMode::Opaque, DepthMode::Weighted] {
                    let options = Options {
                        model,
                        coincidence,
                        depth,
                        threads: 1,
                        ..Options::default()
                    };
                    let fast = composite(inputs, &options, Route::Auto).unwrap();
                    let engine = composite(inputs, &options, Route::EngineOnly).unwrap();
                    assert_eq!(fast.channel_names(), engine.channel_names());
                    assert_eq!(fast.id_names(), engine.id_names());
                    let nid = fast.id_names().len();
                    for (i, (f, e)) in fast.ids().iter().zip(engine.ids()).enumerate() {
                        assert_eq!(
                            f,
                            e,
                            "{what}, {options:?}: pixel {}, id {}",
                            i / nid,
                            fast.id_names()[i % nid]
                        );
                    }
                    let n = fast.channel_names().len();
                    for (i, (f, e)) in fast.data().iter().zip(engine.data()).enumerate() {
                        assert_eq!(
                            f.to_bits(),
                            e.to_bits(),
                            "{what}, {options:?}: pixel {}, channel {}: fast {f}, engine {e}",
                            i / n,
                            fast.channel_names()[i % n]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn flatten_is_the_engines_bit_for_bit() {
        let w = Window::new(0, 0, 23, 17);
        for (seed, ch, volumes) in [
            (1, Channels::RGBA, false),
            (2, Channels::VOLUMES, true),
            (3, Channels::COLOURED, true),
            // With an id channel: points only, where the fast path takes most pixels, and
            // with coloured alphas.
            (
                4,
                Channels {
                    extra: true,
                    ..Channels::RGBA
                },
                false,
            ),
            (
                5,
                Channels {
                    extra: true,
                    ..Channels::COLOURED
                },
                true,
            ),
        ] {
            let img = varied(seed, w, ch, volumes);
            assert_same(&[(&img, Part::Element)], true, "flatten");
        }
    }

    #[test]
    fn merges_and_cutouts_are_the_engines_bit_for_bit() {
        // Different windows, channel sets and shared depths across inputs.
        let a = varied(11, Window::new(0, 0, 19, 15), Channels::RGBA, false);
        let b = varied(12, Window::new(-3, 2, 14, 20), Channels::VOLUMES, true);
        let c = varied(13, Window::new(4, -2, 25, 9), Channels::COLOURED, true);
        let d = varied(14, Window::new(0, 0, 19, 15), Channels::RGBA, false);
        let (e, h) = (Part::Element, Part::Holdout);
        assert_same(&[(&a, e), (&d, e)], true, "merge of points");
        assert_same(&[(&a, e), (&b, e), (&c, e)], true, "merge");
        assert_same(&[(&a, e), (&d, h)], true, "cutout by points");
        assert_same(&[(&b, e), (&a, h), (&c, h)], true, "cutout");
        assert_same(&[(&a, h), (&c, e), (&d, h), (&b, e)], true, "composite");
        // One input recording the linear model: mixed under the exponential options.
        let bl = b.clone().with_volume_model(Some(Model::Linear));
        assert_same(&[(&a, e), (&bl, e), (&c, e)], true, "merge of mixed models");
        assert_same(&[(&c, e), (&bl, h)], true, "cutout of mixed models");
    }

    #[test]
    fn real_files_are_the_engines_bit_for_bit() {
        let Some((lowres, ids)) = real_files() else {
            return;
        };
        let (e, h) = (Part::Element, Part::Holdout);
        let [b, l, t] = [&lowres[0], &lowres[1], &lowres[2]];
        for img in lowres.iter().chain(&ids) {
            assert_same(&[(img, e)], false, "flatten of a real file");
        }
        assert_same(&[(b, e), (l, e), (t, e)], false, "LowRes merge");
        assert_same(&[(t, e), (b, h), (l, h)], false, "LowRes cutout of Trunks");
        assert_same(&[(b, e), (l, h), (t, h)], false, "LowRes cutout of Balls");
    }
}
