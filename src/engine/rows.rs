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

/// A row's columns (from the start of the range classed) by who has samples there, a bit
/// per column in words of 64: per input on the row, the columns where it alone has samples;
/// the columns where inputs meet; the empty ones; the ones with samples.
#[derive(Default)]
pub(crate) struct Classes {
    inputs: usize,
    words: usize,
    bits: Vec<u64>,
}

impl Classes {
    /// The columns where the row's `k`th input alone has samples.
    pub fn alone(&self, k: usize) -> &[u64] {
        self.list(k)
    }

    /// The columns where two inputs or more have samples.
    pub fn meeting(&self) -> &[u64] {
        self.list(self.inputs)
    }

    /// The columns where no input has samples.
    pub fn empty(&self) -> &[u64] {
        self.list(self.inputs + 1)
    }

    /// The columns where some input has samples.
    pub fn occupied(&self) -> &[u64] {
        self.list(self.inputs + 2)
    }

    /// The columns where the row's `k`th input has samples, alone there or not.
    pub fn has(&self, k: usize) -> &[u64] {
        self.list(self.inputs + 3 + k)
    }

    fn list(&self, l: usize) -> &[u64] {
        &self.bits[l * self.words..(l + 1) * self.words]
    }
}

/// Calls `f(j)` for every set bit `j` of `words`, in order.
#[inline]
pub(crate) fn each_bit(words: &[u64], mut f: impl FnMut(usize)) {
    for (w, &word) in words.iter().enumerate() {
        let mut word = word;
        while word != 0 {
            f(w * 64 + word.trailing_zeros() as usize);
            word &= word - 1;
        }
    }
}

/// Whether bit `j` of `words` is set.
#[inline]
pub(crate) fn bit(words: &[u64], j: usize) -> bool {
    words[j / 64] >> (j % 64) & 1 == 1
}

/// The first set bit of `words` at `j` or after.
#[inline]
pub(crate) fn next_bit(words: &[u64], j: usize) -> Option<usize> {
    let mut w = j / 64;
    let mut word = words.get(w)? & (u64::MAX << (j % 64));
    loop {
        if word != 0 {
            return Some(w * 64 + word.trailing_zeros() as usize);
        }
        w += 1;
        word = *words.get(w)?;
    }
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

    /// Classes `columns` of the row into `classes` (see [`Classes`]), 64 columns a word from
    /// the inputs' occupied flags.
    pub fn classify(&self, columns: std::ops::Range<usize>, classes: &mut Classes) {
        let inputs = self.inputs.len();
        let words = columns.len().div_ceil(64);
        classes.inputs = inputs;
        classes.words = words;
        classes.bits.clear();
        classes.bits.resize((2 * inputs + 3) * words, 0);
        for j in 0..words {
            let from = columns.start + 64 * j;
            let n = (columns.end - from).min(64);
            let (mut one, mut two) = (0u64, 0u64);
            for (k, r) in self.inputs.iter().enumerate() {
                // The input's columns among these.
                let lo = from.max(r.column);
                let hi = (from + n).min(r.column + r.offsets.len() - 1);
                let b = if lo < hi {
                    r.layered.occupied(r.base + lo - r.column, hi - lo) << (lo - from)
                } else {
                    0
                };
                two |= one & b;
                one |= b;
                classes.bits[k * words + j] = b;
                classes.bits[(inputs + 3 + k) * words + j] = b;
            }
            for k in 0..inputs {
                classes.bits[k * words + j] &= !two;
            }
            let all = if n < 64 { (1u64 << n) - 1 } else { u64::MAX };
            classes.bits[inputs * words + j] = two;
            classes.bits[(inputs + 1) * words + j] = all & !one;
            classes.bits[(inputs + 2) * words + j] = one;
        }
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
