//! The exponential walk without the engine's general machinery, for pixels of overlapping
//! volumes. The engine's walk branches at every breakpoint on what comes next, an open or a
//! close, which the data decides at random; this one takes the pixel in passes over
//! structure-of-arrays, each a tight loop:
//! - gather the samples and their media terms (one logarithm per volume and lane), each
//!   volume's row laid out so that every running sum takes a term from every opening and
//!   closing (0, which leaves a compensated sum's bits as they are, where the engine adds
//!   nothing);
//! - order the starts and the ends as the engine does and merge them, without branching,
//!   into one sequence of operations;
//! - run the compensated sums over the sequence, recording each span's sums where it starts;
//! - take the spans' exponentials, independent of one another, then hand the events over in
//!   order.
//!
//! The formulas are the engine's (`media`, `math`) applied to the same values in the same
//! order, so the results are its results bit for bit (tested below). Pixels without volumes,
//! with coincident points, with a depth of -0 (whose sign the engine's breakpoints keep), or
//! that are already layers (which the engine takes whole) are the engine's.

use super::gather::{sort_packed, total_key};
use super::{Group, Sweep};
use crate::channel::LANES;
use crate::engine::media::{
    colour_state, lane_state, layer_terms, span_depths, span_from_exps, LaneState, MediaSpan,
};
use crate::math::coincident;
use crate::math::split;
use crate::math::sum::Sum;
use std::ops::Range;

/// An operation of the walk: `depth key << 32 | kind << 30 | row`, where the row is the
/// sample's in gather order. Sorting by the whole value never happens: the starts and the
/// ends are each in the engine's order and merged by depth, ends first.
const KIND_SHIFT: u32 = 30;
const ROW_MASK: u32 = (1 << KIND_SHIFT) - 1;
const CLOSE: u32 = 0;
const OPEN: u32 = 1;
const POINT: u32 = 2;

/// The parts of a sample's terms row, by offset: per lane its density (0 when opaque), per
/// colour its emission (0 for a holdout or an opaque lane), then with holdouts the elements'
/// density per lane, then per lane 1 when opaque and 1 when an opaque element, then per colour
/// its colour when its lane is opaque. The first `plain` parts are all the sums need unless
/// an opaque volume is in the pixel, then `full`. A point's row holds its alphas, then its
/// colours as the engine's point evaluation sums them.
#[derive(Clone, Copy)]
struct Layout {
    colours: usize,
    holdouts: bool,
    element_density: usize,
    opaque: usize,
    opaque_elements: usize,
    opaque_colour: usize,
    plain: usize,
    full: usize,
}

impl Layout {
    fn of(lanes: usize, colours: usize, holdouts: bool) -> Layout {
        let element_density = lanes + colours;
        let plain = element_density + if holdouts { lanes } else { 0 };
        Layout {
            colours,
            holdouts,
            element_density,
            opaque: plain,
            opaque_elements: plain + lanes,
            opaque_colour: plain + 2 * lanes,
            plain,
            full: plain + 2 * lanes + colours,
        }
    }
}

/// Per-thread memory of the walk, reused from pixel to pixel (buffers only grow).
#[derive(Default)]
pub(crate) struct Scratch {
    /// The pixel's depths and back depths, gathered (input, then stored order), then front to
    /// back; the gathered ones when they had to be sorted.
    key_z: Vec<f32>,
    key_zb: Vec<f32>,
    z: Vec<f32>,
    zb: Vec<f32>,
    /// The row of each sample front to back (its gather index), and sorting room.
    order: Vec<u32>,
    packed: Vec<u64>,
    /// By row: whether an element, and the terms rows (see [`Layout`]), then a row of zeros;
    /// where the rows come from (input and samples).
    element: Vec<bool>,
    terms: Vec<f64>,
    ranges: Vec<(u32, Range<usize>)>,
    /// The volumes by back depth, then position front to back: `back key << 32 | position`.
    ends: Vec<u64>,
    /// The starts and the ends as operations, each followed by a sentinel, and merged.
    starts: Vec<u64>,
    closes: Vec<u64>,
    ops: Vec<u64>,
    /// The sums of a walk whose parts are counted when it runs.
    sums: Vec<Sum>,
    /// The events, by index: bounds, whether an element is in them, the row of a point (or
    /// `u32::MAX` for a span); a span's sums where it starts (stride: the parts summed), whose
    /// colour parts become its colours.
    from: Vec<f32>,
    to: Vec<f32>,
    elements: Vec<bool>,
    point: Vec<u32>,
    values: Vec<f64>,
    /// Per event and lane: optical depth and its exponential; then per event what it does
    /// (alpha, transmittance and visible alpha per lane) and its id weight.
    depth: Vec<[f64; LANES]>,
    exp: Vec<[f64; LANES]>,
    media: Vec<MediaSpan>,
    id_weight: Vec<f64>,
}

