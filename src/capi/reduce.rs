//! The approximating operations: cull, drop transparent samples, consolidate. Each writes the
//! reduced image to `*out` and, when `report` is not NULL, what it saved and the error it
//! introduced to `*report`.

use super::image::DeepcutImage;
use super::status::{guard, CError, DeepcutStatus};
use super::types::{DeepcutOptions, DeepcutReduction};
use super::{need, options, reference, write};
use crate::image::DeepImage;
use crate::ops;
use crate::options::Options;
use crate::reduction::Reduction;

/// Runs an approximating operation on a caller's image under its options (NULL: defaults)
/// and writes the reduced image to `*out` and, when `report` is not NULL, the report.
///
/// # Safety
/// As each caller: `image` live, `opts` NULL or valid, `out` writable, `report` NULL or
/// writable.
pub(super) unsafe fn reduce_with(
    image: *const DeepcutImage,
    opts: *const DeepcutOptions,
    out: *mut *mut DeepcutImage,
    report: *mut DeepcutReduction,
    op: impl FnOnce(&DeepImage, &Options) -> crate::Result<(DeepImage, Reduction)>,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let img = unsafe { reference(image, "image") }?;
        let o = unsafe { options(opts) }?;
        let (reduced, r) = op(&img.image, &o).map_err(CError::from)?;
        if !report.is_null() {
            unsafe { write(report, r.into(), "report") }?;
        }
        unsafe { write(out, DeepcutImage::boxed(reduced), "out") }
    })
}

/// Occlusion culling: drops every sample that lies entirely behind the depth at which the
/// accumulated alpha reaches `alpha_threshold` (in [0, 1]) in every lane; 1 drops only what is
/// fully hidden and changes nothing in the flattened image.
///
/// # Safety
/// `image` is a live image; `opts` is NULL or valid; `out` is writable; `report` is NULL or
/// writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_cull(
    image: *const DeepcutImage,
    opts: *const DeepcutOptions,
    alpha_threshold: f64,
    out: *mut *mut DeepcutImage,
    report: *mut DeepcutReduction,
) -> DeepcutStatus {
    unsafe {
        reduce_with(image, opts, out, report, |i, o| {
            ops::cull(i, alpha_threshold, o)
        })
    }
}

/// Drops every sample whose alpha is below `alpha_threshold` (in [0, 1]) in every lane,
/// alpha-0 emitters included.
///
/// # Safety
/// As `deepcut_cull`.
#[no_mangle]
pub unsafe extern "C" fn deepcut_drop_transparent(
    image: *const DeepcutImage,
    opts: *const DeepcutOptions,
    alpha_threshold: f64,
    out: *mut *mut DeepcutImage,
    report: *mut DeepcutReduction,
) -> DeepcutStatus {
    unsafe {
        reduce_with(image, opts, out, report, |i, o| {
            ops::drop_transparent(i, alpha_threshold, o)
        })
    }
}

/// Combines runs of point samples less than `depth_tolerance` (0 or more) behind the run's
/// front into their exact composite at the front; `alpha_tolerance` (in [0, 1]) bounds the
/// change of the accumulated alpha at any depth.
///
/// # Safety
/// As `deepcut_cull`.
#[no_mangle]
pub unsafe extern "C" fn deepcut_consolidate(
    image: *const DeepcutImage,
    opts: *const DeepcutOptions,
    depth_tolerance: f64,
    alpha_tolerance: f64,
    out: *mut *mut DeepcutImage,
    report: *mut DeepcutReduction,
) -> DeepcutStatus {
    unsafe {
        reduce_with(image, opts, out, report, |i, o| {
            ops::consolidate(i, depth_tolerance, alpha_tolerance, o)
        })
    }
}
