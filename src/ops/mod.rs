//! The operations, one file (or folder) each: flatten, merge, cutout and tidy, to flat and to
//! deep results, and deepen (flat to deep), all of them one composite of inputs that are elements or holdouts
//! (`composite`, through `crate::engine`); objects by id (`select`), depth slices, crops,
//! recolouring, resizing and sample-count maps; and the approximating operations that keep
//! only what a scene needs (cull, drop, consolidate, over the frame in `rebuild`), each
//! reporting the error it introduces.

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
mod tidy;
mod transform;

pub use composite::{
    composite_deep, composite_deep_bounded, composite_flat, composite_pixel_f64, PixelValues,
};
pub use consolidate::consolidate;
pub use counts::sample_counts;
pub use crop::{crop, crop_flat};
pub use cull::cull;
pub use cutout::{cutout, cutout_deep};
pub use deepen::{deepen, Deepen, DepthFrom};
pub use drop::drop_transparent;
pub use flatten::flatten;
pub use grade::{grade, Grade, Mask};
pub use keymix::keymix;
pub use merge::{merge, merge_flat};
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