/// Grows `v` to at least `n` entries.
#[inline]
fn room<T: Copy + Default>(v: &mut Vec<T>, n: usize) {
    if v.len() < n {
        v.resize(n, T::default());
    }
}

/// The depth whose [`total_key`] is `key`.
#[inline]
fn depth_of(key: u32) -> f32 {
    f32::from_bits(if key >> 31 == 1 {
        key & !(1 << 31)
    } else {
        !key
    })
}

impl Sweep<'_> {
    /// True when pixels go to [`Sweep::media_walk`] first: a route that takes it, exponential
    /// spans from running sums in batches, no id channels, spans never cut, and volumes in
    /// some input.
    pub(super) fn media_walks(&self) -> bool {
        self.route.lean_walk()
            && self.media()
            && self.route.batches()
            && self.plan.has_volumes
            && self.plan.id_names.is_empty()
            && !self.subdivides()
    }

    /// Walks pixel (`x`, `y`) with `L` alpha lanes (the plan's), calling `visit(group,
    /// transmittance in front)` for every event in order, as [`Sweep::pixel`] does; false,
    /// before any call, when the pixel is the engine's.
    pub(super) fn media_walk<const L: usize>(
        &self,
        x: i32,
        y: i32,
        s: &mut Scratch,
        visit: &mut impl FnMut(&Group, &[f64; LANES]),
    ) -> bool {
        let layout = Layout::of(L, self.plan.colour_names.len(), self.plan.holdouts);
        if !self.gather_media(x, y, s) {
            return false;
        }
        let opaque = self.terms::<L>(s, &layout);
        merge_ops(s);
        let parts = if opaque { layout.full } else { layout.plain };
        // The sums in registers for the common counts of parts.
        let events = match parts {
            3 => accumulate::<3>(s, &layout, parts),
            4 => accumulate::<4>(s, &layout, parts),
            5 => accumulate::<5>(s, &layout, parts),
            7 => accumulate::<7>(s, &layout, parts),
            8 => accumulate::<8>(s, &layout, parts),
            11 => accumulate::<11>(s, &layout, parts),
            _ => accumulate::<0>(s, &layout, parts),
        };
        let Some(events) = events else {
            return false;
        };
        match (opaque, layout.holdouts) {
            (false, false) => self.finish::<L, false, false>(s, &layout, parts, events, visit),
            (false, true) => self.finish::<L, false, true>(s, &layout, parts, events, visit),
            (true, false) => self.finish::<L, true, false>(s, &layout, parts, events, visit),
            (true, true) => self.finish::<L, true, true>(s, &layout, parts, events, visit),
        }
        true
    }

    /// Gathers the depths of pixel (`x`, `y`) and orders the samples and the volumes' ends
    /// as the engine does; false when the pixel is the engine's.
    fn gather_media(&self, x: i32, y: i32, s: &mut Scratch) -> bool {
        s.key_z.clear();
        s.key_zb.clear();
        s.element.clear();
        s.ranges.clear();
        for (input, src) in self.sources.iter().enumerate() {
            if let Some(p) = src.window.index(x, y) {
                let range = src.offsets[p]..src.offsets[p + 1];
                s.key_z.extend_from_slice(&src.z[range.clone()]);
                s.key_zb.extend_from_slice(&src.zback[range.clone()]);
                s.element
                    .resize(s.element.len() + range.len(), !src.holdout);
                s.ranges.push((input as u32, range));
            }
        }
        let n = s.key_z.len();
        let (mut volumes, mut negative_zero) = (false, false);
        for (&f, &b) in s.key_z.iter().zip(&s.key_zb) {
            volumes |= b > f;
            negative_zero |= (f.to_bits() == 1 << 31) | (b.to_bits() == 1 << 31);
        }
        if !volumes || negative_zero || n > ROW_MASK as usize {
            return false;
        }
        // Front to back by (depth, gather position): the engine's order of its keys.
        let sorted = s.key_z.windows(2).fold(true, |sorted, w| {
            sorted & (total_key(w[0]) <= total_key(w[1]))
        });
        s.order.clear();
        if sorted {
            s.order.extend(0..n as u32);
        } else {
            sort_packed(&mut s.packed, s.key_z.iter().copied());
            s.order.extend(s.packed.iter().map(|&p| p as u32));
            std::mem::swap(&mut s.z, &mut s.key_z);
            std::mem::swap(&mut s.zb, &mut s.key_zb);
            s.key_z.clear();
            s.key_z.extend(s.order.iter().map(|&g| s.z[g as usize]));
            s.key_zb.clear();
            s.key_zb.extend(s.order.iter().map(|&g| s.zb[g as usize]));
        }
        if self.layered_keys(s) {
            return false;
        }
        // The volumes by back depth, then position: as they come when already in order.
        s.ends.clear();
        for (k, (&f, &b)) in s.key_z.iter().zip(&s.key_zb).enumerate() {
            if b > f {
                s.ends.push(u64::from(total_key(b)) << 32 | k as u64);
            }
        }
        if !s.ends.is_sorted() {
            s.ends.sort_unstable();
        }
        true
    }

    /// The engine's test for a pixel of separate layers (see `Sweep::is_layered`), on the
    /// ordered samples of a pixel with volumes.
    fn layered_keys(&self, s: &Scratch) -> bool {
        if self.subdivides() || s.element.iter().any(|e| !e) {
            return false;
        }
        // Overlaps, which fail the test at once, first.
        let (z, zb) = (&s.key_z, &s.key_zb);
        z.windows(2).zip(zb).all(|(w, b)| w[0] < w[1] && *b <= w[1])
            && z.iter()
                .zip(zb)
                .all(|(f, b)| b <= f || (f.is_finite() && b.is_finite()))
    }

    /// Every gathered sample's terms row (see [`Layout`]), and the row of zeros; true when
    /// some volume is opaque in some lane.
    fn terms<const L: usize>(&self, s: &mut Scratch, layout: &Layout) -> bool {
        let (stride, ncol) = (layout.full, layout.colours);
        let lanes_of = &self.plan.colour_lanes[..];
        s.terms.clear();
        s.terms.resize((s.key_z.len() + 1) * stride, 0.0);
        let mut opaque = false;
        let mut rows = s.terms.chunks_exact_mut(stride);
        for &(input, ref range) in &s.ranges {
            let src = &self.sources[input as usize];
            let element = !src.holdout;
            let depths = src.z[range.clone()].iter().zip(&src.zback[range.clone()]);
            for (i, (row, (&z, &zb))) in range.clone().zip((&mut rows).zip(depths)) {
                let mut alphas = [0.0; L];
                for (a, lane) in alphas.iter_mut().zip(&src.lanes) {
                    *a = lane.at(i);
                }
                let (head, rest) = row.split_at_mut(L);
                let colours = &mut rest[..ncol];
                if zb <= z {
                    head.copy_from_slice(&alphas);
                    if element {
                        for (c, col) in colours.iter_mut().zip(&src.colours) {
                            if let Some(col) = col {
                                *c = 0.0 + f64::from(col[i]);
                            }
                        }
                    }
                    continue;
                }
                layer_terms(
                    &alphas,
                    f64::from(zb) - f64::from(z),
                    |ch| src.colours[ch].map_or(0.0, |c| f64::from(c[i])),
                    lanes_of,
                    &mut row[..L + ncol],
                );
                if !element {
                    row[L..L + ncol].fill(0.0);
                } else if layout.holdouts {
                    let (d, rest) = row.split_at_mut(layout.element_density);
                    rest[..L].copy_from_slice(&d[..L]);
                }
                if alphas.iter().any(|&a| a >= 1.0) {
                    opaque = true;
                    self.opaque_row::<L>(row, layout, element);
                }
            }
        }
        opaque
    }

    /// Moves the opaque lanes of a volume's row (infinite density) to the opaque parts: a
    /// count, the elements' count, and the colours of the lane.
    fn opaque_row<const L: usize>(&self, row: &mut [f64], layout: &Layout, element: bool) {
        for l in 0..L {
            if row[l] == f64::INFINITY {
                row[l] = 0.0;
                row[layout.opaque + l] = 1.0;
                if element {
                    row[layout.opaque_elements + l] = 1.0;
                    if layout.holdouts {
                        row[layout.element_density + l] = 0.0;
                    }
                }
            }
        }
        for (ch, &l) in self.plan.colour_lanes.iter().enumerate() {
            if row[layout.opaque + l] == 1.0 {
                row[layout.opaque_colour + ch] = row[L + ch];
                row[L + ch] = 0.0;
            }
        }
    }

    /// Takes the spans' exponentials, independent of one another, then hands the `events`
    /// over in order with the transmittance in front of each. Each span's sums (`parts` of
    /// them) become its media state as in `Media::state`, with opaque parts when `O` and
    /// holdouts' when `H` (both known when compiling, so the common case reads neither).
    #[inline(never)]
    fn finish<const L: usize, const O: bool, const H: bool>(
        &self,
        s: &mut Scratch,
        layout: &Layout,
        parts: usize,
        events: usize,
        visit: &mut impl FnMut(&Group, &[f64; LANES]),
    ) {
        let lanes_of = &self.plan.colour_lanes[..];
        let ncol = layout.colours;
        room(&mut s.depth, events);
        room(&mut s.exp, events);
        room(&mut s.media, events);
        room(&mut s.id_weight, events);
        let Scratch {
            terms,
            from,
            to,
            elements,
            point,
            values,
            depth,
            exp,
            media,
            id_weight,
            ..
        } = s;
        let (from, to, elements, point) = (
            &from[..events],
            &to[..events],
            &elements[..events],
            &point[..events],
        );
        let values = &mut values[..events * parts];
        let (depth, exp) = (&mut depth[..events], &mut exp[..events]);
        let (media, id_weight) = (&mut media[..events], &mut id_weight[..events]);
        // A span's media state from its sums (as `Media::state` reads them).
        let state = |v: &[f64]| -> [LaneState; L] {
            std::array::from_fn(|l| {
                let part = |offset: usize| if O { v[offset + l] } else { 0.0 };
                let element_density = if H {
                    v[layout.element_density + l]
                } else {
                    0.0
                };
                lane_state(
                    part(layout.opaque),
                    part(layout.opaque_elements),
                    v[l],
                    element_density,
                    H,
                )
            })
        };
        // Each span's optical depths (and colours where opaque media share theirs); each
        // point's values, as the engine's evaluation of a point alone at its depth gives them.
        for (ev, v) in values.chunks_exact_mut(parts).enumerate() {
            if point[ev] != u32::MAX {
                let row = point[ev] as usize * layout.full;
                let alphas = &terms[row..row + L];
                let m = &mut media[ev];
                *m = MediaSpan {
                    alpha: [0.0; LANES],
                    trans: [1.0; LANES],
                    visible: [0.0; LANES],
                };
                for (l, &a) in alphas.iter().enumerate() {
                    (m.alpha[l], m.trans[l]) = coincident::combine(&[a]);
                    if elements[ev] {
                        m.visible[l] = 0.0 + a;
                    }
                }
                id_weight[ev] = if elements[ev] { alphas[0] } else { -1.0 };
                depth[ev] = [0.0; LANES];
                continue;
            }
            if O {
                for (ch, &l) in lanes_of.iter().enumerate() {
                    let (count, colour) = (v[layout.opaque + l], v[layout.opaque_colour + ch]);
                    v[L + ch] = colour_state(count, colour, v[L + ch]);
                }
            }
            let width = f64::from(to[ev]) - f64::from(from[ev]);
            depth[ev][..L].copy_from_slice(&span_depths(&state(v), width));
        }
        // The exponentials, in a loop of their own.
        for (e, d) in exp.iter_mut().zip(depth.iter()) {
            for l in 0..L {
                e[l] = split::span_exp(d[l]);
            }
        }
        for (ev, v) in values.chunks_exact_mut(parts).enumerate() {
            if point[ev] != u32::MAX {
                continue;
            }
            let d = depth[ev].first_chunk::<L>().expect("L lanes");
            let e = exp[ev].first_chunk::<L>().expect("L lanes");
            let width = f64::from(to[ev]) - f64::from(from[ev]);
            let st = state(v);
            let m = span_from_exps(&st, width, d, e, lanes_of, &mut v[L..L + ncol]);
            id_weight[ev] = m.visible[0];
            media[ev] = m;
        }
        let mut front = [1.0f64; LANES];
        for ev in 0..events {
            let m = &media[ev];
            let colour = if point[ev] == u32::MAX {
                &values[ev * parts + L..ev * parts + L + ncol]
            } else {
                let row = point[ev] as usize * layout.full;
                &terms[row + L..row + L + ncol]
            };
            let g = Group {
                z: from[ev],
                zback: to[ev],
                alpha: m.alpha,
                trans: m.trans,
                visible: m.visible,
                colour,
                ids: &[],
                id_weight: id_weight[ev],
                elements: elements[ev],
            };
            visit(&g, &front);
            for (f, t) in front.iter_mut().zip(&g.trans).take(L) {
                *f *= t;
            }
        }
    }
}

