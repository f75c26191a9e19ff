//! The operations: flatten, merge, cutout and tidy, to flat and to deep results. All of them
//! are one composite of inputs that are elements or holdouts (see [`crate::sweep`]). Beside
//! them, the approximating operations that keep only what a scene needs (cull, drop,
//! consolidate), each reporting the error it introduces.

mod consolidate;
mod consolidate_fast;
mod counts;
mod crop;
mod cull;
mod cull_fast;
mod deep_fast;
mod deep_out;
mod drop;
mod drop_fast;
mod flat_fast;
mod flat_out;
mod rebuild;
mod recolour;
mod resize;
mod resize_spans;
mod samples;
mod select;
mod slice;

use crate::error::{Error, Result};
use crate::flat::FlatImage;
use crate::image::DeepImage;
use crate::options::Options;
use crate::plan::Part;

pub use consolidate::consolidate;
pub use counts::sample_counts;
pub use crop::{crop, crop_flat};
pub use cull::cull;
pub use deep_out::{composite_deep, composite_deep_bounded};
pub use drop::drop_transparent;
pub use flat_out::{composite_flat, composite_pixel_f64, PixelValues};
pub use recolour::{recolour, Recoloured};
pub use resize::{resize, resize_flat, resize_with_report, Filter, Resized};
pub use select::{manifest_ids, select, select_deep, split_by_id, IdSet};
pub use slice::slice;

fn check_inputs(inputs: &[(&DeepImage, Part)]) -> Result<()> {
    if !inputs.iter().any(|(_, p)| *p == Part::Element) {
        return Err(Error::invalid_argument(
            "a composite needs at least one element image",
        ));
    }
    Ok(())
}

fn elements<'a>(images: &[&'a DeepImage]) -> Vec<(&'a DeepImage, Part)> {
    images.iter().map(|i| (*i, Part::Element)).collect()
}

fn cut<'a>(image: &'a DeepImage, holdouts: &[&'a DeepImage]) -> Vec<(&'a DeepImage, Part)> {
    std::iter::once((image, Part::Element))
        .chain(holdouts.iter().map(|h| (*h, Part::Holdout)))
        .collect()
}

/// Composites one deep image to a flat one (colour, alpha, and depth per [`Options::depth`]).
pub fn flatten(image: &DeepImage, options: &Options) -> Result<FlatImage> {
    composite_flat(&[(image, Part::Element)], options)
}

/// Merges deep images (seed eq. 2) into one tidy deep image over the union of their windows.
pub fn merge(images: &[&DeepImage], options: &Options) -> Result<DeepImage> {
    composite_deep(&elements(images), options)
}

/// Merges deep images and flattens in one pass, without building the deep result.
pub fn merge_flat(images: &[&DeepImage], options: &Options) -> Result<FlatImage> {
    composite_flat(&elements(images), options)
}

/// The cutout of `image` by `holdouts` (seed eq. 1), flat: what of `image` is seen when the
/// holdouts stand in the scene unseen.
pub fn cutout(image: &DeepImage, holdouts: &[&DeepImage], options: &Options) -> Result<FlatImage> {
    composite_flat(&cut(image, holdouts), options)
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

/// Sorts every pixel and combines coincident samples by the coincidence policy.
pub fn tidy(image: &DeepImage, options: &Options) -> Result<DeepImage> {
    composite_deep(&[(image, Part::Element)], options)
}
