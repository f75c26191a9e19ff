//! The deep fast path: a pixel whose inputs are layered there, and stay layered when merged,
//! becomes its samples in merged order, each one output sample, with no keys, sort or groups:
//! a merge copies them, a cutout re-expresses them against the output's own transmittance.
//! Volumes are taken whole where the engine takes them whole (no holdout samples in the pixel,
//! and no subdivision of lone volumes). Every other pixel is the engine's, and the result is
//! the engine's bit for bit (tests below).

mod copies;

use super::RowOut;
use crate::channel::LANES;
use crate::engine::rows::{Classes, RowScan};
use crate::engine::source::Source;
use crate::engine::sweep::Sweep;

/// The fast path, bound to a sweep's inputs.
pub(super) struct DeepFast<'s, 'a> {
    sweep: &'s Sweep<'a>,
    /// Per input, the colours it has: (output channel, samples).
    colours: Vec<Vec<(usize, &'a [f32])>>,
    /// No holdouts and no subdivision: every output sample is an input's, copied.
    copies: bool,
}

impl<'s, 'a> DeepFast<'s, 'a> {
    pub fn new(sweep: &'s Sweep<'a>) -> Self {
        DeepFast {
            sweep,
            colours: present_colours(sweep),
            copies: !sweep.plan.holdouts && !sweep.subdivides(),
        }
    }

    /// Merges a gathered column of the started row (`n`, from [`RowScan::each_column`]);
    /// false when it is the engine's.
    #[inline]
    fn take(&self, scan: &mut RowScan<'a>, n: Option<usize>) -> bool {
        let sweep = self.sweep;
        if n.is_none() || !scan.merge(sweep) {
            return false;
        }
        let sources = sweep.sources();
        let holdouts = scan
            .active
            .iter()
            .any(|(k, _)| sources[*k as usize].holdout);
        if !holdouts && !sweep.subdivides() {
            return true;
        }
        let mut volume = false;
        scan.each(|input, i| {
            let src = &sources[input as usize];
            volume = src.zback_at(i) > src.z[i];
            !volume
        });
        !volume
    }

    /// The output sample counts of row `y` into `counts`, asking `engine(x)` for the pixels
    /// the fast path cannot take (`classes`: the thread's memory for [`RowScan::classify`]).
    pub fn count_row(
        &self,
        y: i32,
        counts: &mut [usize],
        scan: &mut RowScan<'a>,
        classes: &mut Classes,
        mut engine: impl FnMut(i32) -> usize,
    ) {
        counts.fill(0);
        if !scan.start(self.sweep, y) {
            return;
        }
        if self.copies {
            return self.count_copies(scan, classes, counts, &mut engine);
        }
        let sources = self.sweep.sources();
        let x0 = self.sweep.plan.window.x_min;
        scan.each_column(|scan, px, n| {
            counts[px] = if self.take(scan, n) {
                let mut n = 0;
                scan.each(|input, _| {
                    n += usize::from(!sources[input as usize].holdout);
                    true
                });
                n
            } else {
                engine(x0 + px as i32)
            };
        });
    }

    /// Fills row `y` of the output from its start, asking `engine(x, out, at)` to write the
    /// pixels the fast path cannot take (at `*at`, advancing it).
    pub fn fill_row(
        &self,
        y: i32,
        out: &mut RowOut,
        scan: &mut RowScan<'a>,
        classes: &mut Classes,
        mut engine: impl FnMut(i32, &mut RowOut, &mut usize),
    ) {
        if !scan.start(self.sweep, y) {
            return;
        }
        if self.copies {
            return self.fill_copies(scan, classes, out, &mut engine);
        }
        let x0 = self.sweep.plan.window.x_min;
        let mut at = 0;
        scan.each_column(|scan, px, n| {
            if !self.take(scan, n) {
                engine(x0 + px as i32, out, &mut at);
            } else if self.sweep.plan.lanes == 1 {
                self.samples::<1>(scan, out, &mut at);
            } else {
                self.samples::<LANES>(scan, out, &mut at);
            }
        });
    }

