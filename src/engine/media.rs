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
    // Per lane its density and the emission of a unit of colour, once for all the lane's
    // channels; 1 where opaque, which leaves the colour as it is (exactly).
    let mut emission = [1.0; LANES];
    for ((d, e), &a) in density.iter_mut().zip(&mut emission).zip(alphas) {
        if a >= 1.0 {
            *d = f64::INFINITY;
        } else {
            *d = split::density(a, len);
            *e = split::emission_of_density(a, *d, len);
        }
    }
    for (ch, (e, &l)) in emitted.iter_mut().zip(lanes_of).enumerate() {
        *e = colour(ch) * emission[l];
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

    /// Adds (`sign` = 1) or removes (`sign` = -1) a layer by its [`layer_terms`] over
    /// `lanes` lanes (1 or [`LANES`]).
    pub fn apply(
        &mut self,
        terms: &[f64],
        lanes: usize,
        element: bool,
        lanes_of: &[usize],
        sign: f64,
    ) {
        if lanes == 1 {
            self.apply_lanes::<1>(terms, element, lanes_of, sign);
        } else {
            self.apply_lanes::<LANES>(terms, element, lanes_of, sign);
        }
    }

    /// [`Media::apply`] with the number of lanes known when compiling.
    #[inline]
    pub fn apply_lanes<const L: usize>(
        &mut self,
        terms: &[f64],
        element: bool,
        lanes_of: &[usize],
        sign: f64,
    ) {
        let (density, emitted) = terms.split_at(L);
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
                self.clear();
            }
        }
    }

    /// Back to exactly nothing open, keeping the sizes.
    fn clear(&mut self) {
        self.density = Default::default();
        self.element_density = Default::default();
        self.opaque = [0; LANES];
        self.opaque_elements = [0; LANES];
        self.emission.fill(Sum::default());
        self.opaque_colour.fill(Sum::default());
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
    /// (1 or [`LANES`] of them) and per colour channel into `colour` (its emission, or its
    /// share of the opaque colour), so that the span's exponentials can be taken later (see
    /// [`span_of`]).
    pub fn state(&self, lanes: &mut [LaneState], lanes_of: &[usize], colour: &mut [f64]) {
        if let Ok(one) = <&mut [LaneState; 1]>::try_from(&mut *lanes) {
            self.state_lanes(one, lanes_of, colour);
        } else {
            let all: &mut [LaneState; LANES] = lanes.try_into().expect("1 or 4 lanes");
            self.state_lanes(all, lanes_of, colour);
        }
    }

    /// [`Media::state`] with the number of lanes known when compiling.
    #[inline]
    pub fn state_lanes<const L: usize>(
        &self,
        lanes: &mut [LaneState; L],
        lanes_of: &[usize],
        colour: &mut [f64],
    ) {
        for (l, st) in lanes.iter_mut().enumerate() {
            *st = lane_state(
                self.opaque[l] as f64,
                self.opaque_elements[l] as f64,
                self.density[l].value(),
                self.element_density[l].value(),
                self.holdouts,
            );
        }
        let sums = self.emission.iter().zip(&self.opaque_colour);
        for ((c, &l), (emission, opaque)) in colour.iter_mut().zip(lanes_of).zip(sums) {
            *c = colour_state(self.opaque[l] as f64, opaque.value(), emission.value());
        }
    }
}

/// One lane's state where a span starts, from the open media: `opaque` layers (of them
/// `opaque_elements` elements) hide the rest and share it; otherwise the total `density`,
/// and (with `holdouts`) the elements' share of it from their `element_density`.
#[inline]
pub(crate) fn lane_state(
    opaque: f64,
    opaque_elements: f64,
    density: f64,
    element_density: f64,
    holdouts: bool,
) -> LaneState {
    if opaque > 0.0 {
        return LaneState {
            opaque: true,
            total: 0.0,
            share: opaque_elements / opaque,
        };
    }
    let total = density.max(0.0);
    let share = if !holdouts {
        1.0
    } else if total > 0.0 {
        (element_density.max(0.0) / total).min(1.0)
    } else {
        0.0
    };
    LaneState {
        opaque: false,
        total,
        share,
    }
}

/// One colour channel's state where a span starts: its share of the colour of the `opaque`
/// layers of its lane when there are any, else its summed `emission`.
#[inline]
pub(crate) fn colour_state(opaque: f64, opaque_colour: f64, emission: f64) -> f64 {
    if opaque > 0.0 {
        opaque_colour / opaque
    } else {
        emission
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

/// The span of width `width` through media in `lanes` (1 or [`LANES`] of them); `colour`
/// holds the colour state on the way in and the span's colours on the way out. Opaque media
/// at the span's front hide the rest and share it equally; otherwise the span is OpenEXR's
/// log-weighted merge in closed form.
pub(crate) fn span_of(
    lanes: &[LaneState],
    width: f64,
    lanes_of: &[usize],
    colour: &mut [f64],
) -> MediaSpan {
    if let Ok(one) = <&[LaneState; 1]>::try_from(lanes) {
        span_of_lanes(one, width, lanes_of, colour)
    } else {
        let all: &[LaneState; LANES] = lanes.try_into().expect("1 or 4 lanes");
        span_of_lanes(all, width, lanes_of, colour)
    }
}

/// [`span_of`] with the number of lanes known when compiling.
#[inline]
pub(crate) fn span_of_lanes<const L: usize>(
    lanes: &[LaneState; L],
    width: f64,
    lanes_of: &[usize],
    colour: &mut [f64],
) -> MediaSpan {
    let depths = span_depths(lanes, width);
    span_from_exps(
        lanes,
        width,
        &depths,
        &depths.map(split::span_exp),
        lanes_of,
        colour,
    )
}

/// The optical depth of each lane of a span of width `width`, the argument of its one
/// exponential ([`split::span_exp`]); 0 where it needs none (opaque or empty media, whose
/// exponential is then taken in vain and not read).
#[inline]
pub(crate) fn span_depths<const L: usize>(lanes: &[LaneState; L], width: f64) -> [f64; L] {
    lanes.map(|st| {
        if st.opaque || st.total <= 0.0 {
            0.0
        } else {
            st.total * width
        }
    })
}

/// [`span_of`] from the lanes' [`span_depths`] and their exponentials, so that many spans'
/// exponentials can be taken in one loop between the two.
#[inline]
pub(crate) fn span_from_exps<const L: usize>(
    lanes: &[LaneState; L],
    width: f64,
    depths: &[f64; L],
    exps: &[f64; L],
    lanes_of: &[usize],
    colour: &mut [f64],
) -> MediaSpan {
    let mut s = MediaSpan {
        alpha: [0.0; LANES],
        trans: [1.0; LANES],
        visible: [0.0; LANES],
    };
    let mut factor = [0.0; L];
    for (l, st) in lanes.iter().enumerate() {
        if st.opaque {
            s.alpha[l] = 1.0;
            s.trans[l] = 0.0;
            s.visible[l] = st.share;
            factor[l] = 1.0;
            continue;
        }
        let (a, t, k) = if st.total <= 0.0 {
            split::media_span(st.total, width)
        } else {
            split::media_span_of(st.total, depths[l], exps[l])
        };
        s.alpha[l] = a;
        s.trans[l] = t;
        s.visible[l] = a * st.share;
        factor[l] = k;
    }
    if L == 1 {
        colour.iter_mut().for_each(|c| *c *= factor[0]);
    } else {
        for (c, &l) in colour.iter_mut().zip(lanes_of) {
            *c *= factor[l];
        }
    }
    s
}
