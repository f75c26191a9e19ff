//! Merge (seed eq. 2): deep images composited together, every one an element, to a tidy deep
//! image or straight to a flat one.

use super::{composite_deep, composite_flat, composite_into, FlatTarget};
use crate::engine::Part;
use crate::error::Result;
use crate::flat::FlatImage;
use crate::image::DeepImage;
use crate::options::Options;

/// Every image an element.
pub(crate) fn elements<'a>(images: &[&'a DeepImage]) -> Vec<(&'a DeepImage, Part)> {
    images.iter().map(|i| (*i, Part::Element)).collect()
}

/// Merges deep images (seed eq. 2) into one tidy deep image over the union of their windows.
pub fn merge(images: &[&DeepImage], options: &Options) -> Result<DeepImage> {
    composite_deep(&elements(images), options)
}

/// Merges deep images and flattens in one pass, without building the deep result.
pub fn merge_flat(images: &[&DeepImage], options: &Options) -> Result<FlatImage> {
    composite_flat(&elements(images), options)
}

/// Merges deep images and flattens into the caller's buffer (see [`super::composite_into`]).
pub fn merge_flat_into(
    images: &[&DeepImage],
    options: &Options,
    target: &mut FlatTarget,
) -> Result<()> {
    composite_into(&elements(images), options, target)
}
