//! The fast path's rows where several inputs have samples, their pixels taken by the work they
//! need rather than in column order: the row's columns are classed 64 at a time from the
//! inputs' occupied flags ([`RowScan::classify`]: one class per input alone there, one of
//! inputs meeting, one of empty columns), and each class is composited in a loop of its own,
//! where a pixel's branches are those of its neighbours; the meeting columns a loop per set
//! of inputs meeting there, so that a pixel finds its inputs without looking. Every pixel
//! goes through the calls it would in column order ([`FlatFast::over_input`] for one input
//! alone, [`FlatFast::meet_resolved`] or [`FlatFast::column`] for the others), so the row is
//! the same bit for bit; only the order its pixels are written in differs.

use super::meeting::Table;
use super::{FlatFast, RowOut};
use crate::engine::merge::Active;
use crate::engine::rows::{each_bit, Classes, RowScan};
use crate::math::sum::PLAIN_MAX;

impl<'s, 'a> FlatFast<'s, 'a> {
    /// Composites `columns` of the row started in `scan` (two or more inputs on it) into `out`
    /// through `table`, the pixels sorted by their work; false (nothing written) for a row of
    /// one input.
    pub(super) fn sorted_row<const L: usize, const N: usize>(
        &self,
        scan: &mut RowScan<'a>,
        classes: &mut Classes,
        table: &Table<'s, 'a, L, N>,
        columns: std::ops::Range<usize>,
        out: &mut impl RowOut,
        engine: &mut impl FnMut(i32, &mut [f32], &mut [u32]),
    ) -> bool {
        let inputs = scan.on_row();
        if inputs < 2 {
            return false;
        }
        scan.classify(columns.clone(), classes);
        // The empty columns, a run at a time.
        let mut run = 0..0;
        each_bit(classes.empty(), |j| {
            if j != run.end {
                out.empty(columns.start + run.start, columns.start + run.end);
                run.start = j;
            }
            run.end = j + 1;
        });
        out.empty(columns.start + run.start, columns.start + run.end);
        let x_min = self.sweep.plan.window.x_min;
        for k in 0..inputs {
            let (input, offsets, column, layered, base) = scan.input_on_row(k);
            let Some(r) = table.get(input) else {
                each_bit(classes.alone(k), |j| {
                    let px = columns.start + j;
                    let n = scan.gather(px);
                    self.column::<L, N>(scan, Some(table), px, n, out, engine);
                });
                continue;
            };
            each_bit(classes.alone(k), |j| {
                let px = columns.start + j;
                let i = px - column;
                let (s0, s1) = (offsets[i], offsets[i + 1]);
                let (pixel, pixel_ids) = out.pixel(px);
                if s1 - s0 <= PLAIN_MAX && layered.at(base + i) {
                    self.over_input::<L, N>(r.src, r.lanes, &r.colours, s0..s1, pixel, pixel_ids);
                } else {
                    engine(x_min + px as i32, pixel, pixel_ids);
                }
                out.done(px);
            });
        }
        let inputs = scan.on_row();
        if inputs > MAX_SET_INPUTS {
            each_bit(classes.meeting(), |j| {
                let px = columns.start + j;
                let n = scan.gather(px);
                self.column::<L, N>(scan, Some(table), px, n, out, engine);
            });
            return true;
        }
        for set in 1..1u32 << inputs {
            let (scan, classes, columns) = (&mut *scan, &*classes, columns.clone());
            match set.count_ones() {
                2 => self.meeting_set::<L, N, 2>(scan, classes, table, set, columns, out, engine),
                3 => self.meeting_set::<L, N, 3>(scan, classes, table, set, columns, out, engine),
                4 => self.meeting_set::<L, N, 4>(scan, classes, table, set, columns, out, engine),
                _ => {}
            }
        }
        true
    }

    /// The columns of the row where exactly the row's inputs in `set` (bit `k` for the row's
    /// `k`th input; `M` of them) meet, composited as [`FlatFast::column`] would: each pixel
    /// through [`FlatFast::meet_resolved`] when its inputs are layered there and its samples
    /// few enough, the others through [`FlatFast::column`] itself. The inputs are known for
    /// the whole loop, so a pixel looks none up.
    #[allow(clippy::too_many_arguments)]
    fn meeting_set<const L: usize, const N: usize, const M: usize>(
        &self,
        scan: &mut RowScan<'a>,
        classes: &Classes,
        table: &Table<'s, 'a, L, N>,
        set: u32,
        columns: std::ops::Range<usize>,
        out: &mut impl RowOut,
        engine: &mut impl FnMut(i32, &mut [f32], &mut [u32]),
    ) {
        // The set's inputs in the row's order, the order `RowScan::gather` gives them.
        let mut members = [0usize; M];
        let mut m = 0;
        for k in 0..scan.on_row() {
            if set >> k & 1 == 1 {
                members[m] = k;
                m += 1;
            }
        }
        let rows = members.map(|k| scan.input_on_row(k));
        // The set's channels, found once for all its columns.
        let ins = table.resolve::<M>(rows.iter().map(|r| r.0));
        let x_min = self.sweep.plan.window.x_min;
        let meeting = classes.meeting();
        for (w, &word) in meeting.iter().enumerate() {
            // The meeting columns of this word with exactly the set's inputs there.
            let mut word = word;
            for k in 0..scan.on_row() {
                let has = classes.has(k)[w];
                word &= if set >> k & 1 == 1 { has } else { !has };
            }
            while word != 0 {
                let px = columns.start + w * 64 + word.trailing_zeros() as usize;
                word &= word - 1;
                let mut layered = true;
                let mut n = 0;
                // Filled in a plain loop: through `array::from_fn` the filling was a call of
                // its own per pixel.
                let mut active: [Active; M] = [const { (0, 0..0) }; M];
                for (a, &(input, offsets, column, flags, base)) in active.iter_mut().zip(&rows) {
                    let i = px - column;
                    let (s0, s1) = (offsets[i], offsets[i + 1]);
                    layered &= flags.at(base + i);
                    n += s1 - s0;
                    *a = (input, s0..s1);
                }
                let met = match &ins {
                    Some(ins) if layered && n <= PLAIN_MAX => {
                        let (pixel, pixel_ids) = out.pixel(px);
                        Some(self.meet_resolved::<L, N, M>(ins, &active, pixel, pixel_ids))
                    }
                    _ => None,
                };
                match met {
                    Some(true) => out.done(px),
                    Some(false) => {
                        let (pixel, pixel_ids) = out.pixel(px);
                        engine(x_min + px as i32, pixel, pixel_ids);
                        out.done(px);
                    }
                    None => {
                        let n = scan.gather(px);
                        self.column::<L, N>(scan, Some(table), px, n, out, engine);
                    }
                }
            }
        }
    }
}

/// The most inputs on a row whose meeting columns [`FlatFast::sorted_row`] takes a set of
/// inputs at a time (every set of two or more: 11 sets of 4); the most
/// [`FlatFast::over_meeting`] takes.
const MAX_SET_INPUTS: usize = 4;
