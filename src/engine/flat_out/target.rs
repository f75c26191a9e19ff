//! The caller's own flat buffer as the output of a flat composite ([`FlatTarget`]): any window,
//! f32 or f16 values at any strides, the caller's channels in the caller's places. Rows are
//! composited in parallel straight into the buffer, split by rows; a layout whose rows
//! interleave in memory (planar, column-major) is composited a band of rows at a time into
//! scratch and copied out. With `keep_empty`, a pixel no input has a sample in is not
//! touched, so a sparse frame writes only its non-empty pixels.

use super::{RowOut, Rows};
use crate::error::{Error, Result};
use crate::parallel;
use crate::window::Window;
use half::f16;

/// The values of a [`FlatTarget`]: floats, or halves (each f32 result rounded to nearest
/// even, as `half::f16::from_f32`).
#[derive(Debug)]
pub enum FlatData<'a> {
    /// f32 values.
    F32(&'a mut [f32]),
    /// f16 values.
    F16(&'a mut [f16]),
}

impl<'a> From<&'a mut [f32]> for FlatData<'a> {
    fn from(d: &'a mut [f32]) -> Self {
        FlatData::F32(d)
    }
}

impl<'a> From<&'a mut [f16]> for FlatData<'a> {
    fn from(d: &'a mut [f16]) -> Self {
        FlatData::F16(d)
    }
}

impl<'a> From<&'a mut Vec<f32>> for FlatData<'a> {
    fn from(d: &'a mut Vec<f32>) -> Self {
        FlatData::F32(d)
    }
}

impl<'a> From<&'a mut Vec<f16>> for FlatData<'a> {
    fn from(d: &'a mut Vec<f16>) -> Self {
        FlatData::F16(d)
    }
}

impl FlatData<'_> {
    fn len(&self) -> usize {
        match self {
            FlatData::F32(d) => d.len(),
            FlatData::F16(d) => d.len(),
        }
    }
}

/// One channel of a [`FlatTarget`]: the flat channel written there (a colour, `A`, `AR`,
/// `AG`, `AB` or `Z`) and its offset in elements from the pixel's place. A name the composite
/// lacks (an id channel among them: ids are not float channels) is written 0; a name may be
/// given twice (`Z` into both `Z` and `ZBack`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TargetChannel {
    /// The composite's channel written here.
    pub name: String,
    /// Elements from the pixel's place (may be negative).
    pub offset: isize,
}

/// A caller's flat buffer for [`crate::ops::composite_into`]: the value of channel `k` of
/// pixel (x, y) of `window` is element `origin + (x - x_min) * x_stride + (y - y_min) *
/// y_stride + channels[k].offset` of `data`. The window may be larger than the composite's
/// (the union of its inputs' windows), smaller, or elsewhere: pixels outside the composite are
/// empty, the composite's pixels outside the window are not computed.
///
/// Every place must lie inside `data` and no two may coincide: each of the three axes
/// (channels, pixels along a row, rows) must step further than the two finer ones reach
/// (interleaved, planar, padded and column-major layouts all do). The composite's channels
/// the target does not name are not written.
///
/// An *empty* pixel (no input has a sample there, or outside every input) is written 0, and
/// +inf in a `Z` channel, as in a [`crate::FlatImage`]; with `keep_empty` it is left as the
/// caller had it (cleared, or a background), so that a sparse frame touches only the pixels
/// where something is.
#[derive(Debug)]
pub struct FlatTarget<'a> {
    /// The pixels the buffer holds.
    pub window: Window,
    /// The buffer.
    pub data: FlatData<'a>,
    /// The element of `data` where pixel (x_min, y_min) is placed.
    pub origin: usize,
    /// Elements from one pixel to the next along a row (may be negative).
    pub x_stride: isize,
    /// Elements from one row to the next (may be negative).
    pub y_stride: isize,
    /// The channels written, each at its offset from the pixel's place.
    pub channels: Vec<TargetChannel>,
    /// Leave empty pixels untouched instead of writing them.
    pub keep_empty: bool,
}

impl<'a> FlatTarget<'a> {
    /// `channels.len()` values per pixel, interleaved in that order, rows packed one after the
    /// other over `window` (an RGBA image in memory, an OpenImageIO `ImageBuf`).
    pub fn interleaved(window: Window, data: impl Into<FlatData<'a>>, channels: &[&str]) -> Self {
        let n = channels.len() as isize;
        FlatTarget {
            window,
            data: data.into(),
            origin: 0,
            x_stride: n,
            y_stride: n * window.width() as isize,
            channels: named(channels, 1),
            keep_empty: false,
        }
    }

    /// One plane per channel in that order, each row-major over `window`.
    pub fn planar(window: Window, data: impl Into<FlatData<'a>>, channels: &[&str]) -> Self {
        let plane = (window.width() * window.height()) as isize;
        FlatTarget {
            window,
            data: data.into(),
            origin: 0,
            x_stride: 1,
            y_stride: window.width() as isize,
            channels: named(channels, plane),
            keep_empty: false,
        }
    }

    /// The same target with [`FlatTarget::keep_empty`] set to `keep`.
    pub fn with_keep_empty(mut self, keep: bool) -> Self {
        self.keep_empty = keep;
        self
    }
}

