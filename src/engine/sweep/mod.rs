//! The one engine behind every operation: per pixel, gather the
//! samples of every input, sort them front to back, and walk the groups of coincident samples
//! keeping the transmittance in front. Consumers (flat and deep outputs) see each group's
//! combined alpha, transmittance, and what its elements add; holdouts only attenuate.
//!
//! Beside it: the merge across inputs of the pixels that need less than the walk (layered
//! ones, see [`crate::image::Layered`]) (`merge`) and the scan of an output row (`rows`),
//! which the fast paths of the outputs use.

mod batch;
mod media_walk;
mod mixed_bound;

use super::media::{layer_terms, Media};
use super::plan::{LaneSource, Part, Plan};
use crate::channel::LANES;
use crate::error::Result;
use crate::image::{DeepImage, Layered};
use crate::math::{coincident, mixed, split};
use crate::options::{Coincidence, Model, Options};
use crate::window::Window;
use std::cmp::Ordering;

/// One input, resolved to slices for the inner loop.
pub(crate) struct Source<'a> {
    pub window: Window,
    pub offsets: &'a [usize],
    pub layered: &'a Layered,
    pub z: &'a [f32],
    /// `ZBack`, or `Z` again when the input has none: every sample's back depth.
    pub zback: &'a [f32],
    pub lanes: [Lane<'a>; LANES],
    /// Per output colour channel, the input's samples (none: the colour is 0).
    pub colours: Vec<Option<&'a [f32]>>,
    pub ids: Vec<Option<&'a [u32]>>,
    pub holdout: bool,
    /// The model this input's volumes are read with (its own, else the options').
    pub model: Model,
}

impl Source<'_> {
    /// The back depth of sample `i` (its depth, for a point).
    #[inline]
    pub fn zback_at(&self, i: usize) -> f32 {
        self.zback[i]
    }
}

