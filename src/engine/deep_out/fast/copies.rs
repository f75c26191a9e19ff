//! The deep fast path's rows without holdouts and without subdivision, where every output
//! sample is an input's sample copied (alpha clamped to [0, 1], -0 made +0): which inputs
//! have samples at each column is found an input at a time ([`RowScan::occupy`]), and a
//! stretch of columns where one input alone has layered pixels, empty columns between, is
//! one run of that input's samples, the same run in the output, copied a channel at a time.
//! A column where inputs meet is merged as in [`DeepFast::fill_row`]; every other is the
//! engine's. The counts and samples are those of the column-by-column path (tests in
//! `mod.rs`).

use super::{alpha, colour, DeepFast};
use crate::engine::deep_out::RowOut;
use crate::engine::rows::RowScan;
use crate::engine::source::{Lane, Source};
use std::ops::Range;

impl<'s, 'a> DeepFast<'s, 'a> {
    /// [`DeepFast::count_row`] of the started row; false (nothing counted) for a row of more
    /// than [`crate::engine::rows::MAX_OCCUPIED`] inputs.
    pub(super) fn count_copies(
        &self,
        scan: &mut RowScan<'a>,
        occupied: &mut Vec<u8>,
        counts: &mut [usize],
        engine: &mut impl FnMut(i32) -> usize,
    ) -> bool {
        if !scan.occupy(0..counts.len(), occupied) {
            return false;
        }
        let x0 = self.sweep.plan.window.x_min;
        for (px, &m) in occupied.iter().enumerate() {
            if m == 0 {
                continue;
            }
            counts[px] = if m & (m - 1) == 0 {
                let (_, offsets, column, layered, base) =
                    scan.input_on_row(m.trailing_zeros() as usize);
                let i = px - column;
                if layered.at(base + i) {
                    offsets[i + 1] - offsets[i]
                } else {
                    engine(x0 + px as i32)
                }
            } else {
                match scan.gather(px) {
                    Some(n) if self.take(scan, Some(n)) => n,
                    _ => engine(x0 + px as i32),
                }
            };
        }
        true
    }

    /// [`DeepFast::fill_row`] of the started row; false (nothing written) for a row of more
    /// than [`crate::engine::rows::MAX_OCCUPIED`] inputs.
    pub(super) fn fill_copies(
        &self,
        scan: &mut RowScan<'a>,
        occupied: &mut Vec<u8>,
        out: &mut RowOut,
        engine: &mut impl FnMut(i32, &mut RowOut, &mut usize),
    ) -> bool {
        let width = self.sweep.plan.window.width();
        if !scan.occupy(0..width, occupied) {
            return false;
        }
        let x0 = self.sweep.plan.window.x_min;
        let mut at = 0;
        let mut px = 0;
        while px < width {
            let m = occupied[px];
            if m == 0 {
                px += 1;
                continue;
            }
            if m & (m - 1) == 0 {
                let (input, offsets, column, layered, base) =
                    scan.input_on_row(m.trailing_zeros() as usize);
                // The stretch from `px` to the last of its columns of this input alone and
                // layered, with nothing else (but empty columns) between.
                let mut end = px;
                for (c, &here) in occupied.iter().enumerate().skip(px) {
                    if here == m && layered.at(base + c - column) {
                        end = c + 1;
                    } else if here != 0 {
                        break;
                    }
                }
                if end == px {
                    engine(x0 + px as i32, out, &mut at);
                    px += 1;
                } else {
                    let samples = offsets[px - column]..offsets[end - column];
                    self.copy_run(input, samples, out, &mut at);
                    px = end;
                }
                continue;
            }
            let n = scan.gather(px);
            if self.take(scan, n) {
                self.copies(scan, out, &mut at);
            } else {
                engine(x0 + px as i32, out, &mut at);
            }
            px += 1;
        }
        true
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
