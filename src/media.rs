//! Running sums over the open exponential volumes of a pixel: total optical density per alpha
//! lane (all layers, and elements only) and emitted colour per channel. Opening or closing a
//! volume is O(1), so a span costs O(1) however many volumes overlap.
//! Sums are compensated so removals do not leave drift behind; they restart at exactly zero
//! whenever nothing is open.

use crate::channel::LANES;
use crate::math::split;
use crate::math::sum::Sum;

/// The open media of one pixel.
#[derive(Default, Debug)]
pub(crate) struct Media {
    density: [Sum; LANES],
    /// Kept only when holdouts may open (else it is `density`, term for term).
    element_density: [Sum; LANES],
    holdouts: bool,
    /// Open layers that are opaque (α = 1, infinite density) per lane, all and elements.
    opaque: [i64; LANES],
    opaque_elements: [i64; LANES],
    /// Per colour channel: `Σ c · emission` over open finite elements, and `Σ c` over open
    /// opaque elements of the channel's lane.
    emission: Vec<Sum>,
    opaque_colour: Vec<Sum>,
    open: usize,
}

/// A layer's part in the sums, computed once when it opens and reused when it closes, into
/// `out` (`alphas.len() + colours` entries): per lane its density (infinite when opaque), then
/// per colour channel its premultiplied colour times its emission (its plain colour when the
/// channel's lane is opaque). `colour(ch)` is the layer's colour of output channel `ch`,
/// `lanes_of` the lane of each.
#[inline]
pub(crate) fn layer_terms(
    alphas: &[f64],
    len: f64,
    colour: impl Fn(usize) -> f64,
    lanes_of: &[usize],
    out: &mut [f64],
) {
    let (density, emitted) = out.split_at_mut(alphas.len());
    for (d, &a) in density.iter_mut().zip(alphas) {
        *d = if a >= 1.0 {
            f64::INFINITY
        } else {
            split::density(a, len)
        };
    }
    for (ch, (e, &l)) in emitted.iter_mut().zip(lanes_of).enumerate() {
        let (a, d, c) = (alphas[l], density[l], colour(ch));
        *e = if a >= 1.0 {
            c
        } else {
            c * split::emission_of_density(a, d, len)
        };
    }
}

/// What the open media do across a span, relative to the transmittance in front of it.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct MediaSpan {
    pub alpha: [f64; LANES],
    pub trans: [f64; LANES],
    pub visible: [f64; LANES],
}

impl Media {
    /// Forgets everything (a new pixel), sized for `colours` channels; `holdouts` when
    /// holdout layers may open.
    pub fn reset(&mut self, colours: usize, holdouts: bool) {
        self.holdouts = holdouts;
        self.density = Default::default();
        self.element_density = Default::default();
        self.opaque = [0; LANES];
        self.opaque_elements = [0; LANES];
        self.open = 0;
        for v in [&mut self.emission, &mut self.opaque_colour] {
            v.clear();
            v.resize(colours, Sum::default());
        }
    }

    /// Adds (`sign` = 1) or removes (`sign` = -1) a layer by its [`Layer::terms`] over
    /// `lanes` lanes.
    pub fn apply(
        &mut self,
        terms: &[f64],
        lanes: usize,
        element: bool,
        lanes_of: &[usize],
        sign: f64,
    ) {
        let (density, emitted) = terms.split_at(lanes);
        for (l, &d) in density.iter().enumerate() {
            if d == f64::INFINITY {
                self.opaque[l] += sign as i64;
                if element {
                    self.opaque_elements[l] += sign as i64;
                }
            } else {
                self.density[l].add(sign * d);
                if element && self.holdouts {
                    self.element_density[l].add(sign * d);
                }
            }
        }
        if element {
            let sums = self.emission.iter_mut().zip(self.opaque_colour.iter_mut());
            for ((&e, &l), (emission, opaque)) in emitted.iter().zip(lanes_of).zip(sums) {
                if density[l] == f64::INFINITY {
                    opaque.add(sign * e);
                } else {
                    emission.add(sign * e);
                }
            }
        }
        if sign > 0.0 {
            self.open += 1;
        } else {
            self.open -= 1;
            if self.open == 0 {
                let n = self.emission.len();
                self.reset(n, self.holdouts);
            }
        }
    }

