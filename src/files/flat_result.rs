//! A block's flat result: an image already made, or the composite of the block's inputs,
//! made as the flat output encodes it, a chunk of scanlines at a time on the encoding
//! workers. A frame's flat image is then never held whole: the composite of each chunk goes
//! from a small buffer a worker reuses straight to its encoding, which saves touching a
//! fresh flat image of the block (the costliest memory of a flatten) and lets compositing and
//! deflating share the threads.

use crate::engine::Part;
use crate::error::Result;
use crate::flat::FlatImage;
use crate::image::DeepImage;
use crate::ops::FlatTarget;
use crate::options::Options;
use crate::window::Window;

/// A block's flat result.
pub(crate) enum Flat<'a> {
    /// Made by the operation.
    Image(FlatImage),
    /// To be composited where it is written.
    Composite(Composite<'a>),
}

impl Flat<'_> {
    /// The result as an image (the composite made whole).
    pub(crate) fn image(self) -> Result<FlatImage> {
        match self {
            Flat::Image(image) => Ok(image),
            Flat::Composite(c) => c.image(),
        }
    }
}

/// The flat composite of a block's inputs, each an element or a holdout
/// ([`crate::ops::composite_flat`] of them).
pub(crate) struct Composite<'a> {
    inputs: Vec<(&'a DeepImage, Part)>,
    options: Options,
}

impl<'a> Composite<'a> {
    /// The composite of `inputs` under `options`.
    pub(crate) fn new(inputs: Vec<(&'a DeepImage, Part)>, options: &Options) -> Self {
        Composite {
            inputs,
            options: *options,
        }
    }

    /// The whole composite as an image.
    pub(crate) fn image(&self) -> Result<FlatImage> {
        crate::ops::composite_flat(&self.inputs, &self.options)
    }

    /// The composite's window: the union of its inputs' (the image's).
    pub(crate) fn window(&self) -> Window {
        self.inputs
            .iter()
            .fold(Window::EMPTY, |w, (image, _)| w.union(&image.window()))
    }

    /// The composite's channels, in the image's order.
    pub(crate) fn channels(&self) -> Result<Vec<String>> {
        crate::ops::flat_channels(&self.inputs)
    }

    /// The composite's pixels of `window` into `out`, channels `names` (the image's channels,
    /// in its order) interleaved as in the image, on this thread: the image's values there,
    /// bit for bit ([`crate::ops::composite_into`]).
    pub(crate) fn fill(&self, window: Window, names: &[&str], out: &mut [f32]) -> Result<()> {
        let one = Options {
            threads: 1,
            ..self.options
        };
        let mut target = FlatTarget::interleaved(window, out, names);
        crate::ops::composite_into(&self.inputs, &one, &mut target)
    }
}
