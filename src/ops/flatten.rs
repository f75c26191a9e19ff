//! Flatten: one deep image composited to a flat one.

use super::{composite_flat, composite_into, FlatTarget};
use crate::engine::Part;
use crate::error::Result;
use crate::flat::FlatImage;
use crate::image::DeepImage;
use crate::options::Options;

/// Composites one deep image to a flat one (colour, alpha, and depth per [`Options::depth`]).
pub fn flatten(image: &DeepImage, options: &Options) -> Result<FlatImage> {
    composite_flat(&[(image, Part::Element)], options)
}

/// Flattens one deep image into the caller's buffer (see [`super::composite_into`]).
pub fn flatten_into(image: &DeepImage, options: &Options, target: &mut FlatTarget) -> Result<()> {
    composite_into(&[(image, Part::Element)], options, target)
}
