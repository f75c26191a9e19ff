//! The fast path's rows where several inputs have samples, their pixels taken by the work they
//! need rather than in column order: the row's columns are classed 64 at a time from the
//! inputs' occupied flags ([`RowScan::classify`]: one class per input alone there, one of
//! inputs meeting, one of empty columns), and each class is composited in a loop of its own,
//! where a pixel's branches are those of its neighbours. Every pixel goes through the
//! calls it would in column order ([`FlatFast::over_input`] for one input alone,
//! [`FlatFast::column`] for the others), so the row is the same bit for bit; only the order
//! its pixels are written in differs.

use super::meeting::Table;
use super::{FlatFast, RowOut};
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
        each_bit(classes.meeting(), |j| {
            let px = columns.start + j;
            let n = scan.gather(px);
            self.column::<L, N>(scan, Some(table), px, n, out, engine);
        });
        true
    }
}
