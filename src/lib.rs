//! deepcut composites deep images exactly: merge (seed eq. 2), cutouts (seed eq. 1) and their
//! ADD identity, for colour and visibility, on point samples.
//!
//! Module map:
//! - [`image`], [`channel`], [`window`]: the deep image and its channels, with the pixels
//!   already in layers found once when it is made;
//! - [`flat`]: flat results;
//! - [`validate`]: the policy for bad sample values;
//! - [`options`]: volume model, coincidence policy, flattened depth, threads;
//! - [`math`]: the formulas (coincident-group weights, pieces of volumes, sums);
//! - [`ops`]: one file or folder per operation: flatten, merge, cutout, tidy and the general
//!   composites; select, slice, crop, recolour, resize; deepen, translate, depth
//!   transforms, grade, keymix, points; cull, drop and consolidate (approximating), each
//!   with its fast path;
//! - [`reduction`]: what an approximating operation saved and what error it introduced;
//! - [`compress()`]: error-bounded piecewise-linear compression of deep pixels;
//! - [`render`], [`shadow`]: cutouts during rendering; deep shadow maps;
//! - [`subpixel`]: OpenDCX's per-sample subpixel masks and surface flags, which flatten,
//!   merge and cutouts composite subpixel by subpixel;
//! - [`exr`]: deep and flat OpenEXR files, the idManifest;
//! - [`png_out`]: flat results as PNG (a flat output named `.png`);
//! - [`ply_out`]: points as binary PLY (`files::points`);
//! - [`output_file`]: files written whole through a temporary file and a rename;
//! - `engine`: the engine behind every composite: the walk, the channel plan, the media sums,
//!   the output stages, each fast path as a child of what it speeds up, and the one switch
//!   of routes that the tests hold the fast paths to the engine with;
//! - `parallel`, `alloc`, `glob`, `filter`: the one module naming rayon; fallible allocation;
//!   name patterns; the resampling filters' kernels;
//! - `capi`: the C ABI (`include/deepcut.h`).

#![warn(missing_docs)]

mod alloc;
pub mod capi;
pub mod channel;
mod compress;
mod engine;
pub mod error;
pub mod exr;
pub mod files;
mod filter;
pub mod flat;
mod glob;
pub mod image;
pub mod math;
pub mod ops;
pub mod options;
pub mod output_file;
mod parallel;
pub mod ply_out;
pub mod png_out;
pub mod profile;
pub mod reduction;
pub mod render;
pub mod shadow;
pub mod subpixel;
#[cfg(test)]
mod test_images;
#[cfg(test)]
mod test_rng;
pub mod validate;
pub mod window;

pub use alloc::{memory_available, memory_limit, set_memory_limit, DEFAULT_MEMORY_LIMIT};
pub use channel::{Channel, ChannelData, SampleType};
pub use compress::compress;
pub use engine::Part;
pub use error::{Error, ErrorKind, Result};
pub use flat::FlatImage;
pub use image::DeepImage;
pub use ops::{
    consolidate, cull, cutout, cutout_deep, drop_transparent, flatten, merge, merge_flat, tidy,
};
pub use options::{Coincidence, DepthMode, Model, Options, Subpixel};
pub use reduction::Reduction;
pub use validate::{Report, ValuePolicy};
pub use window::Window;
