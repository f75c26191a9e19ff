//! Evaluating an event of the walk: its members' alphas (a span's pieces of their volumes),
//! their weights by the coincidence policy (the mixed weights where their models differ) and
//! what the event adds, as a [`Group`]; a point alone, and an exponential span from the
//! running sums, without the general evaluation's buffers.

use super::gather::{Key, Order};
use super::{Event, Scratch, Sweep};
use crate::channel::LANES;
use crate::math::{coincident, mixed, split};
use crate::options::{Coincidence, Model};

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

/// The current event's members, and room to evaluate them.
#[derive(Default)]
pub(super) struct Evaluation {
    /// Members of the current event (indices into the keys).
    pub members: Vec<usize>,
    pub alphas: Vec<f64>,
    pub scales: Vec<f64>,
    weights: Vec<f64>,
    coincident: coincident::Scratch,
    mixed: mixed::Scratch,
    /// Per member of the current event: true when its input is read linear.
    pub linear: Vec<bool>,
    colour: Vec<f64>,
    ids: Vec<u32>,
}

impl Sweep<'_> {
    /// Alphas, colour scales and weights of the current event's members, and what they add.
    pub(super) fn evaluate<'s>(&self, s: &'s mut Scratch, ev: Event) -> Group<'s> {
        if let (Event::Span(from, to), true) = (ev, self.media()) {
            return self.evaluate_media(s, from, to);
        }
        if let (Event::Points(z), 1) = (ev, s.event.members.len()) {
            return self.evaluate_point(s, z);
        }
        let lanes = self.plan.lanes;
        let ncol = self.plan.colour_names.len();
        let Scratch {
            order: Order { keys, .. },
            event:
                Evaluation {
                    members,
                    alphas,
                    scales,
                    weights,
                    coincident: cscratch,
                    mixed: mscratch,
                    linear,
                    colour,
                    ids,
                },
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
    pub(super) fn evaluate_point<'s>(&self, s: &'s mut Scratch, z: f32) -> Group<'s> {
        let key = s.order.keys[s.event.members[0]];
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
        s.event.colour.clear();
        s.event.colour.resize(self.plan.colour_names.len(), 0.0);
        s.event.ids.resize(self.plan.id_names.len(), 0);
        if !src.holdout {
            for (c, col) in s.event.colour.iter_mut().zip(&src.colours) {
                if let Some(col) = col {
                    *c += f64::from(col[key.sample]);
                }
            }
            let seen = src.lanes[0].at(key.sample);
            if seen > g.id_weight {
                g.id_weight = seen;
                for (d, c) in s.event.ids.iter_mut().zip(&src.ids) {
                    *d = c.map_or(0, |c| c[key.sample]);
                }
            }
        }
        g.colour = &s.event.colour[..];
        g.ids = &s.event.ids[..];
        g
    }

    /// An exponential span from the running sums: O(1) in the number of open volumes.
    fn evaluate_media<'s>(&self, s: &'s mut Scratch, from: f32, to: f32) -> Group<'s> {
        let ncol = self.plan.colour_names.len();
        s.event.colour.clear();
        s.event.colour.resize(ncol, 0.0);
        let width = f64::from(to) - f64::from(from);
        let m = s.open.media.span(
            self.plan.lanes,
            width,
            &self.plan.colour_lanes,
            &mut s.event.colour,
        );
        self.span_ids(s);
        Group {
            z: from,
            zback: to,
            alpha: m.alpha,
            trans: m.trans,
            visible: m.visible,
            colour: &s.event.colour[..],
            ids: &s.event.ids[..],
            id_weight: m.visible[0],
            elements: s.open.elements > 0,
        }
    }

    /// The ids of an exponential span: those of the first open element (volumes rarely carry
    /// ids), in `s.event.ids`.
    pub(super) fn span_ids<'s>(&self, s: &'s mut Scratch) -> &'s [u32] {
        s.event.ids.clear();
        s.event.ids.resize(self.plan.id_names.len(), 0);
        let first = if self.plan.id_names.is_empty() {
            None
        } else {
            s.open
                .list
                .iter()
                .copied()
                .find(|&k| self.is_element(&s.order.keys[k]))
        };
        if let Some(k) = first {
            let key = s.order.keys[k];
            let src = &self.sources[key.input as usize];
            for (d, c) in s.event.ids.iter_mut().zip(&src.ids) {
                *d = c.map_or(0, |c| c[key.sample]);
            }
        }
        &s.event.ids
    }

    /// Alpha and colour scale of the piece [`from`, `to`] of volume `key` in lane `l`.
    pub(super) fn piece(&self, key: &Key, l: usize, from: f32, to: f32) -> (f64, f64) {
        let src = &self.sources[key.input as usize];
        let a = src.lanes[l].at(key.sample);
        let len = f64::from(key.zb) - f64::from(key.z);
        let width = f64::from(to) - f64::from(from);
        let p = split::piece_alpha(src.model, a, len, f64::from(from) - f64::from(key.z), width);
        (p, split::colour_scale(a, p, len, width))
    }
}
