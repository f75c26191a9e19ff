//! Cutout (seed eq. 1): what of one image is seen when holdout images stand in the scene
//! unseen, flat or as a deep image whose deep cutouts of a scene add up to its merge.

use super::{composite_deep, composite_flat, composite_into, FlatTarget};
use crate::engine::Part;
use crate::error::Result;
use crate::flat::FlatImage;
use crate::image::DeepImage;
use crate::options::Options;

/// `image` the element, every one of `holdouts` a holdout.
pub(crate) fn cut<'a>(
    image: &'a DeepImage,
    holdouts: &[&'a DeepImage],
) -> Vec<(&'a DeepImage, Part)> {
    std::iter::once((image, Part::Element))
        .chain(holdouts.iter().map(|h| (*h, Part::Holdout)))
        .collect()
}

/// The cutout of `image` by `holdouts` (seed eq. 1), flat: what of `image` is seen when the
/// holdouts stand in the scene unseen.
pub fn cutout(image: &DeepImage, holdouts: &[&DeepImage], options: &Options) -> Result<FlatImage> {
    composite_flat(&cut(image, holdouts), options)
}

/// The flat cutout of `image` by `holdouts` into the caller's buffer (see
/// [`super::composite_into`]).
pub fn cutout_into(
    image: &DeepImage,
    holdouts: &[&DeepImage],
    options: &Options,
    target: &mut FlatTarget,
) -> Result<()> {
    composite_into(&cut(image, holdouts), options, target)
}

/// The cutout as a deep image whose accumulated functions are `c_{1 cut 2}(z)` and
/// `v_{1 cut 2}(z)`: it flattens to [`cutout`], and the deep cutouts of a scene's images by
/// each other add up to the merged functions at every depth.
pub fn cutout_deep(
    image: &DeepImage,
    holdouts: &[&DeepImage],
    options: &Options,
) -> Result<DeepImage> {
    composite_deep(&cut(image, holdouts), options)
}
