//! One image's samples as the compositing engine reads them: depths, alpha lanes (a missing
//! `A` is the mean of the coloured alphas) and colours with the lane that attenuates each.

use super::plan::{Part, Plan};
use super::source::Lane;
use crate::channel::LANES;
use crate::error::Result;
use crate::image::DeepImage;
use std::ops::Range;

/// A pixel's alpha lanes, as slices from its first sample, without a branch on where they
/// come from (see [`Samples::channels`] and [`Samples::copied`]).
pub(crate) trait Alphas {
    type Value: Copy + Into<f64>;
    /// Lane `l`'s alphas, one per sample of the pixel.
    fn lane(&self, l: usize) -> &[Self::Value];
    /// Lane `l`'s alpha of the pixel's `k`-th sample.
    #[inline]
    fn at(&self, l: usize, k: usize) -> f64 {
        self.lane(l)[k].into()
    }
}

/// Work on a pixel's alpha lanes, with their number `L` and their reader known at compile
/// time (see [`Samples::on_alphas`]).
pub(crate) trait OnAlphas {
    type Out;
    fn run<const L: usize>(self, alphas: &impl Alphas) -> Self::Out;
}

/// Alpha lanes that are channels, read in place.
pub(crate) struct Channels<'a, const L: usize>([&'a [f32]; L]);

impl<const L: usize> Alphas for Channels<'_, L> {
    type Value = f32;
    #[inline]
    fn lane(&self, l: usize) -> &[f32] {
        self.0[l]
    }
}

/// Alpha lanes of one pixel copied out, lane after lane.
pub(crate) struct Copied<'s> {
    values: &'s [f64],
    n: usize,
}

impl Alphas for Copied<'_> {
    type Value = f64;
    #[inline]
    fn lane(&self, l: usize) -> &[f64] {
        &self.values[l * self.n..(l + 1) * self.n]
    }
}

/// Read access to one image's samples.
pub(crate) struct Samples<'a> {
    pub z: &'a [f32],
    pub zback: Option<&'a [f32]>,
    /// Alpha lanes in use: 1 (mono) or [`LANES`].
    pub lanes: usize,
    lane: [Lane<'a>; LANES],
    /// Colour channels in channel order: (image channel index, samples, alpha lane).
    pub colours: Vec<(usize, &'a [f32], usize)>,
}

impl<'a> Samples<'a> {
    pub fn new(image: &'a DeepImage) -> Result<Self> {
        let plan = Plan::new(&[(image, Part::Element)])?;
        let ip = &plan.inputs[0];
        let layout = image.layout();
        let lane = [0, 1, 2, 3].map(|l| Lane::of(image, &ip.lanes[l]));
        let colours = layout
            .colours
            .iter()
            .zip(&plan.colour_lanes)
            .map(|(&c, &l)| (c, image.float_at(c), l))
            .collect();
        Ok(Samples {
            z: image.float_at(layout.z),
            zback: layout.zback.map(|c| image.float_at(c)),
            lanes: plan.lanes,
            lane,
            colours,
        })
    }

    /// Alpha of sample `i` in lane `l`.
    #[inline]
    pub fn alpha(&self, l: usize, i: usize) -> f64 {
        self.lane[l].at(i)
    }

    /// The first `L` alpha lanes of samples `range` read in place, when each is a channel
    /// (not a mean).
    pub fn channels<const L: usize>(&self, range: Range<usize>) -> Option<Channels<'a, L>> {
        let mut lanes: [&[f32]; L] = [&[]; L];
        for (out, lane) in lanes.iter_mut().zip(&self.lane) {
            match lane {
                Lane::One(a) => *out = &a[range.clone()],
                Lane::Mean(_) => return None,
            }
        }
        Some(Channels(lanes))
    }

    /// Runs `work` on the alpha lanes in use of samples `range`: read in place when every lane
    /// is a channel, else copied into `room` once (see [`Samples::copied`]).
    pub fn on_alphas<W: OnAlphas>(
        &self,
        range: Range<usize>,
        room: &mut Vec<f64>,
        work: W,
    ) -> W::Out {
        if self.lanes == 1 {
            match self.channels::<1>(range.clone()) {
                Some(a) => work.run::<1>(&a),
                None => work.run::<1>(&self.copied(range, room, 1)),
            }
        } else {
            match self.channels::<LANES>(range.clone()) {
                Some(a) => work.run::<LANES>(&a),
                None => work.run::<LANES>(&self.copied(range, room, LANES)),
            }
        }
    }

    /// The first `L` alpha lanes of samples `range`, copied into `room` as [`Samples::alpha`]
    /// reads them: for lanes that are means, which the inner loops should not recompute.
    pub fn copied<'s>(
        &self,
        range: Range<usize>,
        room: &'s mut Vec<f64>,
        lanes: usize,
    ) -> Copied<'s> {
        room.clear();
        for lane in &self.lane[..lanes] {
            room.extend(range.clone().map(|i| lane.at(i)));
        }
        Copied {
            values: room,
            n: range.len(),
        }
    }

    /// Back depth of sample `i` (its depth for points).
    #[inline]
    pub fn zback(&self, i: usize) -> f32 {
        self.zback.map_or(self.z[i], |zb| zb[i])
    }

    /// True when sample `i` is a volume.
    #[inline]
    pub fn is_volume(&self, i: usize) -> bool {
        self.zback(i) > self.z[i]
    }
}