/// The starts and the ends as operations, merged by depth with the ends first where they
/// meet: the engine's order of opens and closes.
fn merge_ops(s: &mut Scratch) {
    let Scratch {
        order,
        key_z,
        key_zb,
        ends,
        starts,
        closes,
        ops,
        ..
    } = s;
    starts.clear();
    for ((&f, &b), &row) in key_z.iter().zip(key_zb.iter()).zip(order.iter()) {
        let kind = if b > f { OPEN } else { POINT };
        starts.push(u64::from(total_key(f)) << 32 | u64::from(kind << KIND_SHIFT | row));
    }
    starts.push(u64::MAX);
    closes.clear();
    closes.extend(
        ends.iter()
            .map(|&e| e >> 32 << 32 | u64::from(CLOSE << KIND_SHIFT | order[e as u32 as usize])),
    );
    closes.push(u64::MAX);
    let total = starts.len() + closes.len() - 2;
    room(ops, total);
    // The sentinels sort behind every depth, so neither list runs out before the end.
    let (mut i, mut e) = (0, 0);
    for o in &mut ops[..total] {
        let (start, close) = (starts[i], closes[e]);
        let take_close = close >> 32 <= start >> 32;
        *o = if take_close { close } else { start };
        e += usize::from(take_close);
        i += usize::from(!take_close);
    }
}