    /// Writes the gathered samples with `L` alpha lanes from `*at`: each element sample as
    /// it is, or with holdouts in the composite, its visible alpha and colour re-expressed
    /// against what the output itself has accumulated (`own`).
    fn samples<const L: usize>(&self, scan: &RowScan, out: &mut RowOut, at: &mut usize) {
        let plan = &self.sweep.plan;
        if !plan.holdouts {
            return self.copies(scan, out, at);
        }
        let sources = self.sweep.sources();
        let alpha0 = 1 + usize::from(plan.has_zback);
        let colour0 = alpha0 + L;
        let mut front = [1.0f64; L];
        let mut own = [1.0f64; L];
        scan.each(|input, i| {
            let src: &Source = &sources[input as usize];
            let mut a = [0.0f64; L];
            for (l, a) in a.iter_mut().enumerate() {
                *a = src.lanes[l].at(i);
            }
            if !src.holdout {
                let s = *at;
                *at += 1;
                let mut rescale = [1.0f64; L];
                for l in 0..L {
                    rescale[l] = if own[l] > 0.0 { front[l] / own[l] } else { 0.0 };
                }
                out.floats[0][s] = src.z[i];
                if plan.has_zback {
                    out.floats[1][s] = src.zback_at(i);
                }
                for l in 0..L {
                    let v = alpha(rescale[l], a[l]);
                    own[l] *= 1.0 - v;
                    out.floats[alpha0 + l][s] = v as f32;
                }
                for ch in 0..plan.colour_names.len() {
                    out.floats[colour0 + ch][s] = 0.0;
                }
                for &(ch, c) in &self.colours[input as usize] {
                    out.floats[colour0 + ch][s] = colour(rescale[plan.colour_lanes[ch]], c[i]);
                }
                for (o, id) in out.uints.iter_mut().zip(&src.ids) {
                    o[s] = id.map_or(0, |id| id[i]);
                }
            }
            for l in 0..L {
                front[l] *= 1.0 - a[l];
            }
            true
        });
    }
}

/// An output sample's alpha: the input's `a` rescaled, clamped to [0, 1] (-0 made +0).
#[inline]
pub(super) fn alpha(rescale: f64, a: f64) -> f64 {
    (rescale * (0.0 + a)).clamp(0.0, 1.0)
}

/// An output sample's colour: the input's `c` rescaled (-0 made +0).
#[inline]
pub(super) fn colour(rescale: f64, c: f32) -> f32 {
    (rescale * (0.0 + f64::from(c))) as f32
}

/// Per input of `sweep`, the output colours it has: (output channel, its samples).
fn present_colours<'a>(sweep: &Sweep<'a>) -> Vec<Vec<(usize, &'a [f32])>> {
    sweep
        .sources()
        .iter()
        .map(|src| {
            src.colours
                .iter()
                .enumerate()
                .filter_map(|(ch, c)| c.map(|c| (ch, c)))
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::composite;
    use super::DeepFast;
    use crate::channel::ChannelData;
    use crate::engine::plan::Part;
    use crate::engine::rows::{Classes, RowScan};
    use crate::engine::sweep::Sweep;
    use crate::engine::test_cases::{lowres_composites, mixed_composites, mixed_inputs, scenes};
    use crate::engine::Route;
    use crate::image::DeepImage;
    use crate::options::Options;
    use crate::test_images::{every_policy, real_files};
    use crate::window::Window;
    use proptest::prelude::*;

    /// How many non-empty pixels the fast path takes, and how many it leaves to the engine.
    fn shares(inputs: &[(&DeepImage, Part)], options: &Options) -> (usize, usize) {
        let mut sweep = Sweep::new(inputs, options).unwrap();
        sweep.bound_spans(options.tolerance);
        let path = DeepFast::new(&sweep);
        let w = sweep.plan.window;
        let (mut counts, mut engine) = (vec![0; w.width()], 0);
        let mut busy = 0;
        for y in w.y_min..=w.y_max {
            path.count_row(
                y,
                &mut counts,
                &mut RowScan::default(),
                &mut Classes::default(),
                |_| {
                    engine += 1;
                    0
                },
            );
            busy += (w.x_min..=w.x_max)
                .filter(|&x| sweep.sample_count(x, y) > 0)
                .count();
        }
        (busy - engine, engine)
    }

    /// The fast path's deep result and the engine's: the same offsets and every channel bit
    /// for bit, under both models (the linear one subdivides lone volumes, the exponential
    /// one does not without holdouts) and both kinds of coincidence policy; the fast path
    /// must have had pixels to do, and the engine too when `mixed`.
    fn assert_same(inputs: &[(&DeepImage, Part)], mixed: bool, what: &str) {
        let (fast, engine) = shares(inputs, &Options::default());
        assert!(
            fast > 0 && (engine > 0 || !mixed),
            "{what}: {fast} fast, {engine} engine"
        );
        assert_bits(inputs, what);
    }

    /// The fast path's deep result and the engine's, bit for bit, under every policy, whatever
    /// share each takes.
    fn assert_bits(inputs: &[(&DeepImage, Part)], what: &str) {
        for options in every_policy() {
            let (fast, fb) = composite(inputs, &options, Route::Auto).unwrap();
            let (engine, eb) = composite(inputs, &options, Route::EngineOnly).unwrap();
            assert_eq!(fb.to_bits(), eb.to_bits(), "{what}: bounds");
            assert_eq!(fast.offsets(), engine.offsets(), "{what}, {options:?}");
            for (f, e) in fast.channels().iter().zip(engine.channels()) {
                assert_eq!((&f.name, f.sample_type), (&e.name, e.sample_type));
                let same = match (&f.data, &e.data) {
                    (ChannelData::Float(f), ChannelData::Float(e)) => f
                        .iter()
                        .zip(e)
                        .position(|(a, b)| a.to_bits() != b.to_bits()),
                    (ChannelData::Uint(f), ChannelData::Uint(e)) => {
                        f.iter().zip(e).position(|(a, b)| a != b)
                    }
                    _ => Some(0),
                };
                assert_eq!(same, None, "{what}, {options:?}: channel {}", f.name);
            }
        }
    }

    #[test]
    fn merges_and_cutouts_are_the_engines_bit_for_bit() {
        let inputs = mixed_inputs(21, Window::new(0, 0, 23, 17));
        for img in &inputs[..3] {
            assert_same(&[(img, Part::Element)], true, "tidy");
        }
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
        for img in ids.iter() {
            assert_same(&[(img, e)], false, "tidy of a deep-ID file");
        }
        for (composite, what) in lowres_composites(&lowres) {
            assert_same(&composite, true, what);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

        /// Random composites ([`scenes`]): the fast path's deep result is the engine's.
        #[test]
        fn random_windows_and_runs_are_the_engines_bit_for_bit(
            scene in scenes(),
        ) {
            let images = scene.images();
            assert_bits(&scene.parts(&images), "random composite");
        }
    }
}