/// Where one alpha lane of an input is read: a channel, or the mean of the coloured alphas.
#[derive(Clone, Copy)]
pub(crate) enum Lane<'a> {
    One(&'a [f32]),
    Mean([&'a [f32]; 3]),
}

impl<'a> Lane<'a> {
    /// The lane of `img` that `source` names.
    pub fn of(img: &'a DeepImage, source: &LaneSource) -> Self {
        match *source {
            LaneSource::Channel(c) => Lane::One(img.float_at(c)),
            LaneSource::Mean([r, g, b]) => {
                Lane::Mean([img.float_at(r), img.float_at(g), img.float_at(b)])
            }
        }
    }

    /// The lane's alpha of sample `i`.
    #[inline]
    pub fn at(&self, i: usize) -> f64 {
        match self {
            Lane::One(a) => f64::from(a[i]),
            Lane::Mean([r, g, b]) => (f64::from(r[i]) + f64::from(g[i]) + f64::from(b[i])) / 3.0,
        }
    }
}

/// How many times a span may be halved for a deep output's tolerance (at most 4096 pieces).
const MAX_HALVINGS: u32 = 12;

/// A sample's place in the front-to-back order: depth, then input, then stored index.
/// `zb > z` marks a volume over `[z, zb]`.
#[derive(Clone, Copy, Debug)]
struct Key {
    z: f32,
    zb: f32,
    input: u32,
    sample: usize,
}

impl Key {
    #[inline]
    fn is_volume(&self) -> bool {
        self.zb > self.z
    }
}

/// Sorts `depths` by their total order, then their position, into `packed` as
/// `key << 32 | position`; false (nothing sorted) when there are too many to number in 32 bits.
fn sort_packed(packed: &mut Vec<u64>, depths: impl ExactSizeIterator<Item = f32>) -> bool {
    if depths.len() > u32::MAX as usize {
        return false;
    }
    packed.clear();
    packed.extend(
        depths
            .enumerate()
            .map(|(i, z)| (u64::from(total_key(z)) << 32) | i as u64),
    );
    packed.sort_unstable();
    true
}

/// `z` as an integer with the order of `f32::total_cmp` (negative values reversed below the
/// positive ones, -0 just below +0).
#[inline]
fn total_key(z: f32) -> u32 {
    let bits = z.to_bits();
    if bits >> 31 == 1 {
        !bits
    } else {
        bits | 1 << 31
    }
}

#[inline]
fn order(a: &Key, b: &Key) -> Ordering {
    a.z.total_cmp(&b.z)
        .then(a.input.cmp(&b.input))
        .then(a.sample.cmp(&b.sample))
}

/// What the walk hands to evaluation: a group of points at one depth, or a span between two
/// breakpoints with the volumes open across it.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Event {
    Points(f32),
    Span(f32, f32),
}

/// Per-thread working memory; reused from pixel to pixel so the sweep allocates nothing once
/// warm.
#[derive(Default)]
pub(crate) struct Scratch {
    keys: Vec<Key>,
    /// Sorting room: packed depth keys, and the keys and ends in their new order.
    packed: Vec<u64>,
    sorted_keys: Vec<Key>,
    sorted_ends: Vec<(f32, usize)>,
    /// Volumes by back depth: (ZBack, index into `keys`).
    ends: Vec<(f32, usize)>,
    /// Indices into `keys` of the volumes open at the current depth.
    open: Vec<usize>,
    /// Position in `open` of each key (for O(1) removal).
    slot: Vec<usize>,
    /// Open volumes, and those of them that are elements.
    open_count: usize,
    open_elements: usize,
    /// Running sums of the open exponential volumes.
    media: Media,
    /// The media terms of every open volume, by key index (see [`layer_terms`]).
    layer_terms: Vec<f64>,
    /// The events of a batched walk.
    steps: batch::Steps,
    /// The lean exponential walk's memory.
    media_walk: media_walk::Scratch,
    /// The largest interior-error bound of the spans walked so far (deep outputs).
    pub bound: f64,
    /// Members of the current event (indices into `keys`).
    members: Vec<usize>,
    alphas: Vec<f64>,
    scales: Vec<f64>,
    weights: Vec<f64>,
    coincident: coincident::Scratch,
    mixed: mixed::Scratch,
    /// Per member of the current event: true when its input is read linear.
    linear: Vec<bool>,
    /// Room for the mixed spans' bound: stored colours, per-channel gaps, prefix products.
    bound_colour: Vec<f64>,
    bound_gap: Vec<f64>,
    bound_prefix: Vec<f64>,
    /// Mixed deep outputs: the transmittance in front of the walk's position per lane, and
    /// through the span last bounded (mixed bounds are absolute, see `mixed_bound`).
    front: [f64; LANES],
    span_trans: [f64; LANES],
    colour: Vec<f64>,
    ids: Vec<u32>,
}

/// What one event (a group of coincident points, or a span of volume pieces) does to the
/// pixel, relative to the transmittance in front of it.
pub(crate) struct Group<'s> {
    pub z: f32,
    /// Back depth: `z` for points, the span's end for volume pieces.
    pub zback: f32,
    /// Combined alpha of every member, elements and holdouts, per lane.
    pub alpha: [f64; LANES],
    /// Transmittance through every member, per lane.
    pub trans: [f64; LANES],
    /// `Σ ŵ α` over the elements, per lane.
    pub visible: [f64; LANES],
    /// `Σ ŵ c` over the elements, per output colour channel.
    pub colour: &'s [f64],
    /// Id of the element that is seen most, per output id channel.
    pub ids: &'s [u32],
    /// `ŵ α` (lane 0) of the element the ids came from.
    pub id_weight: f64,
    /// True when some member is an element.
    pub elements: bool,
}

/// The engine, bound to a set of inputs and options.
pub(crate) struct Sweep<'a> {
    sources: Vec<Source<'a>>,
    pub plan: Plan,
    policy: Coincidence,
    /// The inputs' model when they share one; else (`mixed`) the exponential model deep
    /// outputs store their spans in, bounded and subdivided like any re-expressed span.
    model: Model,
    /// Inputs read under different models: spans and groups that mix them take the
    /// mixed weights, and the running sums of the exponential walks are off.
    mixed: bool,
    /// The options' policy is the symmetric one: resolved per group by its members' models.
    symmetric: bool,
    /// Exponential spans from running sums (true) or from their pieces (a cross-check).
    media_spans: bool,
    /// Exponential walks in batches (true) or in one pass (a cross-check).
    batched: bool,
    /// Pixels of volumes through the lean exponential walk where it applies (true), or the
    /// engine's walk alone (a cross-check).
    media_walk: bool,
    /// Deep outputs: bound the interior error of spans, subdividing to this tolerance.
    subdivide: Option<f64>,
}

impl<'a> Sweep<'a> {
    /// The number of input samples at pixel (`x`, `y`).
    pub fn sample_count(&self, x: i32, y: i32) -> usize {
        self.sources
            .iter()
            .filter_map(|s| {
                s.window
                    .index(x, y)
                    .map(|p| s.offsets[p + 1] - s.offsets[p])
            })
            .sum()
    }

    /// The model deep results are stored in: the inputs' shared one, else exponential.
    pub fn model(&self) -> Model {
        self.model
    }

    /// The inputs, resolved; the fast paths read them directly.
    pub fn sources(&self) -> &[Source<'a>] {
        &self.sources
    }

