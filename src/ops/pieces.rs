//! Pieces of samples: a sample copied, or the part of a volume between two depths cut out of
//! it under the volume model (its alphas relative to what of the sample lies in front of it,
//! its colours scaled with its alpha: the splits the merge engine makes,
//! [`crate::math::split`]). What `slice` keeps and what `grade` cuts at its range's edges. A
//! sample flagged a hard surface (OpenDCX's `LINEAR_INTERP`) is cut under the linear model
//! unless subpixel compositing is off.

use crate::channel::{colour_lane, Channel, ChannelData};
use crate::image::DeepImage;
use crate::math::split::{colour_scale, piece_alpha};
use crate::options::{Model, Options, Subpixel};
use crate::subpixel::Meta;

/// An image's samples, ready to be copied or cut.
pub(crate) struct Pieces<'a> {
    image: &'a DeepImage,
    model: Model,
    /// The samples' masks and flags, and whether their hard-surface flags choose the model.
    meta: Meta<'a>,
    per_sample: bool,
    /// Each channel's alpha lane (0: A, 1..3: AR, AG, AB), for alphas and colours.
    lane_of: Vec<Option<usize>>,
}

impl<'a> Pieces<'a> {
    /// The samples of `image`, volumes read under `model` (hard-surface samples linear, when
    /// `options` composite per subpixel).
    pub fn new(image: &'a DeepImage, model: Model, options: &Options) -> Self {
        let l = image.layout();
        let lane_of = (0..image.channels().len())
            .map(|i| {
                if Some(i) == l.alpha {
                    Some(0)
                } else if let Some(k) = l
                    .coloured_alpha
                    .and_then(|c| c.iter().position(|&j| j == i))
                {
                    Some(k + 1)
                } else if l.colours.contains(&i) {
                    let lane = colour_lane(&image.channels()[i].name);
                    Some(if l.coloured_alpha.is_some() { lane } else { 0 })
                } else {
                    None
                }
            })
            .collect();
        Pieces {
            image,
            model,
            meta: Meta::of(image),
            per_sample: options.subpixel != Subpixel::Off,
            lane_of,
        }
    }

    /// Channel `i`'s alpha lane, if it is an alpha or a colour.
    pub fn lane(&self, i: usize) -> Option<usize> {
        self.lane_of[i]
    }

    fn floats(&self, i: usize) -> &'a [f32] {
        match &self.image.channels()[i].data {
            ChannelData::Float(v) => v.as_slice(),
            ChannelData::Uint(_) => &[],
        }
    }

    /// Sample `s`'s alpha in `lane` (a missing `A` is the mean of the coloured alphas).
    pub fn lane_alpha(&self, lane: usize, s: usize) -> f64 {
        lane_value(self.image.layout(), lane, |i| f64::from(self.floats(i)[s]))
    }

    /// The alpha in `lane` of sample `o` of `out` (channels laid out as the image's).
    pub fn piece_lane_alpha(&self, out: &[Channel], lane: usize, o: usize) -> f64 {
        lane_value(self.image.layout(), lane, |i| match &out[i].data {
            ChannelData::Float(v) => f64::from(v[o]),
            ChannelData::Uint(_) => 0.0,
        })
    }

    /// Sample `s`'s depth and back depth (its depth, for a point).
    pub fn depths(&self, s: usize) -> (f32, f32) {
        let l = self.image.layout();
        let front = self.floats(l.z)[s];
        (front, l.zback.map_or(front, |b| self.floats(b)[s]))
    }

    /// Appends sample `s` to `out`, every channel as it is.
    pub fn copy(&self, out: &mut [Channel], s: usize) {
        for (o, c) in out.iter_mut().zip(self.image.channels()) {
            match (&mut o.data, &c.data) {
                (ChannelData::Float(a), ChannelData::Float(b)) => a.push(b[s]),
                (ChannelData::Uint(a), ChannelData::Uint(b)) => a.push(b[s]),
                _ => unreachable!("same channels"),
            }
        }
    }

    /// Appends the piece `[lo, hi)` of volume sample `s` to `out` (the whole sample when the
    /// piece is all of it).
    pub fn cut(&self, out: &mut [Channel], s: usize, lo: f32, hi: f32) {
        self.copy(out, s);
        let (front, back) = self.depths(s);
        if lo == front && hi == back {
            return;
        }
        let l = self.image.layout();
        let len = f64::from(back) - f64::from(front);
        let offset = f64::from(lo) - f64::from(front);
        let width = f64::from(hi) - f64::from(lo);
        let model = match self.per_sample && self.meta.flags(s).linear() {
            true => Model::Linear,
            false => self.model,
        };
        for (i, c) in out.iter_mut().enumerate() {
            let ChannelData::Float(v) = &mut c.data else {
                continue;
            };
            let last = v.last_mut().expect("copied above");
            if i == l.z {
                *last = lo;
            } else if Some(i) == l.zback {
                *last = hi;
            } else if let Some(lane) = self.lane_of[i] {
                let a = self.lane_alpha(lane, s);
                let piece = piece_alpha(model, a, len, offset, width);
                let is_alpha =
                    Some(i) == l.alpha || l.coloured_alpha.is_some_and(|c| c.contains(&i));
                *last = if is_alpha {
                    piece as f32
                } else {
                    (f64::from(*last) * colour_scale(a, piece, len, width)) as f32
                };
            }
        }
    }
}

/// The alpha of `lane` (0: A, 1..3: AR, AG, AB) from channel values `at`: a missing `A` is
/// the mean of the coloured alphas, a missing coloured alpha is `A`.
fn lane_value(l: &crate::image::Layout, lane: usize, at: impl Fn(usize) -> f64) -> f64 {
    match (lane, l.alpha, l.coloured_alpha) {
        (0, Some(a), _) => at(a),
        (0, None, Some(c)) => (at(c[0]) + at(c[1]) + at(c[2])) / 3.0,
        (k, _, Some(c)) if k > 0 => at(c[k - 1]),
        (_, Some(a), None) => at(a),
        _ => 0.0,
    }
}
