//! The general composites: any inputs, each an element or a holdout, to a flat image, into a
//! caller's flat buffer, to a tidy deep image, or one pixel in f64. Flatten, merge, cutout and
//! tidy are these with their inputs' parts fixed; the work is the engine's (`crate::engine`).

use crate::engine::{self, Part, Route};
use crate::error::Result;
use crate::flat::FlatImage;
use crate::image::DeepImage;
use crate::options::Options;
pub use engine::flat_out::{FlatData, FlatTarget, TargetChannel};

/// Composites `inputs` to a flat image over the union of their windows.
/// Pixels whose samples carry partial subpixel masks or flags are composited per subpixel
/// (see [`Options::subpixel`]).
pub fn composite_flat(inputs: &[(&DeepImage, Part)], options: &Options) -> Result<FlatImage> {
    let flat = engine::flat_out::composite(inputs, options, Route::Auto)?;
    super::subpixel::refine_flat(inputs, options, flat)
}

/// Composites `inputs` into the caller's buffer `target` (see [`FlatTarget`]): every pixel of
/// its window gets the values [`composite_flat`] gives there (f32 bit for bit; f16 their
/// rounding to nearest even), written in parallel straight into the buffer, without a
/// [`FlatImage`] of the whole window. Pixels outside the inputs are empty; with
/// [`FlatTarget::keep_empty`], pixels no input has a sample in are not touched at all.
pub fn composite_into(
    inputs: &[(&DeepImage, Part)],
    options: &Options,
    target: &mut FlatTarget,
) -> Result<()> {
    engine::flat_out::composite_into(inputs, options, Route::Auto, target)?;
    super::subpixel::refine_into(inputs, options, target)
}

/// The flat channels of a composite of `inputs`, in [`composite_flat`]'s order: colours, `A`,
/// the coloured alphas when some input has them, `Z` (the id channels are not among them).
pub fn flat_channels(inputs: &[(&DeepImage, Part)]) -> Result<Vec<String>> {
    engine::flat_out::channels(inputs)
}

/// Composites `inputs` to a tidy deep image over the union of their windows. Each output
/// sample is one group of coincident input points, or one span between breakpoints of the open
/// volumes, that holds an element. With holdouts, samples are re-expressed against the
/// output's own transmittance so that the result flattens to the flat cutout.
pub fn composite_deep(inputs: &[(&DeepImage, Part)], options: &Options) -> Result<DeepImage> {
    composite_deep_bounded(inputs, options).map(|(image, _)| image)
}

/// As [`composite_deep`], also returning the largest interior-error bound of the stored
/// volume samples (0 where the output is exact: points, and exponential merges), which
/// [`Options::tolerance`] keeps below the tolerance where f32 depths allow.
///
/// Where samples carry partial subpixel masks or flags (see [`Options::subpixel`]), a merge
/// keeps each sample's mask (samples are combined only with samples of the same mask and
/// flags) and a cutout is re-expressed per class of subpixels, each of its samples covering
/// its class.
pub fn composite_deep_bounded(
    inputs: &[(&DeepImage, Part)],
    options: &Options,
) -> Result<(DeepImage, f64)> {
    let deep = engine::deep_out::composite(inputs, options, Route::Auto)?;
    super::subpixel::refine_deep(inputs, options, deep)
}

/// One composited pixel in f64, before the rounding to f32 of a [`FlatImage`]: for
/// conformance tests and for callers that want the engine's full precision.
#[derive(Clone, Debug, PartialEq)]
pub struct PixelValues {
    /// Channel names, as a flat result would have them.
    pub channels: Vec<String>,
    /// One value per channel.
    pub values: Vec<f64>,
}

impl PixelValues {
    /// The value of channel `name`.
    pub fn get(&self, name: &str) -> Option<f64> {
        let i = self.channels.iter().position(|c| c == name)?;
        Some(self.values[i])
    }
}

/// Composites one pixel of `inputs` in f64 (see [`PixelValues`]), per subpixel where its
/// samples carry partial masks or flags.
pub fn composite_pixel_f64(
    inputs: &[(&DeepImage, Part)],
    x: i32,
    y: i32,
    options: &Options,
) -> Result<PixelValues> {
    let (channels, values) = engine::flat_out::pixel_f64(inputs, x, y, options)?;
    let values = super::subpixel::refine_pixel(inputs, options, x, y, &channels)?.unwrap_or(values);
    Ok(PixelValues { channels, values })
}
