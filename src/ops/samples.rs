//! One image's samples as the compositing engine reads them: depths, alpha lanes (a missing
//! `A` is the mean of the coloured alphas) and colours with the lane that attenuates each.

use crate::channel::LANES;
use crate::error::Result;
use crate::image::DeepImage;
use crate::plan::{Part, Plan};
use crate::sweep::Lane;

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
