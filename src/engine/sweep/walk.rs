//! The walk of a gathered pixel: front to back over its breakpoints (every depth and back
//! depth), opening and closing volumes, handing each group of coincident points and each span
//! across which volumes are open to evaluation; the running sums of the open exponential
//! volumes are kept as they open and close.

use super::{Scratch, Sweep};
use crate::channel::LANES;
use crate::engine::media::{layer_terms, Media};

/// What the walk hands to evaluation: a group of points at one depth, or a span between two
/// breakpoints with the volumes open across it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Event {
    Points(f32),
    Span(f32, f32),
}

/// The volumes open at the walk's position.
#[derive(Default)]
pub(super) struct Open {
    /// Indices into the keys of the volumes open at the current depth.
    pub list: Vec<usize>,
    /// Position in `list` of each key (for O(1) removal).
    slot: Vec<usize>,
    /// Open volumes, and those of them that are elements.
    pub count: usize,
    pub elements: usize,
    /// Running sums of the open exponential volumes.
    pub media: Media,
    /// The media terms of every open volume, by key index (see [`layer_terms`]).
    terms: Vec<f64>,
}

impl Sweep<'_> {
    /// Walks the gathered samples front to back, calling `event(scratch, event)` with
    /// `scratch.event.members` holding the event's members: every group of coincident points, and
    /// every span between consecutive breakpoints across which volumes are open (their pieces).
    pub(super) fn walk(&self, scratch: &mut Scratch, mut event: impl FnMut(&mut Scratch, Event)) {
        let n = scratch.order.keys.len();
        scratch.open.list.clear();
        scratch.open.count = 0;
        scratch.open.elements = 0;
        if self.open_lists() {
            scratch.open.slot.clear();
            scratch.open.slot.resize(n, usize::MAX);
        }
        let exponential = self.media();
        if exponential {
            scratch
                .open
                .media
                .reset(self.plan.colour_names.len(), self.plan.holdouts);
            let stride = self.plan.lanes + self.plan.colour_names.len();
            if scratch.open.terms.len() < n * stride {
                scratch.open.terms.resize(n * stride, 0.0);
            }
        }
        let tracks_front = self.mixed && self.subdivide.is_some();
        scratch.bound.front = [1.0; LANES];
        let (mut i, mut e) = (0, 0);
        let mut at = f32::NEG_INFINITY;
        while i < n || e < scratch.order.ends.len() {
            let next_start = scratch.order.keys.get(i).map_or(f32::INFINITY, |k| k.z);
            let next_end = scratch.order.ends.get(e).map_or(f32::INFINITY, |k| k.0);
            let next = if i < n && (e >= scratch.order.ends.len() || next_start <= next_end) {
                next_start
            } else {
                next_end
            };
            if scratch.open.count > 0 && next > at {
                // Exponential spans are evaluated from the running sums; linear spans need
                // every open piece.
                scratch.event.members.clear();
                if !exponential {
                    let Scratch { open, event, .. } = &mut *scratch;
                    event.members.extend_from_slice(&open.list);
                }
                self.span_events(scratch, at, next, &mut event);
            }
            at = next;
            while e < scratch.order.ends.len() && scratch.order.ends[e].0 == at {
                let k = scratch.order.ends[e].1;
                self.close(scratch, k, exponential);
                e += 1;
            }
            scratch.event.members.clear();
            let mut j = i;
            while j < n && scratch.order.keys[j].z == at {
                if scratch.order.keys[j].is_volume() {
                    self.open(scratch, j, exponential);
                } else {
                    scratch.event.members.push(j);
                }
                j += 1;
            }
            i = j;
            if !scratch.event.members.is_empty() {
                event(scratch, Event::Points(at));
                if tracks_front {
                    for &m in &scratch.event.members {
                        let k = scratch.order.keys[m];
                        let src = &self.sources[k.input as usize];
                        for l in 0..self.plan.lanes {
                            scratch.bound.front[l] *= 1.0 - src.lanes[l].at(k.sample);
                        }
                    }
                }
            }
        }
    }

    fn open(&self, s: &mut Scratch, k: usize, exponential: bool) {
        if self.open_lists() {
            s.open.slot[k] = s.open.list.len();
            s.open.list.push(k);
        }
        s.open.count += 1;
        s.open.elements += usize::from(self.is_element(&s.order.keys[k]));
        if exponential {
            self.update_media(s, k, 1.0);
        }
    }

    fn close(&self, s: &mut Scratch, k: usize, exponential: bool) {
        if self.open_lists() {
            let p = s.open.slot[k];
            s.open.list.swap_remove(p);
            if let Some(&moved) = s.open.list.get(p) {
                s.open.slot[moved] = p;
            }
            s.open.slot[k] = usize::MAX;
        }
        s.open.count -= 1;
        s.open.elements -= usize::from(self.is_element(&s.order.keys[k]));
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
        let key = s.order.keys[k];
        let src = &self.sources[key.input as usize];
        let lanes = self.plan.lanes;
        let stride = lanes + src.colours.len();
        let terms = &mut s.open.terms[k * stride..(k + 1) * stride];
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
        s.open
            .media
            .apply(terms, lanes, !src.holdout, &self.plan.colour_lanes, sign);
    }
}