/// Runs the sums over the merged operations, recording the events: at the first operation
/// of each depth, the span in front of it when volumes are open (with the sums there); a
/// point where it stands. Every opening adds its row and every closing takes it away (the
/// row of zeros for points); the sums restart at zero whenever nothing is open. Returns the
/// number of events, or `None` when two points share a depth (the engine's groups). `N`
/// is the number of parts when known when compiling (the sums are then kept in registers),
/// or 0.
fn accumulate<const N: usize>(s: &mut Scratch, layout: &Layout, parts: usize) -> Option<usize> {
    let mut fixed = [Sum::default(); N];
    let mut spare = Vec::new();
    let sums: &mut [Sum] = if N > 0 {
        &mut fixed
    } else {
        spare = std::mem::take(&mut s.sums);
        spare.clear();
        spare.resize(parts, Sum::default());
        &mut spare
    };
    let events = run(s, layout, sums);
    if N == 0 {
        s.sums = spare;
    }
    events
}

/// The loop of [`accumulate`] over `sums`.
#[inline(always)]
fn run(s: &mut Scratch, layout: &Layout, sums: &mut [Sum]) -> Option<usize> {
    let parts = sums.len();
    let stride = layout.full;
    let zero_row = s.key_z.len();
    let ops = &s.ops[..s.key_z.len() + s.ends.len()];
    // At most a span and a point for each operation.
    let most = 2 * ops.len();
    room(&mut s.from, most);
    room(&mut s.to, most);
    room(&mut s.elements, most);
    room(&mut s.point, most);
    room(&mut s.values, most * parts);
    let (mut open, mut open_elements) = (0i64, 0i64);
    let (mut at, mut last_point) = (0u32, u32::MAX);
    let mut events = 0;
    for &op in ops {
        let key = (op >> 32) as u32;
        let kind = op as u32 >> KIND_SHIFT;
        let row = (op as u32 & ROW_MASK) as usize;
        if open > 0 && key != at {
            s.from[events] = depth_of(at);
            s.to[events] = depth_of(key);
            s.elements[events] = open_elements > 0;
            s.point[events] = u32::MAX;
            let values = &mut s.values[events * parts..(events + 1) * parts];
            for (v, sum) in values.iter_mut().zip(sums.iter()) {
                *v = sum.value();
            }
            events += 1;
        }
        at = key;
        // A closing takes its row away: the terms negated (through their sign bit, so that
        // no branch on the kind is made of it).
        let negate = u64::from(kind == CLOSE) << 63;
        let r = if kind == POINT { zero_row } else { row };
        let terms = &s.terms[r * stride..r * stride + parts];
        for (sum, &t) in sums.iter_mut().zip(terms) {
            sum.add(f64::from_bits(t.to_bits() ^ negate));
        }
        let step = i64::from(kind == OPEN) - i64::from(kind == CLOSE);
        open += step;
        open_elements += step * i64::from(s.element[row]);
        if open == 0 {
            sums.fill(Sum::default());
        }
        if kind == POINT {
            if key == last_point {
                return None;
            }
            last_point = key;
            s.from[events] = depth_of(key);
            s.to[events] = depth_of(key);
            s.elements[events] = s.element[row];
            s.point[events] = row as u32;
            events += 1;
        }
    }
    Some(events)
}