/// Writes pixel (`x`, `y`) of `target` (checked by [`check`]), when inside its window: each
/// target channel the value of the composite's channel of that name (`values`, one per name
/// of `channels`), 0 for a name the composite lacks, as a composite into the target writes a
/// pixel. For pixels composited again after the engine: those composited per subpixel.
pub(crate) fn put_pixel(
    target: &mut FlatTarget,
    x: i32,
    y: i32,
    channels: &[String],
    values: &[f32],
) {
    let w = target.window;
    if !w.contains(x, y) {
        return;
    }
    let at = target.origin as isize
        + (i64::from(x) - i64::from(w.x_min)) as isize * target.x_stride
        + (i64::from(y) - i64::from(w.y_min)) as isize * target.y_stride;
    for c in &target.channels {
        let v = channels
            .iter()
            .position(|n| *n == c.name)
            .map_or(0.0, |k| values[k]);
        let i = (at + c.offset) as usize;
        match &mut target.data {
            FlatData::F32(d) => d[i] = v,
            FlatData::F16(d) => d[i] = f16::from_f32(v),
        }
    }
}

/// `channels` at offsets 0, `step`, 2 `step`, ….
fn named(channels: &[&str], step: isize) -> Vec<TargetChannel> {
    channels
        .iter()
        .enumerate()
        .map(|(k, n)| TargetChannel {
            name: (*n).to_string(),
            offset: k as isize * step,
        })
        .collect()
}

/// A target's layout, checked: where its pixels lie, in elements. Places are counted from
/// the lowest, `start`, by steps that are never negative (each axis from its own lowest), so
/// that no sum on the way to a place overflows.
#[derive(Clone, Debug)]
pub(super) struct Layout {
    window: Window,
    x_stride: isize,
    y_stride: isize,
    offsets: Vec<isize>,
    /// The lowest element any place of the window reaches, and how many follow it up to the
    /// highest.
    start: usize,
    span: usize,
    keep_empty: bool,
}

impl Layout {
    /// How far along a row pixel `c` lies from the row's lowest.
    #[inline]
    fn column(&self, c: usize) -> usize {
        let step = c as isize * self.x_stride;
        (step - reach(self.x_stride, self.window.width()).min(0)) as usize
    }

    /// How far row `r` lies from the lowest row.
    #[inline]
    fn row(&self, r: usize) -> usize {
        let step = r as isize * self.y_stride;
        (step - reach(self.y_stride, self.window.height()).min(0)) as usize
    }

    /// How far channel `k` lies from the lowest.
    #[inline]
    fn channel(&self, k: usize) -> usize {
        (self.offsets[k] - min(&self.offsets)) as usize
    }

    /// How far one row's places spread: its pixels' and channels'.
    fn row_span(&self) -> usize {
        let x = reach(self.x_stride, self.window.width()).unsigned_abs();
        x + (max(&self.offsets) - min(&self.offsets)) as usize
    }
}

/// `(n - 1) * stride`: what `n` steps of `stride` reach (checked to fit by [`check`]).
#[inline]
fn reach(stride: isize, n: usize) -> isize {
    (n as isize - 1) * stride
}

fn bad(message: String) -> Error {
    Error::invalid_argument(format!("flat target: {message}"))
}

fn overflow() -> Error {
    bad("its strides and offsets overflow".into())
}

/// `a * b` and `a + b` without overflow.
fn mul(a: isize, b: isize) -> Result<isize> {
    a.checked_mul(b).ok_or_else(overflow)
}

fn add(a: isize, b: isize) -> Result<isize> {
    a.checked_add(b).ok_or_else(overflow)
}

/// Checks `t`: channels named, their places distinct, every place of the window inside the
/// buffer. `None` for a window of no pixels (nothing to write).
pub(super) fn check(t: &FlatTarget) -> Result<Option<Layout>> {
    if t.channels.is_empty() {
        return Err(bad("it names no channel".into()));
    }
    if let Some((a, b)) = first_pair(&t.channels, |a, b| a.offset == b.offset) {
        return Err(bad(format!(
            "channels {} and {} share offset {}",
            a.name, b.name, a.offset
        )));
    }
    if t.window.is_empty() {
        return Ok(None);
    }
    let w = isize::try_from(t.window.width()).map_err(|_| overflow())?;
    let h = isize::try_from(t.window.height()).map_err(|_| overflow())?;
    let offsets: Vec<isize> = t.channels.iter().map(|c| c.offset).collect();
    let (off_lo, off_hi) = (min(&offsets), max(&offsets));
    off_hi.checked_sub(off_lo).ok_or_else(overflow)?;
    let x_reach = mul(w - 1, t.x_stride)?;
    let y_reach = mul(h - 1, t.y_stride)?;
    let lo = add(add(x_reach.min(0), y_reach.min(0))?, off_lo)?;
    let hi = add(add(x_reach.max(0), y_reach.max(0))?, off_hi)?;
    hi.checked_sub(lo).ok_or_else(overflow)?;
    // Places coincide unless each axis steps further than the finer ones reach.
    let mut sorted = offsets.clone();
    sorted.sort_unstable();
    let mut axes = Vec::new();
    if sorted.len() > 1 {
        let gap = sorted.windows(2).map(|p| p[1] - p[0]).min().unwrap_or(0);
        axes.push((
            "channels",
            gap.unsigned_abs(),
            (off_hi - off_lo).unsigned_abs(),
        ));
    }
    if w > 1 {
        axes.push(("pixels", t.x_stride.unsigned_abs(), x_reach.unsigned_abs()));
    }
    if h > 1 {
        axes.push(("rows", t.y_stride.unsigned_abs(), y_reach.unsigned_abs()));
    }
    axes.sort_by_key(|a| (a.1, a.2));
    let mut reach = 0usize;
    for (what, step, extent) in axes {
        if step <= reach {
            return Err(bad(format!(
                "its {what} step {step} elements, within the {reach} the finer axes reach: \
                 two places coincide (x stride {}, y stride {})",
                t.x_stride, t.y_stride
            )));
        }
        reach = reach.checked_add(extent).ok_or_else(overflow)?;
    }
    let origin = isize::try_from(t.origin).map_err(|_| overflow())?;
    let (first, last) = (add(origin, lo)?, add(origin, hi)?);
    if first < 0 || last as usize >= t.data.len() {
        return Err(bad(format!(
            "its places reach elements {first} to {last} of a buffer of {} (window {}x{})",
            t.data.len(),
            w,
            h
        )));
    }
    Ok(Some(Layout {
        window: t.window,
        x_stride: t.x_stride,
        y_stride: t.y_stride,
        offsets,
        start: first as usize,
        span: (hi - lo) as usize + 1,
        keep_empty: t.keep_empty,
    }))
}