    /// True when deep outputs cut lone volumes into pieces (the linear model, or holdouts
    /// under the exponential one), so a layered pixel with volumes is not taken whole.
    pub fn subdivides(&self) -> bool {
        self.subdivide.is_some()
            && (self.mixed || self.model != Model::Exponential || self.plan.holdouts)
    }

    /// True when exponential spans come from the running sums: every input read exponential.
    #[inline]
    fn media(&self) -> bool {
        !self.mixed && self.model == Model::Exponential && self.media_spans
    }

    /// Makes the walk bound (and to `tolerance`, when positive, subdivide) the spans of a
    /// deep output.
    pub fn bound_spans(&mut self, tolerance: f64) {
        self.subdivide = Some(tolerance);
    }

    /// Resolves `inputs` against their plan.
    pub fn new(inputs: &[(&'a DeepImage, Part)], options: &Options) -> Result<Self> {
        let plan = Plan::new(inputs)?;
        let models: Vec<Model> = inputs.iter().map(|(i, _)| i.model_under(options)).collect();
        let mixed = models.windows(2).any(|w| w[0] != w[1]);
        let model = match models.first() {
            Some(&m) if !mixed => m,
            _ => Model::Exponential,
        };
        let sources = inputs
            .iter()
            .zip(&plan.inputs)
            .map(|((img, part), ip)| {
                let lane = |s: &LaneSource| Lane::of(img, s);
                Source {
                    window: img.window(),
                    offsets: img.offsets(),
                    layered: img.layered(),
                    z: img.float_at(img.layout().z),
                    zback: img.float_at(img.layout().zback.unwrap_or(img.layout().z)),
                    lanes: [
                        lane(&ip.lanes[0]),
                        lane(&ip.lanes[1]),
                        lane(&ip.lanes[2]),
                        lane(&ip.lanes[3]),
                    ],
                    colours: ip
                        .colours
                        .iter()
                        .map(|c| c.map(|c| img.float_at(c)))
                        .collect(),
                    ids: ip
                        .ids
                        .iter()
                        .map(|c| c.and_then(|c| img.channels()[c].data.as_uint()))
                        .collect(),
                    holdout: *part == Part::Holdout,
                    model: img.model_under(options),
                }
            })
            .collect();
        Ok(Sweep {
            sources,
            plan,
            policy: options.coincidence.resolve(model),
            model,
            mixed,
            symmetric: options.coincidence == Coincidence::Symmetric,
            media_spans: true,
            batched: true,
            media_walk: true,
            subdivide: None,
        })
    }

    /// Fills `scratch.keys` with the samples of pixel (`x`, `y`) in front-to-back order and
    /// `scratch.ends` with its volumes in order of their back depth.
    fn gather(&self, x: i32, y: i32, scratch: &mut Scratch) {
        let keys = &mut scratch.keys;
        keys.clear();
        for (k, src) in self.sources.iter().enumerate() {
            if let Some(p) = src.window.index(x, y) {
                let input = k as u32;
                keys.extend((src.offsets[p]..src.offsets[p + 1]).map(|sample| {
                    let z = src.z[sample];
                    Key {
                        z,
                        zb: src.zback[sample],
                        input,
                        sample,
                    }
                }));
            }
        }
        // Gathered in (input, sample) order, so the order by (depth, gather position) is the
        // order by (depth, input, sample): one sort of packed integers, no comparator chain.
        let Scratch {
            keys,
            ends,
            packed,
            sorted_keys,
            sorted_ends,
            ..
        } = &mut *scratch;
        if !keys.is_sorted_by(|a, b| order(a, b) != Ordering::Greater) {
            if sort_packed(packed, keys.iter().map(|k| k.z)) {
                sorted_keys.clear();
                sorted_keys.extend(packed.iter().map(|&p| keys[p as u32 as usize]));
                std::mem::swap(keys, sorted_keys);
            } else {
                keys.sort_unstable_by(order);
            }
        }
        ends.clear();
        ends.extend(
            keys.iter()
                .enumerate()
                .filter(|(_, k)| k.is_volume())
                .map(|(i, k)| (k.zb, i)),
        );
        if !ends.is_sorted_by(|a, b| a.0 <= b.0) {
            if sort_packed(packed, ends.iter().map(|e| e.0)) {
                sorted_ends.clear();
                sorted_ends.extend(packed.iter().map(|&p| ends[p as u32 as usize]));
                std::mem::swap(ends, sorted_ends);
            } else {
                ends.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            }
        }
    }

    /// Walks the gathered samples front to back, calling `event(scratch, event)` with
    /// `scratch.members` holding the event's members: every group of coincident points, and
    /// every span between consecutive breakpoints across which volumes are open (their pieces).
    fn walk(&self, scratch: &mut Scratch, mut event: impl FnMut(&mut Scratch, Event)) {
        let n = scratch.keys.len();
        scratch.open.clear();
        scratch.open_count = 0;
        scratch.open_elements = 0;
        if self.open_lists() {
            scratch.slot.clear();
            scratch.slot.resize(n, usize::MAX);
        }
        let exponential = self.media();
        if exponential {
            scratch
                .media
                .reset(self.plan.colour_names.len(), self.plan.holdouts);
            let stride = self.plan.lanes + self.plan.colour_names.len();
            if scratch.layer_terms.len() < n * stride {
                scratch.layer_terms.resize(n * stride, 0.0);
            }
        }
        let tracks_front = self.mixed && self.subdivide.is_some();
        scratch.front = [1.0; LANES];
        let (mut i, mut e) = (0, 0);
        let mut at = f32::NEG_INFINITY;
        while i < n || e < scratch.ends.len() {
            let next_start = scratch.keys.get(i).map_or(f32::INFINITY, |k| k.z);
            let next_end = scratch.ends.get(e).map_or(f32::INFINITY, |k| k.0);
            let next = if i < n && (e >= scratch.ends.len() || next_start <= next_end) {
                next_start
            } else {
                next_end
            };
            if scratch.open_count > 0 && next > at {
                // Exponential spans are evaluated from the running sums; linear spans need
                // every open piece.
                scratch.members.clear();
                if !exponential {
                    let Scratch { open, members, .. } = &mut *scratch;
                    members.extend_from_slice(open);
                }
                self.span_events(scratch, at, next, &mut event);
            }
            at = next;
            while e < scratch.ends.len() && scratch.ends[e].0 == at {
                let k = scratch.ends[e].1;
                self.close(scratch, k, exponential);
                e += 1;
            }
            scratch.members.clear();
            let mut j = i;
            while j < n && scratch.keys[j].z == at {
                if scratch.keys[j].is_volume() {
                    self.open(scratch, j, exponential);
                } else {
                    scratch.members.push(j);
                }
                j += 1;
            }
            i = j;
            if !scratch.members.is_empty() {
                event(scratch, Event::Points(at));
                if tracks_front {
                    for &m in &scratch.members {
                        let k = scratch.keys[m];
                        let src = &self.sources[k.input as usize];
                        for l in 0..self.plan.lanes {
                            scratch.front[l] *= 1.0 - src.lanes[l].at(k.sample);
                        }
                    }
                }
            }
        }
    }

    /// Emits the span [`from`, `to`], cut into pieces when a deep output needs its interior
    /// error below the tolerance; records the largest bound achieved in `scratch.bound`.
    fn span_events(
        &self,
        s: &mut Scratch,
        from: f32,
        to: f32,
        event: &mut impl FnMut(&mut Scratch, Event),
    ) {
        let Some(tolerance) = self.subdivide else {
            event(s, Event::Span(from, to));
            return;
        };
        self.bounded_span(s, from, to, tolerance, 0, event);
    }

    /// Emits [`from`, `to`] whole when its bound is within `tolerance` (or it cannot be cut
    /// finer in f32, or it is cut deep enough), else its two halves, recursively.
    fn bounded_span(
        &self,
        s: &mut Scratch,
        from: f32,
        to: f32,
        tolerance: f64,
        depth: u32,
        event: &mut impl FnMut(&mut Scratch, Event),
    ) {
        let bound = self.span_bound(s, from, to);
        let mid = ((f64::from(from) + f64::from(to)) / 2.0) as f32;
        if tolerance <= 0.0
            || bound <= tolerance
            || depth >= MAX_HALVINGS
            || mid <= from
            || mid >= to
        {
            s.bound = s.bound.max(bound);
            event(s, Event::Span(from, to));
            if self.mixed {
                for l in 0..self.plan.lanes {
                    s.front[l] *= s.span_trans[l];
                }
            }
            return;
        }
        self.bounded_span(s, from, mid, tolerance, depth + 1, event);
        self.bounded_span(s, mid, to, tolerance, depth + 1, event);
    }

    /// A bound on the interior error of [`from`, `to`] stored as one deep sample.
    fn span_bound(&self, s: &mut Scratch, from: f32, to: f32) -> f64 {
        let width = f64::from(to) - f64::from(from);
        let lanes = self.plan.lanes;
        if self.mixed {
            return self.mixed_span_bound(s, from, to);
        }
        match self.model {
            Model::Exponential if !self.plan.holdouts => 0.0,
            Model::Exponential => s.media.cut_bound(lanes, width, &self.plan.colour_lanes),
            Model::Linear => {
                // The composite inside is ∫ Σ_j γ_j Π_{k≠j} r_k: its slope changes by at most
                // Σ_j p_j (A - a_j) over the span (each r_k falls by a_k), so it is within
                // Σ_j p_j (A - a_j) / 8 of the straight line the stored sample reads back as.
                let mut worst = 0.0f64;
                for l in 0..lanes {
                    let mut total = 0.0;
                    for &k in &s.open {
                        let key = &s.keys[k];
                        total += self.piece(key, l, from, to).0;
                    }
                    let mut alpha_bound = 0.0;
                    for &k in &s.open {
                        let key = &s.keys[k];
                        if !self.is_element(key) {
                            continue;
                        }
                        let (a, scale) = self.piece(key, l, from, to);
                        alpha_bound += a * (total - a);
                        let src = &self.sources[key.input as usize];
                        for (ch, c) in src.colours.iter().enumerate() {
                            if let (Some(c), true) = (c, self.plan.colour_lanes[ch] == l) {
                                let p = (scale * f64::from(c[key.sample])).abs();
                                worst = worst.max(p * (total - a) / 8.0);
                            }
                        }
                    }
                    worst = worst.max(alpha_bound / 8.0);
                }
                worst
            }
        }
    }

    /// Alpha and colour scale of the piece [`from`, `to`] of volume `key` in lane `l`.
    fn piece(&self, key: &Key, l: usize, from: f32, to: f32) -> (f64, f64) {
        let src = &self.sources[key.input as usize];
        let a = src.lanes[l].at(key.sample);
        let len = f64::from(key.zb) - f64::from(key.z);
        let width = f64::from(to) - f64::from(from);
        let p = split::piece_alpha(src.model, a, len, f64::from(from) - f64::from(key.z), width);
        (p, split::colour_scale(a, p, len, width))
    }

    fn is_element(&self, key: &Key) -> bool {
        !self.sources[key.input as usize].holdout
    }

    fn open(&self, s: &mut Scratch, k: usize, exponential: bool) {
        if self.open_lists() {
            s.slot[k] = s.open.len();
            s.open.push(k);
        }
        s.open_count += 1;
        s.open_elements += usize::from(self.is_element(&s.keys[k]));
        if exponential {
            self.update_media(s, k, 1.0);
        }
    }

    fn close(&self, s: &mut Scratch, k: usize, exponential: bool) {
        if self.open_lists() {
            let p = s.slot[k];
            s.open.swap_remove(p);
            if let Some(&moved) = s.open.get(p) {
                s.slot[moved] = p;
            }
            s.slot[k] = usize::MAX;
        }
        s.open_count -= 1;
        s.open_elements -= usize::from(self.is_element(&s.keys[k]));
        if exponential {
            self.update_media(s, k, -1.0);
        }
    }

    /// True when the walk keeps the list of open volumes: linear spans need their pieces and
    /// exponential spans their ids; otherwise the running sums and counts are all it needs.
    #[inline]
    fn open_lists(&self) -> bool {
        !self.media() || !self.plan.id_names.is_empty()
    }

    /// Adds or removes volume `k` in the running sums. Its terms (a logarithm per lane and
    /// colour) are computed when it opens and kept until it closes.
    fn update_media(&self, s: &mut Scratch, k: usize, sign: f64) {
        let key = s.keys[k];
        let src = &self.sources[key.input as usize];
        let lanes = self.plan.lanes;
        let stride = lanes + src.colours.len();
        let terms = &mut s.layer_terms[k * stride..(k + 1) * stride];
        if sign > 0.0 {
            let mut alphas = [0.0; LANES];
            for (l, a) in alphas.iter_mut().take(lanes).enumerate() {
                *a = src.lanes[l].at(key.sample);
            }
            layer_terms(
                &alphas[..lanes],
                f64::from(key.zb) - f64::from(key.z),
                |ch| src.colours[ch].map_or(0.0, |c| f64::from(c[key.sample])),
                &self.plan.colour_lanes,
                terms,
            );
        }
        s.media
            .apply(terms, lanes, !src.holdout, &self.plan.colour_lanes, sign);
    }

    /// The number of events of pixel (`x`, `y`) that hold an element: the sample count of a
    /// deep output.
    pub fn count(&self, x: i32, y: i32, scratch: &mut Scratch) -> usize {
        self.gather(x, y, scratch);
        let mut n = 0;
        self.walk(scratch, |s, ev| {
            let element = match ev {
                Event::Span(..) => s.open_elements > 0,
                Event::Points(_) => s.members.iter().any(|&m| self.is_element(&s.keys[m])),
            };
            n += usize::from(element);
        });
        n
    }

    /// Walks pixel (`x`, `y`) front to back, calling `visit(group, transmittance in front)`
    /// for every group of coincident points and every span of volume pieces.
    pub fn pixel(
        &self,
        x: i32,
        y: i32,
        scratch: &mut Scratch,
        mut visit: impl FnMut(&Group, &[f64; LANES]),
    ) {
        if self.media_walks() {
            let s = &mut scratch.media_walk;
            let done = if self.plan.lanes == 1 {
                self.media_walk::<1>(x, y, s, &mut visit)
            } else {
                self.media_walk::<LANES>(x, y, s, &mut visit)
            };
            if done {
                return;
            }
        }
        self.gather(x, y, scratch);
        let mut front = [1.0f64; LANES];
        let lanes = self.plan.lanes;
        if self.is_layered(scratch) {
            // Every sample alone in its depth range: the walk would hand them over one at a
            // time, whole, so skip its set-up and evaluate each as a layer in order.
            for k in 0..scratch.keys.len() {
                scratch.members.clear();
                scratch.members.push(k);
                let key = scratch.keys[k];
                let mut g = self.evaluate_point(scratch, key.z);
                g.zback = key.zb;
                visit(&g, &front);
                for (f, t) in front.iter_mut().zip(&g.trans).take(lanes) {
                    *f *= t;
                }
            }
            return;
        }
        if self.media() && self.batched {
            self.walk_batched(scratch, &mut visit);
            return;
        }
        self.walk(scratch, |s, ev| {
            let g = self.evaluate(s, ev);
            visit(&g, &front);
            for (f, t) in front.iter_mut().zip(&g.trans).take(lanes) {
                *f *= t;
            }
        });
    }

    /// True when the gathered samples are separate layers that the walk would evaluate one
    /// by one, whole: points at distinct depths, and (with no holdout samples, and no
    /// subdivision but the exponential model's without holdouts, which never cuts a lone
    /// volume) finite volumes that overlap nothing. A lone volume's span then adds exactly its own alpha and colour,
    /// which the point evaluation gives without the round trip through its density.
    fn is_layered(&self, s: &Scratch) -> bool {
        let keys = &s.keys;
        if s.ends.is_empty() {
            return keys.windows(2).all(|w| w[0].z != w[1].z);
        }
        // Without subdivision (flat outputs) a pixel without holdout samples qualifies; deep
        // outputs subdivide lone volumes only under the linear model or with holdouts, and
        // their counting pass must see the same pieces.
        if self.subdivides() || keys.iter().any(|k| self.sources[k.input as usize].holdout) {
            return false;
        }
        keys.iter()
            .all(|k| !k.is_volume() || (k.z.is_finite() && k.zb.is_finite()))
            && keys
                .windows(2)
                .all(|w| w[0].z < w[1].z && w[0].zb <= w[1].z)
    }

    /// The transmittance of pixel (`x`, `y`) at `depth`, per lane: `1 - v(depth)` with
    /// everything beyond `depth` discarded (seed §1) and points at `depth` kept; a volume
    /// that straddles `depth` counts up to it: the reference a deep shadow map's index is
    /// checked against.
    #[cfg(test)]
    pub fn transmittance_at(
        &self,
        x: i32,
        y: i32,
        depth: f32,
        scratch: &mut Scratch,
    ) -> [f64; LANES] {
        self.gather(x, y, scratch);
        let mut front = [1.0f64; LANES];
        let lanes = self.plan.lanes;
        self.walk(scratch, |s, ev| {
            let ev = match ev {
                Event::Points(z) if z <= depth => ev,
                Event::Span(a, b) if a < depth => Event::Span(a, b.min(depth)),
                _ => return,
            };
            let g = self.evaluate(s, ev);
            for (f, t) in front.iter_mut().zip(&g.trans).take(lanes) {
                *f *= t;
            }
        });
        if lanes == 1 {
            front = [front[0]; LANES];
        }
        front
    }

    /// Alphas, colour scales and weights of the current event's members, and what they add.
    fn evaluate<'s>(&self, s: &'s mut Scratch, ev: Event) -> Group<'s> {
        if let (Event::Span(from, to), true) = (ev, self.media()) {
            return self.evaluate_media(s, from, to);
        }
        if let (Event::Points(z), 1) = (ev, s.members.len()) {
            return self.evaluate_point(s, z);
        }
        let lanes = self.plan.lanes;
        let ncol = self.plan.colour_names.len();
        let Scratch {
            keys,
            members,
            alphas,
            scales,
            weights,
            coincident: cscratch,
            mixed: mscratch,
            linear,
            colour,
            ids,
            ..
        } = s;
        colour.clear();
        colour.resize(ncol, 0.0);
        ids.resize(self.plan.id_names.len(), 0);
        let n = members.len();
        let (z, zback) = match ev {
            Event::Points(z) => (z, z),
            Event::Span(a, b) => (a, b),
        };
        // A span's pieces are thin volumes of their inputs' models, and so are coincident
        // points under the symmetric policy: one model's policy, or the mixed weights when
        // the members' models differ.
        let (mix, policy) = if self.mixed {
            linear.clear();
            linear.extend(
                members
                    .iter()
                    .map(|&m| self.sources[keys[m].input as usize].model == Model::Linear),
            );
            let by_model = matches!(ev, Event::Span(..)) || self.symmetric;
            let mix = by_model && linear.windows(2).any(|w| w[0] != w[1]);
            let policy = match (by_model, linear.first()) {
                (false, _) => self.policy,
                (true, Some(true)) => Coincidence::Midpoint,
                (true, _) => Coincidence::Log,
            };
            (mix, policy)
        } else {
            let policy = match (ev, self.model) {
                (Event::Points(_), _) => self.policy,
                (Event::Span(..), Model::Exponential) => Coincidence::Log,
                (Event::Span(..), Model::Linear) => Coincidence::Midpoint,
            };
            (false, policy)
        };
        alphas.clear();
        scales.clear();
        for l in 0..lanes {
            for &m in members.iter() {
                let k = &keys[m];
                let (a, scale) = match ev {
                    Event::Points(_) => (self.sources[k.input as usize].lanes[l].at(k.sample), 1.0),
                    Event::Span(from, to) => self.piece(k, l, from, to),
                };
                alphas.push(a);
                scales.push(scale);
            }
        }
        weights.resize(n * lanes, 0.0);
        let mut g = Group {
            z,
            zback,
            alpha: [0.0; LANES],
            trans: [1.0; LANES],
            visible: [0.0; LANES],
            colour: &[],
            ids: &[],
            id_weight: -1.0,
            elements: false,
        };
        for l in 0..lanes {
            let r = l * n..(l + 1) * n;
            let (a, t) = if mix {
                mixed::weights(&alphas[r.clone()], linear, &mut weights[r], mscratch)
            } else {
                coincident::weights(policy, &alphas[r.clone()], &mut weights[r], cscratch)
            };
            g.alpha[l] = a;
            g.trans[l] = t;
        }
        for (m, &key) in members.iter().enumerate() {
            let k = &keys[key];
            let src = &self.sources[k.input as usize];
            if src.holdout {
                continue;
            }
            g.elements = true;
            for l in 0..lanes {
                g.visible[l] += weights[l * n + m] * alphas[l * n + m];
            }
            for (ch, (c, s)) in colour.iter_mut().zip(&src.colours).enumerate() {
                if let Some(s) = s {
                    let i = self.plan.colour_lanes[ch] * n + m;
                    *c += weights[i] * scales[i] * f64::from(s[k.sample]);
                }
            }
            let seen = weights[m] * alphas[m];
            if seen > g.id_weight {
                g.id_weight = seen;
                for (d, s) in ids.iter_mut().zip(&src.ids) {
                    *d = s.map_or(0, |s| s[k.sample]);
                }
            }
        }
        g.colour = &colour[..];
        g.ids = &ids[..];
        g
    }