#[cfg(test)]
mod tests {
    use super::super::{Scratch, Sweep};
    use crate::channel::{Channel, LANES};
    use crate::engine::plan::Part;
    use crate::engine::Route;
    use crate::image::DeepImage;
    use crate::options::{Model, Options};
    use crate::test_images::{crowded, real_files, varied, Channels};
    use crate::window::Window;

    /// Every value the events of pixel (`x`, `y`) hand a consumer, in order.
    fn events(sweep: &Sweep, x: i32, y: i32, s: &mut Scratch, out: &mut Vec<u64>) {
        out.clear();
        sweep.pixel(x, y, s, |g, front| {
            super::super::event_bits(g, front, out);
        });
    }

    /// Walks every pixel of `inputs` through the lean walk and through the engine alone
    /// (deep outputs' bounded spans with `tolerance`), asserting the same events bit for bit
    /// and the same bound; returns how many pixels the lean walk took.
    fn assert_same(inputs: &[(&DeepImage, Part)], tolerance: Option<f64>, what: &str) -> usize {
        let mut lean = Sweep::new(inputs, &Options::default()).unwrap();
        let general = Route::GeneralWalk;
        let mut engine = Sweep::routed(inputs, &Options::default(), general).unwrap();
        if let Some(t) = tolerance {
            lean.bound_spans(t);
            engine.bound_spans(t);
        }
        let (mut sl, mut se) = (Scratch::default(), Scratch::default());
        let (mut a, mut b) = (Vec::new(), Vec::new());
        let mut taken = 0;
        let w = lean.plan.window;
        for y in w.y_min..=w.y_max {
            for x in w.x_min..=w.x_max {
                events(&lean, x, y, &mut sl, &mut a);
                events(&engine, x, y, &mut se, &mut b);
                if a != b {
                    let at = a.iter().zip(&b).take_while(|(p, q)| p == q).count();
                    panic!(
                        "{what}: pixel ({x}, {y}): {} values, the engine's {}; first differing \
                         at {at}: {:x?} against {:x?}",
                        a.len(),
                        b.len(),
                        &a[at..(at + 4).min(a.len())],
                        &b[at..(at + 4).min(b.len())]
                    );
                }
                if lean.media_walks() {
                    let s = &mut sl.media_walk;
                    taken += usize::from(if lean.plan.lanes == 1 {
                        lean.media_walk::<1>(x, y, s, &mut |_, _| {})
                    } else {
                        lean.media_walk::<LANES>(x, y, s, &mut |_, _| {})
                    });
                }
            }
        }
        assert_eq!(sl.bound().to_bits(), se.bound().to_bits(), "{what}: bounds");
        taken
    }

