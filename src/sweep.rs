//! The one engine behind every operation (see the architecture note): per pixel, gather the
//! samples of every input, sort them front to back, and walk the groups of coincident samples
//! keeping the transmittance in front. Consumers (flat and deep outputs) see each group's
//! combined alpha, transmittance, and what its elements add; holdouts only attenuate.

use crate::channel::LANES;
use crate::error::{Error, Result};
use crate::image::DeepImage;
use crate::math::coincident;
use crate::options::{Coincidence, Options};
use crate::plan::{LaneSource, Part, Plan};
use crate::window::Window;
use std::cmp::Ordering;

/// One input, resolved to slices for the inner loop.
struct Source<'a> {
    window: Window,
    offsets: &'a [usize],
    z: &'a [f32],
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
#[derive(Clone, Copy, Debug)]
struct Key {
    z: f32,
    input: u32,
    sample: usize,
}

#[inline]
fn order(a: &Key, b: &Key) -> Ordering {
    a.z.total_cmp(&b.z)
        .then(a.input.cmp(&b.input))
        .then(a.sample.cmp(&b.sample))
}

/// Per-thread working memory; reused from pixel to pixel so the sweep allocates nothing once
/// warm.
#[derive(Default)]
pub(crate) struct Scratch {
    keys: Vec<Key>,
    alphas: Vec<f64>,
    weights: Vec<f64>,
    coincident: coincident::Scratch,
    colour: Vec<f64>,
    ids: Vec<u32>,
}

/// What one group of coincident samples does to the pixel, relative to the transmittance in
/// front of it.
pub(crate) struct Group<'s> {
    pub z: f32,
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
}

impl<'a> Sweep<'a> {
    /// Resolves `inputs` against their plan. Volumes are refused until the volume models land.
    pub fn new(inputs: &[(&'a DeepImage, Part)], options: &Options) -> Result<Self> {
        if inputs.iter().any(|(i, _)| i.has_volumes()) {
            return Err(Error::unsupported(
                "volume samples (ZBack > Z) are not supported by this operation yet",
            ));
        }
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
        })
    }

    /// Fills `scratch.keys` with the samples of pixel (`x`, `y`) in front-to-back order.
    fn gather(&self, x: i32, y: i32, scratch: &mut Scratch) {
        let keys = &mut scratch.keys;
        keys.clear();
        for (k, src) in self.sources.iter().enumerate() {
            if let Some(p) = src.window.index(x, y) {
                let input = k as u32;
                keys.extend((src.offsets[p]..src.offsets[p + 1]).map(|sample| Key {
                    z: src.z[sample],
                    input,
                    sample,
                }));
            }
        }
        if !keys.is_sorted_by(|a, b| order(a, b) != Ordering::Greater) {
            keys.sort_unstable_by(order);
        }
    }

    /// The number of groups of pixel (`x`, `y`) that hold an element: the sample count of a
    /// deep output.
    pub fn count(&self, x: i32, y: i32, scratch: &mut Scratch) -> usize {
        self.gather(x, y, scratch);
        let keys = &scratch.keys;
        let mut n = 0;
        let mut i = 0;
        while i < keys.len() {
            let mut element = false;
            let mut j = i;
            while j < keys.len() && keys[j].z == keys[i].z {
                element |= !self.sources[keys[j].input as usize].holdout;
                j += 1;
            }
            n += usize::from(element);
            i = j;
        }
        n
    }

    /// Walks pixel (`x`, `y`) front to back, calling `visit(group, transmittance in front)`.
    pub fn pixel(
        &self,
        x: i32,
        y: i32,
        scratch: &mut Scratch,
        mut visit: impl FnMut(&Group, &[f64; LANES]),
    ) {
        self.gather(x, y, scratch);
        let lanes = self.plan.lanes;
        let ncol = self.plan.colour_names.len();
        let nid = self.plan.id_names.len();
        let Scratch {
            keys,
            alphas,
            weights,
            coincident: cscratch,
            colour,
            ids,
        } = scratch;
        colour.resize(ncol, 0.0);
        ids.resize(nid, 0);
        let mut front = [1.0f64; LANES];
        let mut i = 0;
        while i < keys.len() {
            let mut j = i + 1;
            while j < keys.len() && keys[j].z == keys[i].z {
                j += 1;
            }
            let members = &keys[i..j];
            let mut g = Group {
                z: members[0].z,
                alpha: [0.0; LANES],
                trans: [1.0; LANES],
                visible: [0.0; LANES],
                colour: &[],
                ids: &[],
                id_weight: -1.0,
                elements: false,
            };
            if let [key] = members {
                let src = &self.sources[key.input as usize];
                for l in 0..lanes {
                    let a = src.lanes[l].at(key.sample);
                    g.alpha[l] = a;
                    g.trans[l] = 1.0 - a;
                }
                if src.holdout {
                    colour.iter_mut().for_each(|c| *c = 0.0);
                } else {
                    g.elements = true;
                    g.visible = g.alpha;
                    g.id_weight = g.alpha[0];
                    for (c, s) in colour.iter_mut().zip(&src.colours) {
                        *c = s.map_or(0.0, |s| f64::from(s[key.sample]));
                    }
                    for (d, s) in ids.iter_mut().zip(&src.ids) {
                        *d = s.map_or(0, |s| s[key.sample]);
                    }
                }
            } else {
                let n = members.len();
                alphas.clear();
                for l in 0..lanes {
                    alphas.extend(
                        members
                            .iter()
                            .map(|k| self.sources[k.input as usize].lanes[l].at(k.sample)),
                    );
                }
                weights.resize(n * lanes, 0.0);
                for l in 0..lanes {
                    let r = l * n..(l + 1) * n;
                    let (a, t) = coincident::weights(
                        self.policy,
                        &alphas[r.clone()],
                        &mut weights[r],
                        cscratch,
                    );
                    g.alpha[l] = a;
                    g.trans[l] = t;
                }
                colour.iter_mut().for_each(|c| *c = 0.0);
                for (m, key) in members.iter().enumerate() {
                    let src = &self.sources[key.input as usize];
                    if src.holdout {
                        continue;
                    }
                    g.elements = true;
                    for l in 0..lanes {
                        g.visible[l] += weights[l * n + m] * alphas[l * n + m];
                    }
                    for (ch, (c, s)) in colour.iter_mut().zip(&src.colours).enumerate() {
                        if let Some(s) = s {
                            let lane = self.plan.colour_lanes[ch];
                            *c += weights[lane * n + m] * f64::from(s[key.sample]);
                        }
                    }
                    let seen = weights[m] * alphas[m];
                    if seen > g.id_weight {
                        g.id_weight = seen;
                        for (d, s) in ids.iter_mut().zip(&src.ids) {
                            *d = s.map_or(0, |s| s[key.sample]);
                        }
                    }
                }
            }
            g.colour = &colour[..];
            g.ids = &ids[..];
            visit(&g, &front);
            for (f, t) in front.iter_mut().zip(&g.trans).take(lanes) {
                *f *= t;
            }
            i = j;
        }
    }
}
