//! The inputs along one output row, as the fast paths read them: which inputs have samples on
//! the row and, per column, the inputs' sample ranges when every one of them is layered there.

use super::{merge_layered, Active, Layered, Sweep};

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
    /// The inputs with samples at the current column (see [`RowScan::gather`]).
    pub active: Vec<Active>,
    /// Their samples in front-to-back order (see [`RowScan::merge`]).
    pub merged: Vec<(u32, usize)>,
}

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
        !self.inputs.is_empty()
    }

    /// When one input alone has samples on the row: the output column of its first pixel
    /// and its offsets along the row, so a caller can skip its empty pixels by the offsets
    /// alone and [`RowScan::take_only`] the others.
    pub fn only(&self) -> Option<(usize, &'a [usize])> {
        match &self.inputs[..] {
            [r] => Some((r.column, r.offsets)),
            _ => None,
        }
    }

    /// [`RowScan::gather`] for pixel `i` of the [`RowScan::only`] input on the row, known to
    /// hold samples.
    #[inline]
    pub fn take_only(&mut self, i: usize) -> Option<usize> {
        let r = &self.inputs[0];
        self.active.clear();
        self.merged.clear();
        if !r.layered.at(r.base + i) {
            return None;
        }
        let range = r.offsets[i]..r.offsets[i + 1];
        let n = range.len();
        self.active.push((r.input, range));
        Some(n)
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