    /// Generated points without id channels.
    const POINTS: Channels = Channels {
        zback: true,
        alpha: true,
        coloured: false,
        extra: false,
    };

    #[test]
    fn crowded_volumes_walk_as_the_engine_bit_for_bit() {
        let w = Window::new(0, 0, 23, 19);
        let mono = crowded(1, w, false);
        let coloured = crowded(2, w, true);
        let other = crowded(3, Window::new(-4, 3, 17, 25), false);
        let points = varied(4, Window::new(2, -3, 27, 15), POINTS, true);
        let (e, h) = (Part::Element, Part::Holdout);
        for (inputs, what) in [
            (&[(&mono, e)][..], "flatten"),
            (&[(&coloured, e)], "flatten, coloured alpha"),
            (&[(&mono, e), (&other, e)], "merge"),
            (
                &[(&mono, e), (&coloured, e), (&points, e)],
                "merge of three",
            ),
            (&[(&mono, e), (&other, h)], "cutout"),
            (
                &[(&points, h), (&coloured, e), (&other, h)],
                "cutout by two",
            ),
        ] {
            let holdouts = inputs.iter().any(|(_, p)| *p == h);
            let taken = assert_same(inputs, None, what);
            assert!(taken > 150, "{what}: {taken} pixels taken");
            // Deep outputs keep whole spans, so take the lean walk, without holdouts.
            let taken = assert_same(inputs, Some(1e-4), what);
            assert_eq!(taken > 150, !holdouts, "{what}, deep: {taken} pixels taken");
        }
    }