fn min(v: &[isize]) -> isize {
    v.iter().copied().min().unwrap_or(0)
}

fn max(v: &[isize]) -> isize {
    v.iter().copied().max().unwrap_or(0)
}

/// The first two items for which `same` holds.
fn first_pair<T>(items: &[T], same: impl Fn(&T, &T) -> bool) -> Option<(&T, &T)> {
    items
        .iter()
        .enumerate()
        .find_map(|(i, a)| items[..i].iter().find(|b| same(a, b)).map(|b| (b, a)))
}

/// A value type of a target.
pub(super) trait Elem: Copy + Send + Sync + 'static {
    const ZERO: Self;
    fn of(v: f32) -> Self;
    /// The values as f32, when they are: the composite then writes them in place.
    fn as_f32(values: &mut [Self]) -> Option<&mut [f32]>;
}

impl Elem for f32 {
    const ZERO: Self = 0.0;
    #[inline]
    fn of(v: f32) -> Self {
        v
    }
    #[inline]
    fn as_f32(values: &mut [f32]) -> Option<&mut [f32]> {
        Some(values)
    }
}

impl Elem for f16 {
    const ZERO: Self = f16::ZERO;
    #[inline]
    fn of(v: f32) -> Self {
        f16::from_f32(v)
    }
    #[inline]
    fn as_f32(_: &mut [f16]) -> Option<&mut [f32]> {
        None
    }
}

/// What goes to one target channel: where (a piece of the row, an offset in it from the
/// pixel's place), the composite's channel (`nch`, one past the last: none, 0) and the
/// empty value.
#[derive(Clone, Copy)]
struct Slot<T> {
    piece: usize,
    offset: isize,
    from: usize,
    empty: T,
}

/// Where a row's pixels go, the same for every row of a write.
struct Rowing<'l, T> {
    window: Window,
    /// The composite's window.
    composite: Window,
    slots: &'l [Slot<T>],
    /// Where target column 0 lies in its row's pieces, and the step between columns.
    base: isize,
    x_stride: isize,
    keep_empty: bool,
    /// The composite writes each pixel in place, its channels from this offset on (f32
    /// targets holding the composite's channels in its order, side by side).
    direct: Option<isize>,
    /// An empty pixel, when the slots fill a pixel's span (see [`TargetRow`]).
    pattern: Option<Vec<T>>,
    /// See [`TargetRow`].
    leading: Option<(isize, usize)>,
}

impl<'l, T: Elem> Rowing<'l, T> {
    fn new(
        layout: &Layout,
        composite: Window,
        slots: &'l [Slot<T>],
        base: isize,
        x_stride: isize,
        direct: Option<isize>,
    ) -> Self {
        Rowing {
            window: layout.window,
            composite,
            slots,
            base,
            x_stride,
            keep_empty: layout.keep_empty,
            direct,
            pattern: pattern(slots, x_stride),
            leading: leading(slots),
        }
    }

    /// Composites row `r` of the target into `pieces` (its slices of the buffer).
    fn row<'a>(
        &self,
        rows: &Rows<'_, 'a>,
        r: usize,
        pieces: &mut [&mut [T]],
        (state, values): &mut (super::RowScratch<'a>, Vec<f32>),
    ) {
        let (tw, cw) = (self.window, self.composite);
        let width = tw.width() as isize;
        let shift = (i64::from(cw.x_min) - i64::from(tw.x_min)) as isize;
        let mut out = TargetRow {
            pieces,
            base: self.base,
            x_stride: self.x_stride,
            shift,
            slots: self.slots,
            pattern: self.pattern.as_deref(),
            values,
            keep_empty: self.keep_empty,
            direct: self.direct,
            leading: self.leading,
        };
        // The composite's columns inside the target, in target columns.
        let c0 = i64::from(tw.x_min.max(cw.x_min)) - i64::from(tw.x_min);
        let c1 = i64::from(tw.x_max.min(cw.x_max)) - i64::from(tw.x_min) + 1;
        let y = tw.y_min + r as i32;
        if y < cw.y_min || y > cw.y_max || c0 >= c1 {
            out.empty_columns(0, width);
            return;
        }
        let (c0, c1) = (c0 as isize, c1 as isize);
        out.empty_columns(0, c0);
        out.empty_columns(c1, width);
        rows.row(
            y,
            (c0 - shift) as usize..(c1 - shift) as usize,
            state,
            &mut out,
        );
    }
}