    /// A point alone at its depth: the general evaluation with weight 1 (multiplying by it is
    /// exact), without its buffers, so the results are bit for bit the same. Also a lone
    /// volume taken whole (its alpha and colour as stored; the caller sets `zback`).
    fn evaluate_point<'s>(&self, s: &'s mut Scratch, z: f32) -> Group<'s> {
        let key = s.keys[s.members[0]];
        let src = &self.sources[key.input as usize];
        let mut g = Group {
            z,
            zback: z,
            alpha: [0.0; LANES],
            trans: [1.0; LANES],
            visible: [0.0; LANES],
            colour: &[],
            ids: &[],
            id_weight: -1.0,
            elements: !src.holdout,
        };
        for l in 0..self.plan.lanes {
            let a = src.lanes[l].at(key.sample);
            (g.alpha[l], g.trans[l]) = coincident::combine(&[a]);
            if !src.holdout {
                g.visible[l] += a;
            }
        }
        s.colour.clear();
        s.colour.resize(self.plan.colour_names.len(), 0.0);
        s.ids.resize(self.plan.id_names.len(), 0);
        if !src.holdout {
            for (c, col) in s.colour.iter_mut().zip(&src.colours) {
                if let Some(col) = col {
                    *c += f64::from(col[key.sample]);
                }
            }
            let seen = src.lanes[0].at(key.sample);
            if seen > g.id_weight {
                g.id_weight = seen;
                for (d, c) in s.ids.iter_mut().zip(&src.ids) {
                    *d = c.map_or(0, |c| c[key.sample]);
                }
            }
        }
        g.colour = &s.colour[..];
        g.ids = &s.ids[..];
        g
    }

    /// An exponential span from the running sums: O(1) in the number of open volumes.
    fn evaluate_media<'s>(&self, s: &'s mut Scratch, from: f32, to: f32) -> Group<'s> {
        let ncol = self.plan.colour_names.len();
        s.colour.clear();
        s.colour.resize(ncol, 0.0);
        let width = f64::from(to) - f64::from(from);
        let m = s.media.span(
            self.plan.lanes,
            width,
            &self.plan.colour_lanes,
            &mut s.colour,
        );
        self.span_ids(s);
        Group {
            z: from,
            zback: to,
            alpha: m.alpha,
            trans: m.trans,
            visible: m.visible,
            colour: &s.colour[..],
            ids: &s.ids[..],
            id_weight: m.visible[0],
            elements: s.open_elements > 0,
        }
    }

    /// The ids of an exponential span: those of the first open element (volumes rarely carry
    /// ids), in `s.ids`.
    fn span_ids<'s>(&self, s: &'s mut Scratch) -> &'s [u32] {
        s.ids.clear();
        s.ids.resize(self.plan.id_names.len(), 0);
        let first = if self.plan.id_names.is_empty() {
            None
        } else {
            s.open
                .iter()
                .copied()
                .find(|&k| self.is_element(&s.keys[k]))
        };
        if let Some(k) = first {
            let key = s.keys[k];
            let src = &self.sources[key.input as usize];
            for (d, c) in s.ids.iter_mut().zip(&src.ids) {
                *d = c.map_or(0, |c| c[key.sample]);
            }
        }
        &s.ids
    }
}

