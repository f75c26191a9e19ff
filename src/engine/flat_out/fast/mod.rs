//! The flat fast path: a pixel whose inputs are layered there (see `image::Layered`), and
//! stay layered when merged, is composited by a plain front-to-back over of its samples, with
//! no keys, sort or groups; an empty pixel costs its output only. Every other pixel, and every
//! pixel longer than [`PLAIN_MAX`] samples, is the engine's. The result is the engine's bit for
//! bit (tests below): the engine evaluates such a pixel sample by sample with the same
//! products, sums and order. Its ids are those of the first element sample whose
//! transmittance in front times alpha (lane 0) is positive, the same product the engine tests;
//! without id channels nothing of that is done.

mod meeting;
mod over;
mod sorted;

use super::{Depth, RowOut};
use crate::engine::rows::{Classes, RowScan};
use crate::engine::source::{Lane, Source};
use crate::engine::sweep::Sweep;
use crate::flat::NO_ID;
use crate::image::Layered;
use crate::math::sum::PLAIN_MAX;
use crate::options::DepthMode;
use over::Over;

/// Per-thread memory of the fast path, reused from row to row.
#[derive(Default)]
pub(super) struct Scratch<'a> {
    scan: RowScan<'a>,
    classes: Classes,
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
        if !s.scan.start(self.sweep, y) {
            out.empty(columns.start, columns.end);
            return;
        }
        let (scan, classes) = (&mut s.scan, &mut s.classes);
        // The lanes and the colours a count known when compiling, chosen once a row, so that
        // the sums stay in registers; with more than `WIDE` colours every pixel of several
        // samples is the engine's.
        macro_rules! with_colours {
            ($l:literal) => {
                match self.sweep.plan.colour_names.len() {
                    0 => self.row_of::<$l, 0>(scan, classes, columns, out, &mut engine),
                    1 => self.row_of::<$l, 1>(scan, classes, columns, out, &mut engine),
                    2 => self.row_of::<$l, 2>(scan, classes, columns, out, &mut engine),
                    3 => self.row_of::<$l, 3>(scan, classes, columns, out, &mut engine),
                    4 => self.row_of::<$l, 4>(scan, classes, columns, out, &mut engine),
                    n if n <= WIDE => {
                        self.row_of::<$l, WIDE>(scan, classes, columns, out, &mut engine)
                    }
                    _ => self.row_of::<$l, 0>(scan, classes, columns, out, &mut engine),
                }
            };
        }
        if self.sweep.plan.lanes == 1 {
            with_colours!(1)
        } else {
            with_colours!(4)
        }
    }

    /// [`FlatFast::row`] with `L` lanes and at most `N` colours (fewer than the plan's: every
    /// pixel of several samples to the engine).
    fn row_of<const L: usize, const N: usize>(
        &self,
        scan: &mut RowScan<'a>,
        classes: &mut Classes,
        columns: std::ops::Range<usize>,
        out: &mut impl RowOut,
        engine: &mut impl FnMut(i32, &mut [f32], &mut [u32]),
    ) {
        let plan = &self.sweep.plan;
        let fits = plan.colour_names.len() <= N;
        if fits && self.single_row::<L, N>(scan, columns.clone(), out, engine) {
            return;
        }
        // Each input's channels, looked up once for the row's pixels.
        let table = fits
            .then(|| meeting::Table::<L, N>::of(self.sweep))
            .flatten();
        if let Some(t) = &table {
            if self.sorted_row(scan, classes, t, columns.clone(), out, engine) {
                return;
            }
        }
        // Empty pixels are written a run at a time, when the run ends.
        let mut run = columns.start;
        scan.each_column_in(columns.clone(), |scan, px, n| {
            out.empty(run, px);
            run = px + 1;
            self.column::<L, N>(scan, table.as_ref(), px, n, out, engine);
        });
        out.empty(run, columns.end);
    }

    /// Pixel `px` of a row, its inputs gathered in `scan` (`n` as [`RowScan::each_column`]
    /// gives it), through `table` where it can, else the general way or the engine.
    #[inline(always)]
    fn column<const L: usize, const N: usize>(
        &self,
        scan: &mut RowScan<'a>,
        table: Option<&meeting::Table<'s, 'a, L, N>>,
        px: usize,
        n: Option<usize>,
        out: &mut impl RowOut,
        engine: &mut impl FnMut(i32, &mut [f32], &mut [u32]),
    ) {
        let fits = self.sweep.plan.colour_names.len() <= N;
        let (pixel, pixel_ids) = out.pixel(px);
        let met = match (n, table, &scan.active[..]) {
            (Some(n), Some(t), [one]) if n <= PLAIN_MAX => {
                t.over_one(self, one, pixel, pixel_ids).then_some(true)
            }
            (Some(n), Some(t), several) if n <= PLAIN_MAX => {
                self.over_meeting(t, several, pixel, pixel_ids)
            }
            _ => None,
        };
        let done = match (met, n) {
            (Some(done), _) => done,
            (None, Some(1)) => {
                let (input, range) = &scan.active[0];
                let src = &self.sweep.sources()[*input as usize];
                self.one::<L, N>(src, range.start, pixel, pixel_ids);
                true
            }
            (None, Some(n)) if fits && n <= PLAIN_MAX && scan.merge(self.sweep) => {
                self.over::<L, N>(scan, pixel, pixel_ids)
            }
            _ => false,
        };
        if !done {
            engine(self.sweep.plan.window.x_min + px as i32, pixel, pixel_ids);
        }
        out.done(px);
    }

    /// A row where one input alone has samples and its alpha lanes are channels of their own:
    /// [`FlatFast::row`] with each pixel's samples taken from the input's offsets, through
    /// [`FlatFast::over_input`]. False (nothing written) for any other row.
    fn single_row<const L: usize, const N: usize>(
        &self,
        scan: &RowScan<'a>,
        columns: std::ops::Range<usize>,
        out: &mut impl RowOut,
        engine: &mut impl FnMut(i32, &mut [f32], &mut [u32]),
    ) -> bool {
        let Some(row) = scan.single() else {
            return false;
        };
        let src = &self.sweep.sources()[row.0 as usize];
        let Some(lanes) = single_lanes::<L>(src) else {
            return false;
        };
        self.single_row_of::<L, N>(src, lanes, row, columns, out, engine);
        true
    }

    /// [`FlatFast::single_row`] with `L` lanes and `N` colours.
    fn single_row_of<const L: usize, const N: usize>(
        &self,
        src: &Source<'a>,
        lanes: [&'a [f32]; L],
        (_, offsets, column, layered, base): (u32, &'a [usize], usize, &'a Layered, usize),
        columns: std::ops::Range<usize>,
        out: &mut impl RowOut,
        engine: &mut impl FnMut(i32, &mut [f32], &mut [u32]),
    ) {
        let colours = Colours::<N>::of(src, &self.sweep.plan);
        // The input's columns inside `columns`.
        let from = columns.start.saturating_sub(column);
        let to = columns.end.saturating_sub(column).min(offsets.len() - 1);
        let mut run = columns.start;
        // The columns with samples, 64 at a time from the input's flags: no branch per empty
        // column.
        let mut word_at = from;
        while word_at < to {
            let n = (to - word_at).min(64);
            let (full, flat) = layered.words(base + word_at, n);
            let mut left = full;
            while left != 0 {
                let j = left.trailing_zeros() as usize;
                left &= left - 1;
                let i = word_at + j;
                let (s0, s1) = (offsets[i], offsets[i + 1]);
                let px = column + i;
                if run < px {
                    out.empty(run, px);
                }
                run = px + 1;
                let (pixel, pixel_ids) = out.pixel(px);
                if s1 - s0 <= PLAIN_MAX && flat >> j & 1 == 1 {
                    self.over_input::<L, N>(src, lanes, &colours, s0..s1, pixel, pixel_ids);
                } else {
                    engine(self.sweep.plan.window.x_min + px as i32, pixel, pixel_ids);
                }
                out.done(px);
            }
            word_at += n;
        }
        out.empty(run, columns.end);
    }

    /// A pixel of sample `i` of `src` alone, with `L` alpha lanes (a holdout's: nothing), in
    /// a row of `N` colours.
    #[inline(always)]
    fn one<const L: usize, const N: usize>(
        &self,
        src: &Source<'a>,
        i: usize,
        pixel: &mut [f32],
        ids: &mut [u32],
    ) {
        if src.holdout {
            empty(pixel, self.colours::<N>() + L + 1);
            ids.fill(NO_ID);
            return;
        }
        let colour = |ch: usize| src.colours[ch].map(|c| c[i]);
        self.one_sample::<L, N>(src, i, colour, |l| src.lanes[l].at(i), pixel, ids);
    }

    /// The pixel of an element's sample `i` of `src` alone in a row of `N` colours, its
    /// colours and alphas read by `colour(channel)` and `alpha(lane)`: in front of it the
    /// transmittance is 1, which leaves every product and sum of [`FlatFast::over`] exact, so
    /// the pixel is the sample's own values.
    #[inline(always)]
    fn one_sample<const L: usize, const N: usize>(
        &self,
        src: &Source<'a>,
        i: usize,
        colour: impl Fn(usize) -> Option<f32>,
        alpha: impl Fn(usize) -> f64,
        pixel: &mut [f32],
        ids: &mut [u32],
    ) {
        let ncol = self.colours::<N>();
        if !ids.is_empty() {
            ids.fill(NO_ID);
            if seen(1.0, alpha(0)) {
                write_ids(ids, src, i);
            }
        }
        for (ch, out) in pixel[..ncol].iter_mut().enumerate() {
            *out = colour(ch).map_or(0.0, |c| (0.0 + f64::from(c)) as f32);
        }
        let a0 = 0.0 + alpha(0);
        for l in 0..L {
            pixel[ncol + l] = (0.0 + alpha(l)) as f32;
        }
        let mut depth = Depth::new(self.mode);
        depth.add(src.z[i], src.zback_at(i), a0, a0);
        pixel[ncol + L] = depth.value();
    }

    /// Front-to-back over of the gathered samples with `L` alpha lanes and `N` colours,
    /// written to `pixel`; false when the pixel turns out to be the engine's. Volumes are
    /// taken whole (what the engine does with a layered pixel), unless holdout samples share
    /// the pixel. One input whose lanes are channels of their own goes through
    /// [`FlatFast::over_input`], any other pixel through [`FlatFast::over_merged`].
    fn over<const L: usize, const N: usize>(
        &self,
        scan: &RowScan<'a>,
        pixel: &mut [f32],
        ids: &mut [u32],
    ) -> bool {
        if let [(input, range)] = &scan.active[..] {
            let src = &self.sweep.sources()[*input as usize];
            if let Some(lanes) = single_lanes::<L>(src) {
                let colours = Colours::of(src, &self.sweep.plan);
                self.over_input::<L, N>(src, lanes, &colours, range.clone(), pixel, ids);
                return true;
            }
        }
        self.over_merged::<L, N>(scan, pixel, ids)
    }

    /// [`FlatFast::over`] of any gathered samples, in one pass in front-to-back order: each
    /// colour's sum gets a sample's term (the transmittance in front of it times its colour)
    /// before the transmittance moves on, the order and products the engine has. Holdout
    /// samples dim what is behind them and add nothing.
    fn over_merged<const L: usize, const N: usize>(
        &self,
        scan: &RowScan<'a>,
        pixel: &mut [f32],
        ids: &mut [u32],
    ) -> bool {
        let sources = self.sweep.sources();
        let plan = &self.sweep.plan;
        let holdouts = scan
            .active
            .iter()
            .any(|(k, _)| sources[*k as usize].holdout);
        let colour_lanes: [usize; N] =
            std::array::from_fn(|ch| plan.colour_lanes.get(ch).copied().unwrap_or(0));
        let mut over = Over::<L, N>::new(self.mode, ids);
        let mut engine = false;
        // Samples behind the first whose transmittance is 0 in every lane add nothing.
        scan.each(|input, i| {
            let src: &Source = &sources[input as usize];
            let (z, zb) = (src.z[i], src.zback_at(i));
            if holdouts && zb > z {
                engine = true;
                return false;
            }
            let a: [f64; L] = std::array::from_fn(|l| src.lanes[l].at(i));
            if !src.holdout {
                let colour = |ch: usize| src.colours.get(ch).copied().flatten().map(|c| c[i]);
                over.add(&a, colour, &colour_lanes, (z, zb), (src, i), ids);
            }
            over.dim(&a)
        });
        if engine {
            return false;
        }
        over.write(pixel, plan.colour_names.len());
        true
    }
}