/// Composites `rows` into `data` placed as `layout` says, the target's channels named
/// `names` and the composite's channels `channels`.
pub(super) fn write<T: Elem>(
    rows: &Rows,
    channels: &[String],
    names: &[&str],
    layout: &Layout,
    data: &mut [T],
    threads: usize,
) -> Result<()> {
    let nch = channels.len();
    let slot = |k: usize, piece: usize, offset: isize| {
        let from = channels.iter().position(|c| c == names[k]);
        Slot {
            piece,
            offset,
            from: from.unwrap_or(nch),
            empty: match from {
                Some(i) if i == nch - 1 => T::of(f32::INFINITY),
                _ => T::ZERO,
            },
        }
    };
    let offsets = &layout.offsets;
    let in_order = names.len() == nch
        && names.iter().zip(channels).all(|(n, c)| n == c)
        && offsets.windows(2).all(|o| o[1] == o[0] + 1);
    let direct = (in_order && T::as_f32(&mut []).is_some()).then_some(offsets[0]);
    let x_lo = reach(layout.x_stride, layout.window.width()).min(0);
    let rowing = |slots, base, x_stride, direct| {
        Rowing::new(layout, rows.window(), slots, base, x_stride, direct)
    };
    if separable(layout) {
        let slots: Vec<Slot<T>> = (0..names.len())
            .map(|k| slot(k, 0, layout.channel(k) as isize))
            .collect();
        let direct = direct.map(|_| layout.channel(0) as isize);
        let rowing = rowing(&slots, -x_lo, layout.x_stride, direct);
        write_rows(rows, layout, &rowing, data, threads);
        return Ok(());
    }
    let slots: Vec<Slot<T>> = (0..names.len()).map(|k| slot(k, k, 0)).collect();
    if let Some(pieces) = planes(layout, data) {
        let rowing = rowing(&slots, -x_lo, layout.x_stride, None);
        let nch = rows.channels();
        parallel::for_each(
            threads,
            pieces.into_iter().enumerate().collect(),
            || (rows.scratch(false), vec![0.0f32; nch + 1]),
            |state, (r, mut pieces)| rowing.row(rows, r, &mut pieces, state),
        );
        return Ok(());
    }
    let packed: Vec<Slot<T>> = (0..names.len()).map(|k| slot(k, 0, k as isize)).collect();
    let n = names.len() as isize;
    write_bands(rows, layout, &rowing(&packed, 0, n, None), data, threads)
}

/// An empty pixel as a whole when `slots` (in one piece) fill every value of a pixel's span,
/// `x_stride` values: each slot's empty value at its offset.
fn pattern<T: Elem>(slots: &[Slot<T>], x_stride: isize) -> Option<Vec<T>> {
    let n = slots.len();
    let mut pattern = vec![None; n];
    for s in slots {
        let at = usize::try_from(s.offset)
            .ok()
            .filter(|&o| o < n && s.piece == 0)?;
        pattern[at] = Some(s.empty);
    }
    (x_stride.unsigned_abs() == n).then_some(())?;
    pattern.into_iter().collect()
}

/// True when every row's places lie apart from every other row's, in a band of
/// `|y_stride|` elements: the buffer then splits into one slice per row.
fn separable(l: &Layout) -> bool {
    l.window.height() == 1 || l.row_span() < l.y_stride.unsigned_abs()
}

/// A separable layout's rows composited in parallel, each into its own slice of `data`.
fn write_rows<T: Elem>(rows: &Rows, l: &Layout, g: &Rowing<T>, data: &mut [T], threads: usize) {
    let h = l.window.height();
    let row_len = if h == 1 {
        l.span
    } else {
        l.y_stride.unsigned_abs()
    };
    let backwards = l.y_stride < 0;
    let nch = rows.channels();
    parallel::for_each_row(
        threads,
        &mut data[l.start..l.start + l.span],
        row_len,
        || (rows.scratch(false), vec![0.0f32; nch + 1]),
        |state, k, chunk| {
            let r = if backwards { h - 1 - k } else { k };
            g.row(rows, r, &mut [chunk], state);
        },
    );
}

/// The buffer cut into one slice per row and channel (planar layouts: one plane per channel),
/// when those slices lie apart; per row, its channels' slices in the target's order.
fn planes<'d, T>(l: &Layout, data: &'d mut [T]) -> Option<Vec<Vec<&'d mut [T]>>> {
    let (h, n) = (l.window.height(), l.offsets.len());
    let span = reach(l.x_stride, l.window.width()).unsigned_abs() + 1;
    let mut starts: Vec<(usize, usize, usize)> = Vec::with_capacity(h * n);
    for r in 0..h {
        for k in 0..n {
            starts.push((l.start + l.row(r) + l.channel(k), r, k));
        }
    }
    starts.sort_unstable();
    if starts.windows(2).any(|p| p[0].0 + span > p[1].0) {
        return None;
    }
    let mut pieces: Vec<Vec<Option<&'d mut [T]>>> =
        (0..h).map(|_| (0..n).map(|_| None).collect()).collect();
    let (mut rest, mut at) = (data, 0);
    for (start, r, k) in starts {
        let (_, tail) = std::mem::take(&mut rest).split_at_mut(start - at);
        let (piece, tail) = tail.split_at_mut(span);
        pieces[r][k] = Some(piece);
        (rest, at) = (tail, start + span);
    }
    Some(
        pieces
            .into_iter()
            .map(|row| row.into_iter().flatten().collect())
            .collect(),
    )
}

/// Pixels per band of [`write_bands`] (few in the tests, so that they take several bands).
const BAND_PIXELS: usize = if cfg!(test) { 50 } else { 1 << 16 };

