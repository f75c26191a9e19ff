//! Tidy: one deep image sorted, its coincident samples combined and its overlapping volumes
//! split, so that every pixel is separate layers front to back.

use super::composite_deep;
use crate::engine::Part;
use crate::error::Result;
use crate::image::DeepImage;
use crate::options::Options;

/// Sorts every pixel and combines coincident samples by the coincidence policy.
pub fn tidy(image: &DeepImage, options: &Options) -> Result<DeepImage> {
    composite_deep(&[(image, Part::Element)], options)
}