/// Every value a group and the transmittance in front of it hand a consumer, as bits,
/// appended to `out`: what the tests of the walks compare, event by event.
#[cfg(test)]
fn event_bits(g: &Group, front: &[f64; LANES], out: &mut Vec<u64>) {
    out.extend([g.z, g.zback].map(|v| u64::from(v.to_bits())));
    let lanes = g
        .alpha
        .iter()
        .chain(&g.trans)
        .chain(&g.visible)
        .chain(front);
    out.extend(lanes.chain(g.colour).map(|v| v.to_bits()));
    out.extend(g.ids.iter().map(|&i| u64::from(i)));
    out.push(g.id_weight.to_bits());
    out.push(u64::from(g.elements));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::channel::Channel;
    use crate::window::Window;

    /// `n` overlapping exponential volumes and a few points in one pixel, with coloured alpha.
    fn crowd(n: usize, seed: u64) -> DeepImage {
        let mut next = crate::test_rng::uniform(seed);
        let mut cols: Vec<Vec<f32>> = vec![Vec::new(); 8];
        for i in 0..n {
            let z = next() * 10.0;
            let len = if i % 5 == 0 { 0.0 } else { next() * 4.0 };
            let vals = [z, z + len, next(), next(), next(), next(), next(), next()];
            for (c, v) in cols.iter_mut().zip(vals) {
                c.push(v);
            }
        }
        if n > 3 {
            cols[2][1] = 1.0; // an opaque lane
        }
        let names = ["Z", "ZBack", "AR", "AG", "AB", "R", "G", "B"];
        let channels = names
            .iter()
            .zip(cols)
            .map(|(n, c)| Channel::float(*n, c))
            .collect();
        DeepImage::new(Window::new(0, 0, 0, 0), &[n as u32], channels).unwrap()
    }

    #[test]
    fn running_sums_agree_with_the_piecewise_log_merge() {
        for (n, seed) in [(1, 1), (2, 2), (7, 3), (40, 4), (200, 5)] {
            let a = crowd(n, seed);
            let h = crowd(n / 2 + 1, seed + 100);
            let inputs = [(&a, Part::Element), (&h, Part::Holdout)];
            let fast = Sweep::new(&inputs, &Options::default()).unwrap();
            let mut slow = Sweep::new(&inputs, &Options::default()).unwrap();
            slow.media_spans = false;
            let run = |s: &Sweep| {
                let mut out = Vec::new();
                s.pixel(0, 0, &mut Scratch::default(), |g, front| {
                    out.push((
                        g.z,
                        g.zback,
                        g.visible[1] * front[1],
                        g.colour[0] * front[1],
                    ));
                });
                out
            };
            let (f, p) = (run(&fast), run(&slow));
            assert_eq!(f.len(), p.len());
            for (a, b) in f.iter().zip(&p) {
                assert_eq!((a.0, a.1), (b.0, b.1));
                // Both are f64 evaluations of the same closed form, summed in other orders.
                assert!((a.2 - b.2).abs() <= 1e-12, "{n}: {a:?} {b:?}");
                assert!((a.3 - b.3).abs() <= 1e-12, "{n}: {a:?} {b:?}");
            }
        }
    }
}
