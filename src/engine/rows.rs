//! The inputs along one output row, as the fast paths read them: which inputs have samples on
//! the row and, per column, the inputs' sample ranges when every one of them is layered there.

use super::merge::{merge_layered, Active};
use super::sweep::Sweep;
use crate::image::Layered;

/// An input's part of the current row: its offsets along the row (one per column plus one),
/// where its first column falls in the output row, and its layered flags from there.
struct RowInput<'a> {
    input: u32,
    offsets: &'a [usize],
    column: usize,
    layered: &'a Layered,
    base: usize,
}

/// Per-thread memory for scanning rows, reused from row to row.
#[derive(Default)]
pub(crate) struct RowScan<'a> {
    inputs: Vec<RowInput<'a>>,
    /// Columns of the output row.
    width: usize,
    /// The inputs with samples at the current column (see [`RowScan::gather`]).
    pub active: Vec<Active>,
    /// Their samples in front-to-back order (see [`RowScan::merge`]).
    pub merged: Vec<(u32, usize)>,
}

/// The most inputs on a row that [`RowScan::occupy`] takes: a bit each in a `u8`.
pub(crate) const MAX_OCCUPIED: usize = 8;

impl<'a> RowScan<'a> {
    /// Starts row `y` of `sweep`'s output window; false when no input has a sample on it.
    pub fn start(&mut self, sweep: &Sweep<'a>, y: i32) -> bool {
        self.inputs.clear();
        let x0 = sweep.plan.window.x_min;
        for (k, src) in sweep.sources().iter().enumerate() {
            let w = src.window;
            if y < w.y_min || y > w.y_max {
                continue;
            }
            let base = (y - w.y_min) as usize * w.width();
            let offsets = &src.offsets[base..=base + w.width()];
            if offsets[0] < offsets[w.width()] {
                self.inputs.push(RowInput {
                    input: k as u32,
                    offsets,
                    column: (w.x_min - x0) as usize,
                    layered: src.layered,
                    base,
                });
            }
        }
        self.width = sweep.plan.window.width();
        !self.inputs.is_empty()
    }

    /// The one input with samples on the row, when only one has: its index, its offsets along
    /// the row (one per column plus one), the output column of its first, and its layered
    /// flags with the flag index of that first column.
    pub fn single(&self) -> Option<(u32, &'a [usize], usize, &'a Layered, usize)> {
        (self.inputs.len() == 1).then(|| self.input_on_row(0))
    }

    /// How many inputs have samples on the row.
    pub fn on_row(&self) -> usize {
        self.inputs.len()
    }

    /// The `k`th input with samples on the row, as [`RowScan::single`] gives the one.
    #[inline]
    pub fn input_on_row(&self, k: usize) -> (u32, &'a [usize], usize, &'a Layered, usize) {
        let r = &self.inputs[k];
        (r.input, r.offsets, r.column, r.layered, r.base)
    }

    /// Sets `occupied[j]`'s bit `k` when the row's `k`th input has samples at column
    /// `columns.start + j`, found an input at a time (a comparison of neighbouring offsets,
    /// which the compiler vectorises); false for a row of more than [`MAX_OCCUPIED`] inputs.
    pub fn occupy(&self, columns: std::ops::Range<usize>, occupied: &mut Vec<u8>) -> bool {
        if self.inputs.len() > MAX_OCCUPIED {
            return false;
        }
        occupied.clear();
        occupied.resize(columns.len(), 0);
        for (k, r) in self.inputs.iter().enumerate() {
            let (offsets, column) = (r.offsets, r.column);
            let from = columns.start.max(column);
            let to = columns.end.min(column + offsets.len() - 1);
            if from >= to {
                continue;
            }
            // Slices of one length, so that the compiler vectorises the comparison.
            let n = to - from;
            let starts = &offsets[from - column..][..n];
            let ends = &offsets[from - column + 1..][..n];
            let slots = &mut occupied[from - columns.start..][..n];
            let bit = 1u8 << k;
            for ((slot, a), b) in slots.iter_mut().zip(starts).zip(ends) {
                *slot |= if a != b { bit } else { 0 };
            }
        }
        true
    }

    /// Calls `f(self, column, n)` for every column of the row where some input has samples,
    /// in order, with its inputs gathered into `active`: `n` is their sample count, or `None`
    /// when one of them is not layered there. One input alone on the row is followed by its
    /// offsets; several are looked up column by column.
    #[inline]
    pub fn each_column(&mut self, f: impl FnMut(&mut Self, usize, Option<usize>)) {
        self.each_column_in(0..self.width, f);
    }

    /// [`RowScan::each_column`] over `columns` of the row only.
    #[inline]
    pub fn each_column_in(
        &mut self,
        columns: std::ops::Range<usize>,
        mut f: impl FnMut(&mut Self, usize, Option<usize>),
    ) {
        if let [r] = &self.inputs[..] {
            let (offsets, column) = (r.offsets, r.column);
            // The input's columns inside `columns`.
            let from = columns.start.saturating_sub(column);
            let to = columns.end.saturating_sub(column).min(offsets.len() - 1);
            if from >= to {
                return;
            }
            for (i, o) in (from..).zip(offsets[from..=to].windows(2)) {
                if o[1] == o[0] {
                    continue;
                }
                let r = &self.inputs[0];
                self.active.clear();
                self.merged.clear();
                let n = if r.layered.at(r.base + i) {
                    self.active.push((r.input, o[0]..o[1]));
                    Some(o[1] - o[0])
                } else {
                    None
                };
                f(self, column + i, n);
            }
            return;
        }
        for c in columns {
            let n = self.gather(c);
            if n != Some(0) {
                f(self, c, n);
            }
        }
    }

    /// Collects the inputs with samples at column `c` of the row into `active` and returns
    /// their sample count, or `None` when one of them is not layered there.
    #[inline]
    pub fn gather(&mut self, c: usize) -> Option<usize> {
        self.active.clear();
        self.merged.clear();
        let mut n = 0;
        for r in &self.inputs {
            let Some(i) = c.checked_sub(r.column) else {
                continue;
            };
            let Some(&[from, to]) = r.offsets.get(i..i + 2) else {
                continue;
            };
            if from == to {
                continue;
            }
            if !r.layered.at(r.base + i) {
                return None;
            }
            n += to - from;
            self.active.push((r.input, from..to));
        }
        Some(n)
    }

    /// Merges the gathered inputs into `merged` when there is more than one (see
    /// [`merge_layered`]); false when the merged samples are not layered.
    #[inline]
    pub fn merge(&mut self, sweep: &Sweep) -> bool {
        self.active.len() < 2 || merge_layered(sweep.sources(), &mut self.active, &mut self.merged)
    }

    /// Calls `f(input, sample)` for the gathered samples front to back (after
    /// [`RowScan::merge`]) until it returns false.
    #[inline]
    pub fn each(&self, mut f: impl FnMut(u32, usize) -> bool) {
        if let [(input, range)] = &self.active[..] {
            for i in range.clone() {
                if !f(*input, i) {
                    return;
                }
            }
        } else {
            for &(input, i) in &self.merged {
                if !f(input, i) {
                    return;
                }
            }
        }
    }
}
