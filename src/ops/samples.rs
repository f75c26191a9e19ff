//! One image's samples as the compositing engine reads them: depths, alpha lanes (a missing
//! `A` is the mean of the coloured alphas) and colours with the lane that attenuates each.

use crate::channel::LANES;
use crate::error::Result;
use crate::image::DeepImage;
use crate::plan::{Part, Plan};
use crate::sweep::Lane;
use std::ops::Range;

/// A pixel's alpha lanes, read by lane and sample index, without a branch on where they come
/// from (see [`Samples::channels`] and [`Samples::copied`]).
pub(crate) trait Alphas {
    fn at(&self, lane: usize, sample: usize) -> f64;
}

/// Alpha lanes that are channels, read in place.
pub(crate) struct Channels<'a, const L: usize>([&'a [f32]; L]);

impl<const L: usize> Alphas for Channels<'_, L> {
    #[inline]
    fn at(&self, lane: usize, sample: usize) -> f64 {
        f64::from(self.0[lane][sample])
    }
}

/// Alpha lanes of one pixel copied out, lane after lane, from sample `start`.
pub(crate) struct Copied<'s> {
    values: &'s [f64],
    n: usize,
    start: usize,
}

impl Alphas for Copied<'_> {
    #[inline]
    fn at(&self, lane: usize, sample: usize) -> f64 {
        self.values[lane * self.n + sample - self.start]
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

    /// The first `L` alpha lanes read in place, when each is a channel (not a mean).
    pub fn channels<const L: usize>(&self) -> Option<Channels<'a, L>> {
        let mut lanes: [&[f32]; L] = [&[]; L];
        for (out, lane) in lanes.iter_mut().zip(&self.lane) {
            match lane {
                Lane::One(a) => *out = a,
                Lane::Mean(_) => return None,
            }
        }
        Some(Channels(lanes))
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
            start: range.start,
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