    /// A bound on how far a re-expressed (cutout) exponential span of width `width` can be,
    /// inside, from the true cut functions: both are exponential rises with optical depth at
    /// most `U` through the same end values `G`; each deviates from the straight line between
    /// them by at most `G·min(1, U²/(8(1 - e^-U)))` (the `h²/8·max|f''|` interpolation bound).
    /// Opaque media make both a step at the front: exact.
    pub fn cut_bound(&self, lanes: usize, width: f64, lanes_of: &[usize]) -> f64 {
        let mut worst = 0.0f64;
        let shape = |u: f64| {
            if u <= 0.0 {
                0.0
            } else {
                (u * u / (8.0 * -(-u).exp_m1())).min(1.0)
            }
        };
        for l in 0..lanes {
            if self.opaque[l] > 0 {
                continue;
            }
            let u = self.density[l].value().max(0.0) * width;
            worst = worst.max(2.0 * -(-u).exp_m1() * shape(u));
        }
        for (ch, e) in self.emission.iter().enumerate() {
            let l = lanes_of[ch];
            if self.opaque[l] > 0 {
                continue;
            }
            let u = self.density[l].value().max(0.0) * width;
            worst = worst.max(2.0 * (e.value() * width).abs() * shape(u));
        }
        worst
    }

    /// The span of width `width` for `lanes` lanes; colours go to `colour`.
    pub fn span(
        &self,
        lanes: usize,
        width: f64,
        lanes_of: &[usize],
        colour: &mut [f64],
    ) -> MediaSpan {
        let mut state = [LaneState::default(); LANES];
        self.state(&mut state[..lanes], lanes_of, colour);
        span_of(&state[..lanes], width, lanes_of, colour)
    }

    /// What a span needs of the sums, read where the walk reaches it: per lane into `lanes`
    /// and per colour channel into `colour` (its emission, or its share of the opaque
    /// colour), so that the span's exponentials can be taken later (see [`span_of`]).
    pub fn state(&self, lanes: &mut [LaneState], lanes_of: &[usize], colour: &mut [f64]) {
        for (l, st) in lanes.iter_mut().enumerate() {
            *st = if self.opaque[l] > 0 {
                LaneState {
                    opaque: true,
                    total: 0.0,
                    share: self.opaque_elements[l] as f64 / self.opaque[l] as f64,
                }
            } else {
                let total = self.density[l].value().max(0.0);
                let share = if !self.holdouts {
                    1.0
                } else if total > 0.0 {
                    (self.element_density[l].value().max(0.0) / total).min(1.0)
                } else {
                    0.0
                };
                LaneState {
                    opaque: false,
                    total,
                    share,
                }
            };
        }
        for (ch, c) in colour.iter_mut().enumerate() {
            let l = lanes_of[ch];
            *c = if self.opaque[l] > 0 {
                self.opaque_colour[ch].value() / self.opaque[l] as f64
            } else {
                self.emission[ch].value()
            };
        }
    }
}

/// One alpha lane of the open media where a span starts (see [`Media::state`]).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct LaneState {
    /// Some open layer is opaque in this lane.
    pub opaque: bool,
    /// Total density of the open layers.
    pub total: f64,
    /// The elements' share: of the opaque layers when `opaque`, else of the density.
    pub share: f64,
}

/// The span of width `width` through media in `lanes`; `colour` holds the colour state on the
/// way in and the span's colours on the way out. Opaque media at the span's front hide the rest
/// and share it equally; otherwise the span is OpenEXR's log-weighted merge in closed form.
// One lane indexes several per-lane arrays at once: a range loop reads best.
#[allow(clippy::needless_range_loop)]
pub(crate) fn span_of(
    lanes: &[LaneState],
    width: f64,
    lanes_of: &[usize],
    colour: &mut [f64],
) -> MediaSpan {
    let mut s = MediaSpan {
        alpha: [0.0; LANES],
        trans: [1.0; LANES],
        visible: [0.0; LANES],
    };
    let mut factor = [0.0; LANES];
    for (l, st) in lanes.iter().enumerate() {
        if st.opaque {
            s.alpha[l] = 1.0;
            s.trans[l] = 0.0;
            s.visible[l] = st.share;
            factor[l] = 1.0;
            continue;
        }
        let (a, t, k) = split::media_span(st.total, width);
        s.alpha[l] = a;
        s.trans[l] = t;
        s.visible[l] = a * st.share;
        factor[l] = k;
    }
    for (c, &l) in colour.iter_mut().zip(lanes_of) {
        *c *= factor[l];
    }
    s
}
