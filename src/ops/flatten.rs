//! Flatten: one deep image composited to a flat one.

use super::composite_flat;
use crate::engine::Part;
use crate::error::Result;
use crate::flat::FlatImage;
use crate::image::DeepImage;
use crate::options::Options;

/// Composites one deep image to a flat one (colour, alpha, and depth per [`Options::depth`]).
pub fn flatten(image: &DeepImage, options: &Options) -> Result<FlatImage> {
    composite_flat(&[(image, Part::Element)], options)
}