/// A layout whose rows interleave in memory (column-major) composited a band of rows at a time
/// into a scratch of interleaved pixels (in parallel, `packed` saying where), then copied into
/// place; with `keep_empty` the band is first copied out of place, so that what the
/// caller had stays.
fn write_bands<T: Elem>(
    rows: &Rows,
    l: &Layout,
    packed: &Rowing<T>,
    data: &mut [T],
    threads: usize,
) -> Result<()> {
    let (w, h, n) = (l.window.width(), l.window.height(), l.offsets.len());
    let band = (BAND_PIXELS / w).clamp(1, h);
    let mut scratch = crate::alloc::filled(band * w * n, T::ZERO)?;
    // Each place of the band's rows in `data`, with its place in the scratch.
    let places = |r0: usize, bh: usize| {
        (0..bh).flat_map(move |r| {
            (0..w).flat_map(move |c| {
                let at = l.start + l.row(r0 + r) + l.column(c);
                (0..n).map(move |k| at + l.channel(k))
            })
        })
    };
    for r0 in (0..h).step_by(band) {
        let bh = band.min(h - r0);
        let buf = &mut scratch[..bh * w * n];
        if l.keep_empty {
            for (v, i) in buf.iter_mut().zip(places(r0, bh)) {
                *v = data[i];
            }
        }
        let y_min = l.window.y_min + r0 as i32;
        let window = Window::new(l.window.x_min, y_min, l.window.x_max, y_min + bh as i32 - 1);
        let band_layout = Layout {
            window,
            x_stride: n as isize,
            y_stride: (w * n) as isize,
            offsets: (0..n as isize).collect(),
            start: 0,
            span: bh * w * n,
            keep_empty: l.keep_empty,
        };
        let band_rowing = Rowing {
            window,
            pattern: packed.pattern.clone(),
            ..*packed
        };
        write_rows(rows, &band_layout, &band_rowing, buf, threads);
        for (v, i) in buf.iter().zip(places(r0, bh)) {
            data[i] = *v;
        }
    }
    Ok(())
}

/// One row of a target as the flat stage's output: `pieces` are the row's slices of the
/// buffer, where the pixel of target column `c` lies at `base + c * x_stride` (plus each
/// slot's offset in its piece); the stage's column `px` is target column `px + shift`.
struct TargetRow<'r, 'p, T> {
    pieces: &'r mut [&'p mut [T]],
    base: isize,
    x_stride: isize,
    shift: isize,
    slots: &'r [Slot<T>],
    /// An empty pixel as a whole, when the slots fill every value of a pixel's span, side by
    /// side, in one piece.
    pattern: Option<&'r [T]>,
    /// The composited pixel, in the composite's channels, and a 0 after them.
    values: &'r mut [f32],
    keep_empty: bool,
    direct: Option<isize>,
    /// The slots take the composite's first `n` values, in order, to places side by side in
    /// one piece from `offset` on: `(offset, n)` (an RGBA target of an RGBAZ composite).
    leading: Option<(isize, usize)>,
}

impl<T: Elem> TargetRow<'_, '_, T> {
    #[inline]
    fn place(&self, column: isize) -> isize {
        self.base + column * self.x_stride
    }

    /// Target columns `from..to` are empty.
    fn empty_columns(&mut self, from: isize, to: isize) {
        if self.keep_empty || from >= to {
            return;
        }
        if let (Some(pattern), [piece]) = (self.pattern, &mut *self.pieces) {
            // The run's pixels lie side by side: copied a pixel at a time.
            let (a, b) = (
                self.base + from * self.x_stride,
                self.base + (to - 1) * self.x_stride,
            );
            let start = a.min(b) as usize;
            let run = &mut piece[start..start + (to - from) as usize * pattern.len()];
            fill(run, pattern);
            return;
        }
        for c in from..to {
            let p = self.place(c);
            for s in self.slots {
                self.pieces[s.piece][(p + s.offset) as usize] = s.empty;
            }
        }
    }
}

/// Fills `run` with copies of `pattern`: a pixel at a time for a run of up to 64 (as stores of
/// a size known when compiling, for pixels of 1 to 8 values), or element by element for a few
/// pixels of another size; a longer run by doubling the part already filled (a handful of
/// block copies).
#[inline]
fn fill<T: Copy>(run: &mut [T], pattern: &[T]) {
    let n = pattern.len();
    if run.len() <= 64 * n {
        macro_rules! by_pixel {
            ($($k:literal)*) => {
                match n {
                    $($k => {
                        if let Ok(pixel) = <&[T; $k]>::try_from(pattern) {
                            return fill_pixels(run, pixel);
                        }
                    })*
                    _ => {}
                }
            };
        }
        by_pixel!(1 2 3 4 5 6 7 8);
    }
    if run.len() <= 4 * n {
        for (v, p) in run.iter_mut().zip(pattern.iter().cycle()) {
            *v = *p;
        }
        return;
    }
    run[..n].copy_from_slice(pattern);
    let mut filled = n;
    while filled < run.len() {
        let k = filled.min(run.len() - filled);
        run.copy_within(..k, filled);
        filled += k;
    }
}

/// [`fill`] of pixels of `N` values (`run` whole pixels).
#[inline(always)]
fn fill_pixels<T: Copy, const N: usize>(run: &mut [T], pixel: &[T; N]) {
    for to in run.chunks_exact_mut(N) {
        to.copy_from_slice(pixel);
    }
}

/// `(offset, n)` when `slots` take values `0..n` to places `offset..offset + n` of piece 0.
fn leading<T>(slots: &[Slot<T>]) -> Option<(isize, usize)> {
    let first = slots.first()?.offset;
    let side_by_side = slots
        .iter()
        .enumerate()
        .all(|(k, s)| s.piece == 0 && s.from == k && s.offset == first + k as isize);
    side_by_side.then_some((first, slots.len()))
}

/// Writes `values` (a composited pixel) to the slots of the pixel at `p` of `piece`.
#[inline(always)]
fn put<T: Elem>(piece: &mut [T], p: isize, slots: &[Slot<T>], values: &[f32]) {
    for s in slots {
        piece[(p + s.offset) as usize] = T::of(values[s.from]);
    }
}

impl<T: Elem> RowOut for TargetRow<'_, '_, T> {
    #[inline]
    fn empty(&mut self, from: usize, to: usize) {
        self.empty_columns(from as isize + self.shift, to as isize + self.shift);
    }

