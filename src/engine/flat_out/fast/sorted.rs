//! The fast path's rows where several inputs have samples, their pixels taken by the work they
//! need rather than in column order: which inputs have samples at each column is found an
//! input at a time, the row's columns are sorted into lists (one per input alone there, one
//! of inputs meeting, one of empty columns), and each list is composited in a loop of its
//! own, where a pixel's branches are those of its neighbours. Every pixel goes through the
//! calls it would in column order ([`FlatFast::over_input`] for one input alone,
//! [`FlatFast::column`] for the others), so the row is the same bit for bit; only the order
//! its pixels are written in differs.

use super::meeting::Table;
use super::{FlatFast, RowOut};
use crate::engine::rows::{RowScan, MAX_OCCUPIED};
use crate::math::sum::PLAIN_MAX;

/// Per-thread memory of the sorted rows, reused from row to row.
#[derive(Default)]
pub(super) struct Lists {
    /// Per column, which inputs have samples there (see [`RowScan::occupy`]).
    occupied: Vec<u8>,
    /// The lists of columns, `width` slots each: one per input alone, the meeting columns,
    /// the empty ones.
    columns: Vec<u32>,
}

impl<'s, 'a> FlatFast<'s, 'a> {
    /// Composites `columns` of the row started in `scan` (two or more inputs on it) into `out`
    /// through `table`, the pixels sorted by their work; false (nothing written) for a row of
    /// one input or of more than [`MAX_OCCUPIED`].
    pub(super) fn sorted_row<const L: usize, const N: usize>(
        &self,
        scan: &mut RowScan<'a>,
        lists: &mut Lists,
        table: &Table<'s, 'a, L, N>,
        columns: std::ops::Range<usize>,
        out: &mut impl RowOut,
        engine: &mut impl FnMut(i32, &mut [f32], &mut [u32]),
    ) -> bool {
        let inputs = scan.on_row();
        if inputs < 2 {
            return false;
        }
        let width = columns.len();
        if !scan.occupy(columns.clone(), &mut lists.occupied) {
            return false;
        }
        // List `k` holds the columns of input `k` alone, list `inputs` the meeting ones, list
        // `inputs + 1` the empty ones. Every slot read is written first: the lists need no
        // clearing.
        let (meeting, empty) = (inputs, inputs + 1);
        if lists.columns.len() < (empty + 1) * width {
            lists.columns.resize((empty + 1) * width, 0);
        }
        let mut len = [0usize; MAX_OCCUPIED + 2];
        for (j, &m) in lists.occupied.iter().enumerate() {
            let list = if m == 0 {
                empty
            } else if m & (m - 1) == 0 {
                m.trailing_zeros() as usize
            } else {
                meeting
            };
            lists.columns[list * width + len[list]] = j as u32;
            len[list] += 1;
        }
        let list = |l: usize| l * width..l * width + len[l];
        // The empty columns, a run at a time.
        let mut run = 0..0;
        for &j in &lists.columns[list(empty)] {
            let j = j as usize;
            if j != run.end {
                out.empty(columns.start + run.start, columns.start + run.end);
                run.start = j;
            }
            run.end = j + 1;
        }
        out.empty(columns.start + run.start, columns.start + run.end);
        let x_min = self.sweep.plan.window.x_min;
        for k in 0..inputs {
            let (input, offsets, column, layered, base) = scan.input_on_row(k);
            let Some(r) = table.get(input) else {
                for &j in &lists.columns[list(k)] {
                    let px = columns.start + j as usize;
                    let n = scan.gather(px);
                    self.column::<L, N>(scan, Some(table), px, n, out, engine);
                }
                continue;
            };
            for &j in &lists.columns[list(k)] {
                let px = columns.start + j as usize;
                let i = px - column;
                let (s0, s1) = (offsets[i], offsets[i + 1]);
                let (pixel, pixel_ids) = out.pixel(px);
                if s1 - s0 <= PLAIN_MAX && layered.at(base + i) {
                    self.over_input::<L, N>(r.src, r.lanes, &r.colours, s0..s1, pixel, pixel_ids);
                } else {
                    engine(x_min + px as i32, pixel, pixel_ids);
                }
                out.done(px);
            }
        }
        for &j in &lists.columns[list(meeting)] {
            let px = columns.start + j as usize;
            let n = scan.gather(px);
            self.column::<L, N>(scan, Some(table), px, n, out, engine);
        }
        true
    }
}
