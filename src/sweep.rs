//! The one engine behind every operation (see the architecture note): per pixel, gather the
//! samples of every input, sort them front to back, and walk the groups of coincident samples
//! keeping the transmittance in front. Consumers (flat and deep outputs) see each group's
//! combined alpha, transmittance, and what its elements add; holdouts only attenuate.

use crate::channel::LANES;
use crate::error::Result;
use crate::image::DeepImage;
use crate::math::{coincident, split};
use crate::options::{Coincidence, Model, Options};
use crate::plan::{LaneSource, Part, Plan};
use crate::window::Window;
use std::cmp::Ordering;

/// One input, resolved to slices for the inner loop.
struct Source<'a> {
    window: Window,
    offsets: &'a [usize],
    z: &'a [f32],
    zback: Option<&'a [f32]>,
    lanes: [Lane<'a>; LANES],
    colours: Vec<Option<&'a [f32]>>,
    ids: Vec<Option<&'a [u32]>>,
    holdout: bool,
}

#[derive(Clone, Copy)]
enum Lane<'a> {
    One(&'a [f32]),
    Mean([&'a [f32]; 3]),
}

impl Lane<'_> {
    #[inline]
    fn at(&self, i: usize) -> f64 {
        match self {
            Lane::One(a) => f64::from(a[i]),
            Lane::Mean([r, g, b]) => (f64::from(r[i]) + f64::from(g[i]) + f64::from(b[i])) / 3.0,
        }
    }
}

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
    /// Volumes by back depth: (ZBack, index into `keys`).
    ends: Vec<(f32, usize)>,
    /// Indices into `keys` of the volumes open at the current depth.
    open: Vec<usize>,
    /// Members of the current event (indices into `keys`).
    members: Vec<usize>,
    alphas: Vec<f64>,
    scales: Vec<f64>,
    weights: Vec<f64>,
    coincident: coincident::Scratch,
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
    model: Model,
}

impl<'a> Sweep<'a> {
    /// Resolves `inputs` against their plan.
    pub fn new(inputs: &[(&'a DeepImage, Part)], options: &Options) -> Result<Self> {
        let plan = Plan::new(inputs)?;
        let sources = inputs
            .iter()
            .zip(&plan.inputs)
            .map(|((img, part), ip)| {
                let lane = |s: &LaneSource| match *s {
                    LaneSource::Channel(c) => Lane::One(img.float_at(c)),
                    LaneSource::Mean([r, g, b]) => {
                        Lane::Mean([img.float_at(r), img.float_at(g), img.float_at(b)])
                    }
                };
                Source {
                    window: img.window(),
                    offsets: img.offsets(),
                    z: img.float_at(img.layout().z),
                    zback: img.layout().zback.map(|c| img.float_at(c)),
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
                }
            })
            .collect();
        Ok(Sweep {
            sources,
            plan,
            policy: options.coincidence.resolve(options.model),
            model: options.model,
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
                        zb: src.zback.map_or(z, |zb| zb[sample]),
                        input,
                        sample,
                    }
                }));
            }
        }
        if !keys.is_sorted_by(|a, b| order(a, b) != Ordering::Greater) {
            keys.sort_unstable_by(order);
        }
        let ends = &mut scratch.ends;
        ends.clear();
        ends.extend(
            keys.iter()
                .enumerate()
                .filter(|(_, k)| k.is_volume())
                .map(|(i, k)| (k.zb, i)),
        );
        if !ends.is_sorted_by(|a, b| a.0 <= b.0) {
            ends.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        }
    }

    /// Walks the gathered samples front to back, calling `event(scratch, event)` with
    /// `scratch.members` holding the event's members: every group of coincident points, and
    /// every span between consecutive breakpoints across which volumes are open (their pieces).
    fn walk(&self, scratch: &mut Scratch, mut event: impl FnMut(&mut Scratch, Event)) {
        scratch.open.clear();
        let n = scratch.keys.len();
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
            if !scratch.open.is_empty() && next > at {
                scratch.members.clear();
                let Scratch { open, members, .. } = &mut *scratch;
                members.extend_from_slice(open);
                event(scratch, Event::Span(at, next));
            }
            at = next;
            while e < scratch.ends.len() && scratch.ends[e].0 == at {
                let k = scratch.ends[e].1;
                if let Some(p) = scratch.open.iter().position(|&o| o == k) {
                    scratch.open.swap_remove(p);
                }
                e += 1;
            }
            scratch.members.clear();
            let mut j = i;
            while j < n && scratch.keys[j].z == at {
                if scratch.keys[j].is_volume() {
                    scratch.open.push(j);
                } else {
                    scratch.members.push(j);
                }
                j += 1;
            }
            i = j;
            if !scratch.members.is_empty() {
                event(scratch, Event::Points(at));
            }
        }
    }

    /// The number of events of pixel (`x`, `y`) that hold an element: the sample count of a
    /// deep output.
    pub fn count(&self, x: i32, y: i32, scratch: &mut Scratch) -> usize {
        self.gather(x, y, scratch);
        let mut n = 0;
        self.walk(scratch, |s, _| {
            n += usize::from(
                s.members
                    .iter()
                    .any(|&m| !self.sources[s.keys[m].input as usize].holdout),
            );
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
        self.gather(x, y, scratch);
        let mut front = [1.0f64; LANES];
        let lanes = self.plan.lanes;
        self.walk(scratch, |s, ev| {
            let g = self.evaluate(s, ev);
            visit(&g, &front);
            for (f, t) in front.iter_mut().zip(&g.trans).take(lanes) {
                *f *= t;
            }
        });
    }

    /// Alphas, colour scales and weights of the current event's members, and what they add.
    fn evaluate<'s>(&self, s: &'s mut Scratch, ev: Event) -> Group<'s> {
        let lanes = self.plan.lanes;
        let ncol = self.plan.colour_names.len();
        let Scratch {
            keys,
            members,
            alphas,
            scales,
            weights,
            coincident: cscratch,
            colour,
            ids,
            ..
        } = s;
        colour.clear();
        colour.resize(ncol, 0.0);
        ids.resize(self.plan.id_names.len(), 0);
        let n = members.len();
        let (z, zback, policy) = match ev {
            Event::Points(z) => (z, z, self.policy),
            Event::Span(a, b) => (
                a,
                b,
                match self.model {
                    Model::Exponential => Coincidence::Log,
                    Model::Linear => Coincidence::Midpoint,
                },
            ),
        };
        alphas.clear();
        scales.clear();
        for l in 0..lanes {
            for &m in members.iter() {
                let k = &keys[m];
                let a = self.sources[k.input as usize].lanes[l].at(k.sample);
                match ev {
                    Event::Points(_) => {
                        alphas.push(a);
                        scales.push(1.0);
                    }
                    Event::Span(from, to) => {
                        let len = f64::from(k.zb) - f64::from(k.z);
                        let offset = f64::from(from) - f64::from(k.z);
                        let width = f64::from(to) - f64::from(from);
                        let p = split::piece_alpha(self.model, a, len, offset, width);
                        alphas.push(p);
                        scales.push(split::colour_scale(a, p, len, width));
                    }
                }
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
            let (a, t) = coincident::weights(policy, &alphas[r.clone()], &mut weights[r], cscratch);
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
}