impl<'a> FlatFast<'_, 'a> {
    /// The colours of a row composited with `N` colours: `N` itself from 1 to 4 (see
    /// [`FlatFast::row`]), a constant when compiling, else the plan's count.
    #[inline(always)]
    fn colours<const N: usize>(&self) -> usize {
        let n = self.sweep.plan.colour_names.len();
        if N > 0 && N < WIDE {
            debug_assert_eq!(n, N);
            N
        } else {
            n
        }
    }

    /// [`FlatFast::over`] of the samples `range` of one input whose `L` lanes are channels
    /// of their own (`lanes`), with at most `N` colours: the same products and sums in the
    /// same order, in one pass over the samples (each colour's sum gets the sample's term
    /// before the transmittance moves on), with nothing looked up per sample. One input alone
    /// holds no holdout samples beside its own: a holdout input leaves the pixel empty, and an
    /// element's volumes are taken whole.
    #[inline(always)]
    fn over_input<const L: usize, const N: usize>(
        &self,
        src: &Source<'a>,
        lanes: [&'a [f32]; L],
        colours: &Colours<'a, N>,
        range: std::ops::Range<usize>,
        pixel: &mut [f32],
        ids: &mut [u32],
    ) {
        let ncol = self.colours::<N>();
        if src.holdout {
            empty(pixel, ncol + L + 1);
            if !ids.is_empty() {
                ids.fill(NO_ID);
            }
            return;
        }
        if range.len() == 1 {
            let i = range.start;
            let colour = |ch: usize| colours.colours[ch].map(|c| c[i]);
            self.one_sample::<L, N>(src, i, colour, |l| f64::from(lanes[l][i]), pixel, ids);
            return;
        }
        let (z, zb) = (&src.z, &src.zback);
        let Colours {
            colours,
            lanes: colour_lanes,
        } = colours;
        let mut over = Over::<L, N>::new(self.mode, ids);
        for k in range {
            let a: [f64; L] = std::array::from_fn(|l| f64::from(lanes[l][k]));
            let colour = |ch: usize| colours[ch].map(|c| c[k]);
            over.add(&a, colour, colour_lanes, (z[k], zb[k]), (src, k), ids);
            if !over.dim(&a) {
                break;
            }
        }
        over.write(pixel, ncol);
    }
}