    #[inline]
    fn pixel(&mut self, px: usize) -> (&mut [f32], &mut [u32]) {
        let nch = self.values.len() - 1;
        if let Some(first) = self.direct {
            let at = (self.place(px as isize + self.shift) + first) as usize;
            if let Some(pixel) = T::as_f32(&mut self.pieces[0][at..at + nch]) {
                return (pixel, &mut []);
            }
        }
        (&mut self.values[..nch], &mut [])
    }

    #[inline(always)]
    fn done(&mut self, px: usize) {
        if self.direct.is_some() {
            return;
        }
        let p = self.place(px as isize + self.shift);
        if let (Some((offset, n)), [piece]) = (self.leading, &mut *self.pieces) {
            let at = (p + offset) as usize;
            let (to, from) = (&mut piece[at..at + n], &self.values[..n]);
            // Four values (RGBA) as one array, the usual case; any other count one by one.
            if let (Ok(to), Ok(from)) = (
                <&mut [T; 4]>::try_from(&mut *to),
                <&[f32; 4]>::try_from(from),
            ) {
                *to = from.map(T::of);
                return;
            }
            for (to, v) in to.iter_mut().zip(from) {
                *to = T::of(*v);
            }
            return;
        }
        if let [piece] = &mut *self.pieces {
            return put(piece, p, self.slots, self.values);
        }
        for s in self.slots {
            self.pieces[s.piece][(p + s.offset) as usize] = T::of(self.values[s.from]);
        }
    }

    fn keeps_empty(&self) -> bool {
        self.keep_empty
    }
}

#[cfg(test)]
mod tests {
    use super::super::{composite, composite_into};
    use super::{FlatData, FlatTarget, TargetChannel};
    use crate::engine::plan::Part;
    use crate::engine::Route;
    use crate::error::ErrorKind;
    use crate::flat::FlatImage;
    use crate::image::DeepImage;
    use crate::options::{Coincidence, DepthMode, Model, Options};
    use crate::test_images::{varied, Channels};
    use crate::window::Window;
    use half::f16;

    #[test]
    fn fill_repeats_the_pattern_over_any_run() {
        // Pixel sizes on either side of the ones filled by fixed-size stores (1-8), runs on
        // either side of 4 and 64 pixels, where `fill` changes how it copies.
        for n in 1..=10usize {
            let pattern: Vec<u32> = (0..n as u32).map(|v| v * 7 + 1).collect();
            for pixels in [0, 1, 3, 4, 5, 63, 64, 65, 200] {
                let mut run = vec![0u32; pixels * n];
                super::fill(&mut run, &pattern);
                let want: Vec<u32> = pattern.iter().copied().cycle().take(pixels * n).collect();
                assert_eq!(run, want, "{n} values a pixel, {pixels} pixels");
            }
        }
    }

    /// Where a test puts the target's pixels.
    #[derive(Clone, Copy, Debug)]
    enum Kind {
        /// Pixels interleaved, rows packed.
        Interleaved,
        /// One plane per channel (rows of different channels interleave: taken in bands).
        Planar,
        /// Interleaved with a spare element per pixel and per row, rows bottom-up and columns
        /// right to left (negative strides).
        Flipped,
        /// One plane per channel, column-major.
        ColumnMajor,
        /// Interleaved and packed, columns right to left.
        Mirrored,
    }

    /// A target layout: buffer length, origin, strides and channel offsets.
    fn layout(kind: Kind, w: Window, n: usize) -> (usize, usize, isize, isize, Vec<isize>) {
        let (wd, ht) = (w.width() as isize, w.height() as isize);
        let n = n as isize;
        let plane = |k| (0..n).map(|c| c * k).collect();
        let (len, origin, xs, ys, offsets) = match kind {
            Kind::Interleaved => (n * wd * ht, 0, n, n * wd, plane(1)),
            Kind::Planar => (n * wd * ht, 0, 1, wd, plane(wd * ht)),
            Kind::Flipped => {
                let ys = (n + 1) * wd + 3;
                let origin = (wd - 1) * (n + 1) + (ht - 1) * ys;
                (ys * ht, origin, -(n + 1), -ys, plane(1))
            }
            Kind::ColumnMajor => (n * wd * ht, 0, ht, 1, plane(wd * ht)),
            Kind::Mirrored => (n * wd * ht, n * (wd - 1), -n, n * wd, plane(1)),
        };
        (len as usize, origin as usize, xs, ys, offsets)
    }

    /// True when some input has a sample at (`x`, `y`).
    fn has_samples(inputs: &[(&DeepImage, Part)], x: i32, y: i32) -> bool {
        inputs.iter().any(|(img, _)| {
            img.window()
                .index(x, y)
                .is_some_and(|p| img.offsets()[p + 1] > img.offsets()[p])
        })
    }

    /// What `reference` says channel `name` of (`x`, `y`) is in a target: its value inside,
    /// the empty value outside, 0 for a channel it lacks.
    fn wanted(reference: &FlatImage, x: i32, y: i32, name: &str) -> f32 {
        match reference.channel_index(name) {
            None => 0.0,
            Some(c) => {
                reference
                    .get(x, y, c)
                    .unwrap_or(if name == "Z" { f32::INFINITY } else { 0.0 })
            }
        }
    }

