//! The one engine behind every operation: per pixel, gather the samples of every input, sort
//! them front to back, and walk the groups of coincident samples keeping the transmittance in
//! front. Consumers (flat and deep outputs) see each group's combined alpha, transmittance, and
//! what its elements add; holdouts only attenuate.
//!
//! Here: the engine bound to its inputs, and a pixel's walk from start to end. Its stages, a
//! file each: gathering and ordering the samples (`gather`), the walk over the breakpoints
//! (`walk`), the evaluation of each event (`evaluate`), and for deep outputs the spans'
//! bounds and subdivision (`bound`; `mixed_bound` where models mix). Its fast paths, each
//! proven equal to it: exponential walks in batches (`batch`) and the lean walk of overlapping
//! exponential volumes (`media_walk`).

mod batch;
mod bound;
mod evaluate;
mod gather;
mod media_walk;
mod mixed_bound;
mod walk;

pub(crate) use evaluate::Group;

use super::plan::{LaneSource, Part, Plan};
use super::route::Route;
use super::source::{Lane, Source};
use crate::channel::LANES;
use crate::error::Result;
use crate::image::DeepImage;
use crate::options::{Coincidence, Model, Options};
use bound::Bound;
use evaluate::Evaluation;
use gather::{Key, Order};
use walk::{Event, Open};

/// Per-thread working memory, a part per stage of the walk; reused from pixel to pixel so the
/// sweep allocates nothing once warm.
#[derive(Default)]
pub(crate) struct Scratch {
    /// The pixel's samples in front-to-back order (see `gather`).
    order: Order,
    /// The volumes open at the walk's position (see `walk`).
    open: Open,
    /// The current event's members and what they add (see `evaluate`).
    event: Evaluation,
    /// Deep outputs' bounds on their spans (see `bound`).
    bound: Bound,
    /// The events of a batched walk.
    steps: batch::Steps,
    /// The lean exponential walk's memory.
    media_walk: media_walk::Scratch,
}

impl Scratch {
    /// The largest interior-error bound of the spans walked with this memory so far (deep
    /// outputs).
    pub fn bound(&self) -> f64 {
        self.bound.worst
    }

    /// Forgets the spans' bound (see [`Scratch::bound`]), to bound the next pixels alone.
    pub fn reset_bound(&mut self) {
        self.bound.worst = 0.0;
    }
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
    /// Which of the walk's fast paths it takes: running sums, batches, the lean exponential
    /// walk (see [`Route`]).
    route: Route,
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
        !self.mixed && self.model == Model::Exponential && self.route.running_sums()
    }

    /// Makes the walk bound (and to `tolerance`, when positive, subdivide) the spans of a
    /// deep output.
    pub fn bound_spans(&mut self, tolerance: f64) {
        self.subdivide = Some(tolerance);
    }

    /// Resolves `inputs` against their plan, for every fast path of the walk.
    pub fn new(inputs: &[(&'a DeepImage, Part)], options: &Options) -> Result<Self> {
        Self::routed(inputs, options, Route::Auto)
    }

    /// Resolves `inputs` against their plan, for the paths of `route`.
    pub fn routed(
        inputs: &[(&'a DeepImage, Part)],
        options: &Options,
        route: Route,
    ) -> Result<Self> {
        Self::planned(Plan::new(inputs)?, inputs, options, route)
    }

    /// As [`Sweep::routed`] for a flat result, whose ids leave out the subpixel masks and
    /// flags (they qualify samples, not what a flat pixel shows).
    pub fn routed_flat(
        inputs: &[(&'a DeepImage, Part)],
        options: &Options,
        route: Route,
    ) -> Result<Self> {
        Self::routed_flat_ordered(inputs, options, route, &[])
    }

    /// [`Sweep::routed_flat`] with the colours `first` names first, in its order (see
    /// [`Plan::colours_first`]).
    pub fn routed_flat_ordered(
        inputs: &[(&'a DeepImage, Part)],
        options: &Options,
        route: Route,
        first: &[&str],
    ) -> Result<Self> {
        let mut plan = Plan::new(inputs)?;
        plan.drop_ids(crate::subpixel::is_meta_channel);
        plan.colours_first(first);
        Self::planned(plan, inputs, options, route)
    }

    fn planned(
        plan: Plan,
        inputs: &[(&'a DeepImage, Part)],
        options: &Options,
        route: Route,
    ) -> Result<Self> {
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
            route,
            subdivide: None,
        })
    }

    fn is_element(&self, key: &Key) -> bool {
        !self.sources[key.input as usize].holdout
    }

    /// The number of events of pixel (`x`, `y`) that hold an element: the sample count of a
    /// deep output.
    pub fn count(&self, x: i32, y: i32, scratch: &mut Scratch) -> usize {
        self.gather(x, y, scratch);
        let mut n = 0;
        self.walk(scratch, |s, ev| {
            let element = match ev {
                Event::Span(..) => s.open.elements > 0,
                Event::Points(_) => s
                    .event
                    .members
                    .iter()
                    .any(|&m| self.is_element(&s.order.keys[m])),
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
            for k in 0..scratch.order.keys.len() {
                scratch.event.members.clear();
                scratch.event.members.push(k);
                let key = scratch.order.keys[k];
                let mut g = self.evaluate_point(scratch, key.z);
                g.zback = key.zb;
                visit(&g, &front);
                for (f, t) in front.iter_mut().zip(&g.trans).take(lanes) {
                    *f *= t;
                }
            }
            return;
        }
        if self.media() && self.route.batches() {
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
    /// volume) finite volumes that overlap nothing. A lone volume's span then adds exactly its
    /// own alpha and colour, which the point evaluation gives without the round trip through
    /// its density.
    fn is_layered(&self, s: &Scratch) -> bool {
        let keys = &s.order.keys;
        if s.order.ends.is_empty() {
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
            let slow = Sweep::routed(&inputs, &Options::default(), Route::Pieces).unwrap();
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
