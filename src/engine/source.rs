//! The inputs of a composite resolved to slices for the engine's inner loops: window and
//! offsets, layered flags, depths, alpha lanes (a channel, or the mean of the coloured
//! alphas), and colours and ids per output channel.

use super::plan::LaneSource;
use crate::channel::LANES;
use crate::image::{DeepImage, Layered};
use crate::options::Model;
use crate::window::Window;

/// One input, resolved to slices for the inner loop.
pub(crate) struct Source<'a> {
    pub window: Window,
    pub offsets: &'a [usize],
    pub layered: &'a Layered,
    pub z: &'a [f32],
    /// `ZBack`, or `Z` again when the input has none: every sample's back depth.
    pub zback: &'a [f32],
    pub lanes: [Lane<'a>; LANES],
    /// Per output colour channel, the input's samples (none: the colour is 0).
    pub colours: Vec<Option<&'a [f32]>>,
    pub ids: Vec<Option<&'a [u32]>>,
    pub holdout: bool,
    /// The model this input's volumes are read with (its own, else the options').
    pub model: Model,
}

impl Source<'_> {
    /// The back depth of sample `i` (its depth, for a point).
    #[inline]
    pub fn zback_at(&self, i: usize) -> f32 {
        self.zback[i]
    }
}

/// Where one alpha lane of an input is read: a channel, or the mean of the coloured alphas.
#[derive(Clone, Copy)]
pub(crate) enum Lane<'a> {
    One(&'a [f32]),
    Mean([&'a [f32]; 3]),
}

impl<'a> Lane<'a> {
    /// The lane of `img` that `source` names.
    pub fn of(img: &'a DeepImage, source: &LaneSource) -> Self {
        match *source {
            LaneSource::Channel(c) => Lane::One(img.float_at(c)),
            LaneSource::Mean([r, g, b]) => {
                Lane::Mean([img.float_at(r), img.float_at(g), img.float_at(b)])
            }
        }
    }

    /// The lane's alpha of sample `i`.
    #[inline]
    pub fn at(&self, i: usize) -> f64 {
        match self {
            Lane::One(a) => f64::from(a[i]),
            Lane::Mean([r, g, b]) => (f64::from(r[i]) + f64::from(g[i]) + f64::from(b[i])) / 3.0,
        }
    }
}
