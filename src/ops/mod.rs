//! The operations, one file (or folder) each: flatten, merge, cutout and tidy, to flat and to
//! deep results (and flat ones into a caller's buffer, [`FlatTarget`]), all of them one
//! composite of inputs that are elements or holdouts (`composite`, through `crate::engine`);
//! objects by id (`select`), depth slices, crops, recolouring, resizing and sample-count maps;
//! the operations that remake samples one by one: deepen (flat to deep), transforms across the
//! frame and in depth, grades by depth, keymix and points (samples in world space); and the
//! approximating operations that keep only what a scene needs (cull, drop, consolidate, over
//! the frame in `rebuild`), each reporting the error it introduces.

mod composite;
mod consolidate;
mod counts;
mod crop;
mod cull;
mod cutout;
mod deepen;
mod drop;
mod flatten;
mod grade;
mod keymix;
mod merge;
mod pieces;
mod points;
mod rebuild;
mod recolour;
mod resize;
mod select;
mod slice;
mod subpixel;
mod tidy;
mod transform;

pub use composite::{
    composite_deep, composite_deep_bounded, composite_flat, composite_into, composite_pixel_f64,
    flat_channels, FlatData, FlatTarget, PixelValues, TargetChannel,
};
pub use consolidate::consolidate;
pub use counts::sample_counts;
pub use crop::{crop, crop_flat};
pub use cull::cull;
pub(crate) use cutout::cut;
pub use cutout::{cutout, cutout_deep, cutout_into};
pub use deepen::{deepen, Deepen, DepthFrom};
pub use drop::drop_transparent;
pub use flatten::{flatten, flatten_into};
pub use grade::{grade, Grade, Mask};
pub use keymix::keymix;
pub(crate) use merge::elements;
pub use merge::{merge, merge_flat, merge_flat_into};
pub use points::{m44f_bytes, points, Camera, Matrix, Points, CAMERA_ATTRIBUTES};
pub use recolour::{recolour, Recoloured};
pub use resize::{
    resize, resize_flat, resize_in_frame, resize_with_report, Axis, Filter, FrameResize, Resized,
};
pub use select::{manifest_ids, select, select_deep, split_by_id, IdSet};
pub use slice::slice;
pub use tidy::tidy;
pub(crate) use transform::check_depth_transform;
pub use transform::{depth_transform, translate, translate_filtered, translate_flat};