/// The most colours [`FlatFast::over_input`] takes; a pixel of more is composited by the
/// general path.
const WIDE: usize = 16;

/// An input's samples of the plan's first `N` colours (none where it lacks one, or past the
/// plan's colours) and the alpha lane of each, looked up once for many pixels.
pub(super) struct Colours<'a, const N: usize> {
    colours: [Option<&'a [f32]>; N],
    lanes: [usize; N],
}

impl<'a, const N: usize> Colours<'a, N> {
    fn of(src: &Source<'a>, plan: &crate::engine::plan::Plan) -> Self {
        Colours {
            colours: std::array::from_fn(|ch| src.colours.get(ch).copied().flatten()),
            lanes: std::array::from_fn(|ch| plan.colour_lanes.get(ch).copied().unwrap_or(0)),
        }
    }
}

/// Whether an element sample of alpha `a` (lane 0) behind the transmittance `front` is seen,
/// as the engine tests it: a pixel's ids are those of its first sample seen ([`NO_ID`] when
/// none is).
#[inline]
fn seen(front: f64, a: f64) -> bool {
    front * (0.0 + a) > 0.0
}

/// Writes to `ids` those of sample `i` of `src` ([`NO_ID`] where it lacks a channel).
#[inline]
fn write_ids(ids: &mut [u32], src: &Source, i: usize) {
    for (d, c) in ids.iter_mut().zip(&src.ids) {
        *d = c.map_or(NO_ID, |c| c[i]);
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
    use crate::engine::test_cases::{lowres_composites, mixed_composites, mixed_inputs, scenes};
    use crate::engine::Route;
    use crate::image::DeepImage;
    use crate::options::{Coincidence, DepthMode, Model, Options};
    use crate::test_images::{real_files, varied, Channels};
    use crate::window::Window;
    use proptest::prelude::*;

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
        assert_bits(inputs, what);
    }

    /// The fast path's result and the engine's, bit for bit, under every option that reaches
    /// the flat consumer, whatever share each takes.
    fn assert_bits(inputs: &[(&DeepImage, Part)], what: &str) {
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
    fn rows_of_several_words_and_parts_of_rows_are_the_whole_rows() {
        // 150 columns: a row's flags span three words, and from the second row on they start
        // inside a word (150 is not a multiple of 64).
        let w = Window::new(-5, 3, 144, 9);
        let img = varied(6, w, Channels::RGBA, false);
        assert_same(
            &[(&img, Part::Element)],
            true,
            "flatten of rows of three words",
        );
        let parts = [0..1, 1..64, 63..65, 64..128, 70..149, 127..150, 149..150];
        assert_row_parts(&[(&img, Part::Element)], &parts);
    }

    #[test]
    fn merges_and_cutouts_are_the_engines_bit_for_bit() {
        let inputs = mixed_inputs(11, Window::new(0, 0, 19, 15));
        for (composite, what) in mixed_composites(&inputs) {
            assert_same(&composite, true, what);
        }
    }

    #[test]
    fn real_files_are_the_engines_bit_for_bit() {
        let Some((lowres, ids)) = real_files() else {
            return;
        };
        let e = Part::Element;
        for img in lowres.iter().chain(&ids) {
            assert_same(&[(img, e)], false, "flatten of a real file");
        }
        for (composite, what) in lowres_composites(&lowres) {
            assert_same(&composite, false, what);
        }
    }

    /// One row of `inputs` through the fast path over `columns` (the engine's pixels marked by
    /// their column), every other value left as it was: NaN depths, which no path writes.
    fn fast_row(
        inputs: &[(&DeepImage, Part)],
        y: i32,
        columns: std::ops::Range<usize>,
    ) -> Vec<f32> {
        let sweep = Sweep::new(inputs, &Options::default()).unwrap();
        let path = FlatFast::new(&sweep, DepthMode::Front);
        let nch = sweep.plan.colour_names.len() + sweep.plan.lanes + 1;
        let nid = sweep.plan.id_names.len();
        let width = sweep.plan.window.width();
        let mut values = vec![0.0; width * nch];
        for depth in values.iter_mut().skip(nch - 1).step_by(nch) {
            *depth = f32::NAN;
        }
        let mut ids = vec![0; width * nid];
        let mut out = ImageRow {
            values: &mut values,
            ids: &mut ids,
            nch,
            nid,
        };
        let engine = |x: i32, pixel: &mut [f32], _: &mut [u32]| pixel.fill(x as f32);
        path.row(y, columns, &mut out, &mut Scratch::default(), engine);
        values
    }

    /// Every row of `inputs` through the fast path writes every pixel, and each of `parts` of
    /// a row is that part of the whole row, the pixels outside it untouched.
    fn assert_row_parts(inputs: &[(&DeepImage, Part)], parts: &[std::ops::Range<usize>]) {
        let sweep = Sweep::new(inputs, &Options::default()).unwrap();
        let w = sweep.plan.window;
        let nch = sweep.plan.colour_names.len() + sweep.plan.lanes + 1;
        for y in w.y_min..=w.y_max {
            let whole = fast_row(inputs, y, 0..w.width());
            assert!(
                whole.iter().all(|v| !v.is_nan()),
                "row {y}: a pixel left unwritten"
            );
            let untouched = fast_row(inputs, y, 0..0);
            for columns in parts {
                let part = fast_row(inputs, y, columns.clone());
                for (px, p) in part.chunks(nch).enumerate() {
                    let want = if columns.contains(&px) {
                        &whole
                    } else {
                        &untouched
                    };
                    for (a, b) in p.iter().zip(&want[px * nch..(px + 1) * nch]) {
                        assert_eq!(a.to_bits(), b.to_bits(), "row {y}, {columns:?}, {px}");
                    }
                }
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

        /// Up to six inputs over windows of up to 200 columns at any offset (rows of several
        /// flag words, unaligned), sparse or not, points, volumes, coloured alphas and ids
        /// mixed, some of them holdouts: the fast path is the engine's bit for bit, and any
        /// part of a row is that part of the whole row.
        #[test]
        fn random_windows_and_runs_are_the_engines_bit_for_bit(
            scene in scenes(),
            cut in (0usize..400, 0usize..400),
        ) {
            let images = scene.images();
            let inputs = scene.parts(&images);
            assert_bits(&inputs, "random composite");
            let width = Sweep::new(&inputs, &Options::default()).unwrap().plan.window.width();
            let (a, b) = (cut.0 % (width + 1), cut.1 % (width + 1));
            let (a, b) = (a.min(b), a.max(b));
            assert_row_parts(&inputs, &[a..b, b..width]);
        }
    }
}