    #[test]
    fn the_engine_keeps_what_the_lean_walk_does_not_take() {
        let w = Window::new(0, 0, 11, 9);
        let img = crowded(5, w, false);
        let linear = Options {
            model: Model::Linear,
            ..Options::default()
        };
        assert!(!Sweep::new(&[(&img, Part::Element)], &linear)
            .unwrap()
            .media_walks());
        // Inputs of mixed models (one recording linear) are the engine's.
        let lin = img.clone().with_volume_model(Some(Model::Linear));
        let both = [(&img, Part::Element), (&lin, Part::Element)];
        assert!(!Sweep::new(&both, &Options::default())
            .unwrap()
            .media_walks());
        // Id channels are the engine's; so are pixels of points only.
        let ids = varied(6, w, Channels::VOLUMES, true);
        let sweep = Sweep::new(&[(&ids, Part::Element)], &Options::default()).unwrap();
        assert!(!sweep.media_walks());
        let points = varied(7, w, Channels::RGBA, false);
        let sweep = Sweep::new(&[(&points, Part::Element)], &Options::default()).unwrap();
        assert!(!sweep.media_walks());
        let taken = assert_same(&[(&img, Part::Element)], None, "flatten");
        assert!(taken > 30, "{taken} pixels taken");
    }

    /// `img` with every sample made a volume reaching `reach` of its depth behind it.
    fn as_volumes(img: &DeepImage, reach: f32) -> DeepImage {
        let z = img.float("Z").unwrap();
        let zback = z.iter().map(|z| z + reach * z.abs().max(1.0)).collect();
        let mut channels: Vec<Channel> = img
            .channels()
            .iter()
            .filter(|c| c.name != "ZBack")
            .cloned()
            .collect();
        channels.push(Channel::float("ZBack", zback));
        let counts: Vec<u32> = img.counts().map(|n| n as u32).collect();
        DeepImage::new(img.window(), &counts, channels).unwrap()
    }

    #[test]
    fn real_files_as_volumes_walk_as_the_engine_bit_for_bit() {
        let Some((lowres, _)) = real_files() else {
            return;
        };
        let [b, l, t] = [&lowres[0], &lowres[1], &lowres[2]];
        let (lv, tv) = (as_volumes(l, 0.05), as_volumes(t, 0.5));
        let (e, h) = (Part::Element, Part::Holdout);
        for (inputs, what) in [
            (&[(&lv, e)][..], "flatten of Leaves as volumes"),
            (&[(b, e), (&lv, e), (&tv, e)], "merge with volumes"),
            (&[(&tv, e), (b, h), (&lv, h)], "cutout of volumes"),
        ] {
            let taken = assert_same(inputs, None, what);
            assert!(taken > 1000, "{what}: {taken} pixels taken");
        }
    }
}
