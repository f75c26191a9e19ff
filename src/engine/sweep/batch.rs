//! Exponential walks in batches. The walk records every event, reading the media's sums
//! where each span starts (`Media::state`); then every span's exponential is taken in one
//! tight loop, where they do not wait on one another as they would between the walk's steps;
//! then the events are handed over in order. The formulas are the one-pass walk's, applied to
//! the same values, so the results are its results bit for bit (tested below).

use super::{Event, Group, Scratch, Sweep};
use crate::channel::LANES;
use crate::engine::media::{span_of, LaneState, MediaSpan};

/// One event of a pixel: its bounds and flags, its lanes (a span's media state until it is
/// finished), and where its colours and ids start in [`Steps`].
#[derive(Clone, Copy)]
struct Step {
    z: f32,
    zback: f32,
    span: bool,
    elements: bool,
    id_weight: f64,
    state: [LaneState; LANES],
    values: MediaSpan,
}

/// The events of one pixel.
#[derive(Default)]
pub(crate) struct Steps {
    steps: Vec<Step>,
    /// Per event × colour: a span's colour state, then its colour.
    colour: Vec<f64>,
    ids: Vec<u32>,
}

impl Sweep<'_> {
    /// The walk of the gathered pixel under the exponential model, in batches (see the module
    /// notes), calling `visit(group, transmittance in front)` for every event in order.
    pub(super) fn walk_batched(
        &self,
        scratch: &mut Scratch,
        visit: &mut impl FnMut(&Group, &[f64; LANES]),
    ) {
        let (lanes, ncol) = (self.plan.lanes, self.plan.colour_names.len());
        let nid = self.plan.id_names.len();
        let mut steps = std::mem::take(&mut scratch.steps);
        steps.steps.clear();
        steps.colour.clear();
        steps.ids.clear();
        self.walk(scratch, |s, ev| {
            let step = match ev {
                Event::Points(_) => {
                    let g = self.evaluate(s, ev);
                    steps.colour.extend_from_slice(g.colour);
                    steps.ids.extend_from_slice(g.ids);
                    Step {
                        z: g.z,
                        zback: g.zback,
                        span: false,
                        elements: g.elements,
                        id_weight: g.id_weight,
                        state: [LaneState::default(); LANES],
                        values: MediaSpan {
                            alpha: g.alpha,
                            trans: g.trans,
                            visible: g.visible,
                        },
                    }
                }
                Event::Span(from, to) => {
                    let mut state = [LaneState::default(); LANES];
                    let c = steps.colour.len();
                    steps.colour.resize(c + ncol, 0.0);
                    s.open.media.state(
                        &mut state[..lanes],
                        &self.plan.colour_lanes,
                        &mut steps.colour[c..],
                    );
                    if nid > 0 {
                        let ids = self.span_ids(s);
                        steps.ids.extend_from_slice(ids);
                    }
                    Step {
                        z: from,
                        zback: to,
                        span: true,
                        elements: s.open.elements > 0,
                        id_weight: 0.0,
                        state,
                        values: MediaSpan::default(),
                    }
                }
            };
            steps.steps.push(step);
        });
        // The spans' exponentials, independent of one another.
        let Steps {
            steps: events,
            colour,
            ids,
        } = &mut steps;
        for (e, step) in events.iter_mut().enumerate() {
            if step.span {
                let width = f64::from(step.zback) - f64::from(step.z);
                let colour = &mut colour[e * ncol..(e + 1) * ncol];
                step.values = span_of(&step.state[..lanes], width, &self.plan.colour_lanes, colour);
                step.id_weight = step.values.visible[0];
            }
        }
        let mut front = [1.0f64; LANES];
        for (e, step) in events.iter().enumerate() {
            let g = Group {
                z: step.z,
                zback: step.zback,
                alpha: step.values.alpha,
                trans: step.values.trans,
                visible: step.values.visible,
                colour: &colour[e * ncol..(e + 1) * ncol],
                ids: &ids[e * nid..(e + 1) * nid],
                id_weight: step.id_weight,
                elements: step.elements,
            };
            visit(&g, &front);
            for (f, t) in front.iter_mut().zip(&g.trans).take(lanes) {
                *f *= t;
            }
        }
        scratch.steps = steps;
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Scratch, Sweep};
    use crate::engine::plan::Part;
    use crate::engine::Route;
    use crate::image::DeepImage;
    use crate::options::Options;
    use crate::test_images::{varied, Channels};
    use crate::window::Window;

    /// Every value every event hands a consumer, in order, for every pixel.
    fn events(sweep: &Sweep) -> Vec<u64> {
        let mut out = Vec::new();
        let w = sweep.plan.window;
        let mut s = Scratch::default();
        for y in w.y_min..=w.y_max {
            for x in w.x_min..=w.x_max {
                sweep.pixel(x, y, &mut s, |g, front| {
                    super::super::event_bits(g, front, &mut out);
                });
            }
        }
        out
    }

    #[test]
    fn batches_are_the_one_pass_walk_bit_for_bit() {
        let w = Window::new(0, 0, 15, 11);
        let a = varied(31, w, Channels::VOLUMES, true);
        let b = varied(32, w, Channels::COLOURED, true);
        let c = varied(33, w, Channels::VOLUMES, true);
        let (e, h) = (Part::Element, Part::Holdout);
        let cases: [&[(&DeepImage, Part)]; 3] = [
            &[(&a, e)],
            &[(&a, e), (&b, e)],
            &[(&a, e), (&b, h), (&c, e)],
        ];
        for inputs in cases {
            for tolerance in [None, Some(1e-4)] {
                let options = Options::default();
                let mut one = Sweep::routed(inputs, &options, Route::OnePass).unwrap();
                let mut batched = Sweep::new(inputs, &options).unwrap();
                if let Some(t) = tolerance {
                    one.bound_spans(t);
                    batched.bound_spans(t);
                }
                let (o, b) = (events(&one), events(&batched));
                assert!(o.len() > 1000, "{} values", o.len());
                assert!(o == b, "{} inputs, tolerance {tolerance:?}", inputs.len());
            }
        }
    }
}
