//! The deep fast path's rows without holdouts and without subdivision, where every output
//! sample is an input's sample copied (alpha clamped to [0, 1], -0 made +0): the row's
//! columns are classed 64 at a time from the inputs' occupied flags ([`RowScan::classify`]),
//! and a stretch of columns where one input alone has layered pixels, empty columns between,
//! is one run of that input's samples, the same run in the output, copied a channel at a
//! time. A column where inputs meet is merged as in [`DeepFast::fill_row`]; every other is
//! the engine's. The counts and samples are those of the column-by-column path (tests in
//! `mod.rs`).

use super::{alpha, colour, DeepFast};
use crate::engine::deep_out::RowOut;
use crate::engine::rows::{bit, each_bit, next_bit, Classes, RowScan};
use crate::engine::source::{Lane, Source};
use std::ops::Range;

impl<'s, 'a> DeepFast<'s, 'a> {
    /// [`DeepFast::count_row`] of the started row.
    pub(super) fn count_copies(
        &self,
        scan: &mut RowScan<'a>,
        classes: &mut Classes,
        counts: &mut [usize],
        engine: &mut impl FnMut(i32) -> usize,
    ) {
        scan.classify(0..counts.len(), classes);
        let x0 = self.sweep.plan.window.x_min;
        for k in 0..scan.on_row() {
            let (_, offsets, column, layered, base) = scan.input_on_row(k);
            each_bit(classes.alone(k), |px| {
                let i = px - column;
                counts[px] = if layered.at(base + i) {
                    offsets[i + 1] - offsets[i]
                } else {
                    engine(x0 + px as i32)
                };
            });
        }
        each_bit(classes.meeting(), |px| {
            counts[px] = match scan.gather(px) {
                Some(n) if self.take(scan, Some(n)) => n,
                _ => engine(x0 + px as i32),
            };
        });
    }

    /// [`DeepFast::fill_row`] of the started row.
    pub(super) fn fill_copies(
        &self,
        scan: &mut RowScan<'a>,
        classes: &mut Classes,
        out: &mut RowOut,
        engine: &mut impl FnMut(i32, &mut RowOut, &mut usize),
    ) {
        scan.classify(0..self.sweep.plan.window.width(), classes);
        let x0 = self.sweep.plan.window.x_min;
        let occupied = classes.occupied();
        let mut at = 0;
        let mut next = next_bit(occupied, 0);
        while let Some(px) = next {
            next = next_bit(occupied, px + 1);
            if bit(classes.meeting(), px) {
                let n = scan.gather(px);
                if self.take(scan, n) {
                    self.copies(scan, out, &mut at);
                } else {
                    engine(x0 + px as i32, out, &mut at);
                }
                continue;
            }
            let k = (0..scan.on_row())
                .find(|&k| bit(classes.alone(k), px))
                .expect("an occupied column not met is one input's");
            let (input, offsets, column, layered, base) = scan.input_on_row(k);
            if !layered.at(base + px - column) {
                engine(x0 + px as i32, out, &mut at);
                continue;
            }
            // The stretch: the next occupied columns while they are this input's alone and
            // layered (the empty columns between hold none of its samples).
            let mut end = px + 1;
            while let Some(c) = next {
                if !bit(classes.alone(k), c) || !layered.at(base + c - column) {
                    break;
                }
                end = c + 1;
                next = next_bit(occupied, end);
            }
            let samples = offsets[px - column]..offsets[end - column];
            self.copy_run(input, samples, out, &mut at);
        }
    }

    /// [`DeepFast::samples`] without holdouts, where the rescale is exactly 1 and every
    /// sample is its input's, copied: the samples of one input as one run, merged ones a
    /// channel at a time down the merged list.
    pub(super) fn copies(&self, scan: &RowScan, out: &mut RowOut, at: &mut usize) {
        if let [(input, range)] = &scan.active[..] {
            return self.copy_run(*input, range.clone(), out, at);
        }
        let plan = &self.sweep.plan;
        let sources = self.sweep.sources();
        let merged = &scan.merged[..];
        let to = *at..*at + merged.len();
        *at = to.end;
        let alpha0 = 1 + usize::from(plan.has_zback);
        let colour0 = alpha0 + plan.lanes;
        // A channel at a time, each sample looked up in its input.
        let each = |o: &mut [f32], v: fn(&Source, usize, usize) -> f32, k: usize| {
            for (o, &(input, i)) in o.iter_mut().zip(merged) {
                *o = v(&sources[input as usize], i, k);
            }
        };
        each(&mut out.floats[0][to.clone()], |src, i, _| src.z[i], 0);
        if plan.has_zback {
            each(&mut out.floats[1][to.clone()], |src, i, _| src.zback[i], 0);
        }
        for l in 0..plan.lanes {
            let o = &mut out.floats[alpha0 + l][to.clone()];
            each(o, |src, i, l| alpha(1.0, src.lanes[l].at(i)) as f32, l);
        }
        for ch in 0..plan.colour_names.len() {
            let o = &mut out.floats[colour0 + ch][to.clone()];
            each(
                o,
                |src, i, ch| src.colours[ch].map_or(0.0, |c| colour(1.0, c[i])),
                ch,
            );
        }
        for (k, o) in out.uints.iter_mut().enumerate() {
            for (o, &(input, i)) in o[to.clone()].iter_mut().zip(merged) {
                *o = sources[input as usize].ids[k].map_or(0, |id| id[i]);
            }
        }
    }

    /// Writes samples `range` of `input` from `*at` as [`DeepFast::samples`] does without
    /// holdouts.
    fn copy_run(&self, input: u32, range: Range<usize>, out: &mut RowOut, at: &mut usize) {
        let plan = &self.sweep.plan;
        let src: &Source = &self.sweep.sources()[input as usize];
        let to = *at..*at + range.len();
        *at = to.end;
        let lanes = plan.lanes;
        let alpha0 = 1 + usize::from(plan.has_zback);
        let colour0 = alpha0 + lanes;
        out.floats[0][to.clone()].copy_from_slice(&src.z[range.clone()]);
        if plan.has_zback {
            out.floats[1][to.clone()].copy_from_slice(&src.zback[range.clone()]);
        }
        for l in 0..lanes {
            let o = &mut out.floats[alpha0 + l][to.clone()];
            match src.lanes[l] {
                Lane::One(a) => {
                    for (o, &a) in o.iter_mut().zip(&a[range.clone()]) {
                        *o = alpha(1.0, f64::from(a)) as f32;
                    }
                }
                lane => {
                    for (o, i) in o.iter_mut().zip(range.clone()) {
                        *o = alpha(1.0, lane.at(i)) as f32;
                    }
                }
            }
        }
        for (ch, c) in src.colours.iter().enumerate() {
            let o = &mut out.floats[colour0 + ch][to.clone()];
            match c {
                Some(c) => {
                    for (o, &c) in o.iter_mut().zip(&c[range.clone()]) {
                        *o = colour(1.0, c);
                    }
                }
                None => o.fill(0.0),
            }
        }
        for (o, id) in out.uints.iter_mut().zip(&src.ids) {
            let o = &mut o[to.clone()];
            match id {
                Some(id) => o.copy_from_slice(&id[range.clone()]),
                None => o.fill(0),
            }
        }
    }
}