    /// Composites `inputs` into a target of `kind` over `window` with channels `names`, as
    /// f32 and as f16, each with and without `keep_empty` (over a sentinel), and holds every
    /// element to [`composite`]'s result.
    #[allow(clippy::too_many_arguments)]
    fn assert_into(
        inputs: &[(&DeepImage, Part)],
        options: &Options,
        route: Route,
        window: Window,
        kind: Kind,
        names: &[&str],
        what: &str,
    ) {
        let reference = composite(inputs, options, Route::Auto).unwrap();
        let (len, origin, xs, ys, offsets) = layout(kind, window, names.len());
        let channels: Vec<TargetChannel> = names
            .iter()
            .zip(&offsets)
            .map(|(n, &offset)| TargetChannel {
                name: n.to_string(),
                offset,
            })
            .collect();
        let sentinel = -7.5f32;
        for half in [false, true] {
            for keep_empty in [false, true] {
                let mut f32s = vec![sentinel; len];
                let mut f16s = vec![f16::from_f32(sentinel); len];
                let data = if half {
                    FlatData::F16(&mut f16s)
                } else {
                    FlatData::F32(&mut f32s)
                };
                let mut target = FlatTarget {
                    window,
                    data,
                    origin,
                    x_stride: xs,
                    y_stride: ys,
                    channels: channels.clone(),
                    keep_empty,
                };
                composite_into(inputs, options, route, &mut target).unwrap();
                let mut touched = vec![false; len];
                for y in window.y_min..=window.y_max {
                    for x in window.x_min..=window.x_max {
                        let at = origin as isize
                            + (x - window.x_min) as isize * xs
                            + (y - window.y_min) as isize * ys;
                        for (name, off) in names.iter().zip(&offsets) {
                            let i = (at + off) as usize;
                            touched[i] = true;
                            let want = if keep_empty && !has_samples(inputs, x, y) {
                                sentinel
                            } else {
                                wanted(&reference, x, y, name)
                            };
                            let (got, want) = if half {
                                (
                                    f16s[i].to_bits() as u32,
                                    f16::from_f32(want).to_bits() as u32,
                                )
                            } else {
                                (f32s[i].to_bits(), want.to_bits())
                            };
                            assert_eq!(
                                got, want,
                                "{what}, {options:?}, {route:?}, {kind:?}, half {half}, keep \
                                 {keep_empty}: ({x}, {y}) channel {name}"
                            );
                        }
                    }
                }
                // Nothing outside the target's places is written.
                for (i, t) in touched.iter().enumerate() {
                    if !t {
                        assert!(f32s[i] == sentinel && f16s[i] == f16::from_f32(sentinel));
                    }
                }
            }
        }
    }

    /// A window grown by `by` on every side.
    fn grown(w: Window, by: i32) -> Window {
        Window::new(w.x_min - by, w.y_min - by, w.x_max + by, w.y_max + by)
    }

    fn options() -> Vec<Options> {
        let mut all = Vec::new();
        for model in [Model::Exponential, Model::Linear] {
            for coincidence in [Coincidence::Symmetric, Coincidence::Ordered] {
                for depth in [DepthMode::Front, DepthMode::Opaque, DepthMode::Weighted] {
                    all.push(Options {
                        model,
                        coincidence,
                        depth,
                        threads: 2,
                        ..Options::default()
                    });
                }
            }
        }
        all
    }

    #[test]
    fn into_is_the_flat_composite_under_every_option() {
        let a = varied(21, Window::new(0, 0, 19, 15), Channels::RGBA, false);
        let b = varied(22, Window::new(-3, 2, 14, 20), Channels::VOLUMES, true);
        let c = varied(23, Window::new(4, -2, 25, 9), Channels::COLOURED, true);
        let (e, h) = (Part::Element, Part::Holdout);
        let cases: [(&[(&DeepImage, Part)], &str); 5] = [
            (&[(&a, e)], "flatten"),
            (&[(&b, e)], "flatten of volumes with ids"),
            (&[(&a, e), (&b, e), (&c, e)], "merge"),
            (&[(&b, e), (&a, h), (&c, h)], "cutout"),
            (&[(&c, e), (&a, h)], "cutout with coloured alpha"),
        ];
        for (inputs, what) in cases {
            let window = grown(
                composite(inputs, &Options::default(), Route::Auto)
                    .unwrap()
                    .window(),
                2,
            );
            let names = super::super::channels(inputs).unwrap();
            let names: Vec<&str> = names.iter().map(String::as_str).collect();
            // The same channels with the colours in reverse: the composite follows the
            // target's order (`Plan::colours_first`) and still writes in place.
            // (The composite's colours come before its alpha `A`.)
            let colours = names.iter().position(|n| *n == "A").unwrap();
            let mut reversed: Vec<&str> = names[..colours].iter().rev().copied().collect();
            reversed.extend(&names[colours..]);
            assert_ne!(reversed, names, "{what}: no colours to reorder");
            // The composite's first channels, in its order, and not all of them (no depth;
            // three): stored side by side from the composited pixel, four values (RGBA) as
            // one array, other counts one by one.
            assert_eq!(names.last(), Some(&"Z"), "{what}: depth last");
            let leading = &names[..names.len() - 1];
            let three = &names[..3];
            for options in options() {
                for route in [Route::Auto, Route::EngineOnly] {
                    let kind = Kind::Interleaved;
                    assert_into(inputs, &options, route, window, kind, &names, what);
                    assert_into(inputs, &options, route, window, kind, &reversed, what);
                    assert_into(inputs, &options, route, window, kind, leading, what);
                    assert_into(inputs, &options, route, window, kind, three, what);
                }
            }
        }
    }

    #[test]
    fn into_any_window_and_layout() {
        let a = varied(31, Window::new(0, 0, 19, 15), Channels::RGBA, false);
        let b = varied(32, Window::new(-3, 2, 14, 20), Channels::VOLUMES, true);
        let inputs = [(&a, Part::Element), (&b, Part::Element)];
        let union = Window::new(-3, 0, 19, 20);
        let windows = [
            ("the composite's", union),
            ("larger", grown(union, 5)),
            ("smaller", grown(union, -4)),
            ("offset", Window::new(10, -6, 34, 8)),
            ("outside", Window::new(100, 100, 104, 102)),
            ("one row", Window::new(-5, 7, 30, 7)),
            ("one column", Window::new(3, -2, 3, 25)),
        ];
        // The composite's channels reordered, one it lacks, an id channel, `Z` twice.
        let names = ["Z", "B", "Q", "A", "R", "id", "G", "Z", "N"];
        for (what, window) in windows {
            for kind in [
                Kind::Interleaved,
                Kind::Planar,
                Kind::Flipped,
                Kind::ColumnMajor,
                Kind::Mirrored,
            ] {
                for route in [Route::Auto, Route::EngineOnly] {
                    let options = Options::default();
                    assert_into(&inputs, &options, route, window, kind, &names, what);
                }
            }
        }
    }

    #[test]
    fn into_does_not_depend_on_threads() {
        let b = varied(41, Window::new(0, 0, 40, 30), Channels::VOLUMES, true);
        let run = |threads| {
            let mut data = vec![0.0f32; 41 * 31 * 5];
            let mut t = FlatTarget::interleaved(
                Window::new(0, 0, 40, 30),
                &mut data,
                &["R", "G", "B", "A", "Z"],
            );
            let options = Options {
                threads,
                ..Options::default()
            };
            composite_into(&[(&b, Part::Element)], &options, Route::Auto, &mut t).unwrap();
            data
        };
        let one = run(1);
        assert!(one.iter().any(|v| *v != 0.0));
        for threads in [2, 3, 8] {
            assert_eq!(
                run(threads).iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                one.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
            );
        }
    }

    #[test]
    fn bad_targets_are_refused() {
        let img = varied(51, Window::new(0, 0, 3, 2), Channels::RGBA, false);
        let w = Window::new(0, 0, 3, 2);
        let inputs = [(&img, Part::Element)];
        let try_into = |len: usize, origin: usize, xs: isize, ys: isize, offsets: &[isize]| {
            let mut data = vec![0.0f32; len];
            let mut t = FlatTarget {
                window: w,
                data: FlatData::F32(&mut data),
                origin,
                x_stride: xs,
                y_stride: ys,
                channels: offsets
                    .iter()
                    .enumerate()
                    .map(|(k, &offset)| TargetChannel {
                        name: ["R", "A", "Z"][k].into(),
                        offset,
                    })
                    .collect(),
                keep_empty: false,
            };
            composite_into(&inputs, &Options::default(), Route::Auto, &mut t)
        };
        // Fits exactly: 4 x 3 pixels of 3 channels.
        assert!(try_into(36, 0, 3, 12, &[0, 1, 2]).is_ok());
        let refused = [
            ("one element short", try_into(35, 0, 3, 12, &[0, 1, 2])),
            (
                "starts before the buffer",
                try_into(36, 0, -3, 12, &[0, 1, 2]),
            ),
            (
                "two channels in one place",
                try_into(36, 0, 3, 12, &[0, 1, 1]),
            ),
            ("pixels overlap", try_into(36, 0, 2, 12, &[0, 1, 2])),
            ("rows overlap", try_into(36, 0, 3, 11, &[0, 1, 2])),
            ("zero x stride", try_into(36, 0, 0, 12, &[0, 1, 2])),
            ("zero y stride", try_into(36, 0, 3, 0, &[0, 1, 2])),
            ("no channel", try_into(36, 0, 3, 12, &[])),
            ("overflow", try_into(36, 0, isize::MAX / 2, 12, &[0, 1, 2])),
            (
                "overflow of offsets",
                try_into(36, 0, 3, 12, &[0, 1, isize::MAX]),
            ),
        ];
        for (what, r) in refused {
            let e = r.expect_err(what);
            assert_eq!(e.kind(), ErrorKind::InvalidArgument, "{what}: {e}");
            assert!(e.message().starts_with("flat target: "), "{what}: {e}");
        }
        // A window of no pixels writes nothing, into nothing.
        let mut none: [f32; 0] = [];
        let mut t = FlatTarget::interleaved(Window::EMPTY, &mut none[..], &["A"]);
        assert!(composite_into(&inputs, &Options::default(), Route::Auto, &mut t).is_ok());
        // Holdouts alone are refused as by composite_flat.
        let mut data = vec![0.0f32; 12];
        let mut t = FlatTarget::interleaved(w, &mut data, &["A"]);
        let holdout = [(&img, Part::Holdout)];
        assert!(composite_into(&holdout, &Options::default(), Route::Auto, &mut t).is_err());
    }

    #[test]
    fn layouts_take_their_paths() {
        let w = Window::new(0, 0, 9, 6);
        let mut data = vec![0.0f32; 1000];
        let mut paths = |kind| {
            let (_, origin, xs, ys, offsets) = layout(kind, w, 3);
            let t = FlatTarget {
                window: w,
                data: FlatData::F32(&mut data),
                origin,
                x_stride: xs,
                y_stride: ys,
                channels: offsets
                    .iter()
                    .map(|&offset| TargetChannel {
                        name: "A".into(),
                        offset,
                    })
                    .collect(),
                keep_empty: false,
            };
            let l = super::check(&t).unwrap().unwrap();
            let mut scratch = vec![0.0f32; 1000];
            (
                super::separable(&l),
                super::planes(&l, &mut scratch).is_some(),
            )
        };
        assert_eq!(paths(Kind::Interleaved), (true, false));
        assert_eq!(paths(Kind::Flipped), (true, false));
        assert_eq!(paths(Kind::Planar), (false, true));
        assert_eq!(paths(Kind::ColumnMajor), (false, false));
        assert_eq!(paths(Kind::Mirrored), (true, false));
    }
}
