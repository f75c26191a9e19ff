//! Objects by id, depth slices and sample-count maps, from C.

use super::flat::DeepcutFlat;
use super::image::DeepcutImage;
use super::ops::{images, put_deep, put_flat};
use super::status::{guard, CResult, DeepcutStatus};
use super::types::DeepcutOptions;
use super::{need, options, reference, slice, text};
use crate::ops::{self, IdSet};

/// The ids of `count` inclusive ranges, `ranges[2k]..=ranges[2k+1]`.
unsafe fn id_set(ranges: *const u32, count: usize) -> CResult<IdSet> {
    let n = count
        .checked_mul(2)
        .ok_or_else(|| crate::Error::overflow("id range count"))?;
    let v = unsafe { slice(ranges, n, "ranges") }?;
    let mut set = IdSet::new();
    for r in v.chunks_exact(2) {
        set.add(r[0]..=r[1]);
    }
    Ok(set)
}

/// The flat matte of the objects whose id (UINT channel `channel`) lies in one of the
/// `range_count` inclusive ranges `ranges[2k]..=ranges[2k+1]`: their samples cut out by every
/// other sample of `image` and by the `holdout_count` holdouts. The mattes of a partition of
/// the ids add up to the flatten.
///
/// # Safety
/// `image` is live; `channel` is NUL-terminated; `ranges` holds `2 * range_count` values;
/// `holdouts` holds `holdout_count` live images; `opts` is NULL or valid; `out` is writable.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn deepcut_select(
    image: *const DeepcutImage,
    channel: *const std::ffi::c_char,
    ranges: *const u32,
    range_count: usize,
    holdouts: *const *const DeepcutImage,
    holdout_count: usize,
    opts: *const DeepcutOptions,
    out: *mut *mut DeepcutFlat,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let img = unsafe { reference(image, "image") }?;
        let channel = unsafe { text(channel, "channel") }?;
        let ids = unsafe { id_set(ranges, range_count) }?;
        let by = unsafe { images(holdouts, holdout_count, "holdouts") }?;
        let o = unsafe { options(opts) }?;
        unsafe { put_flat(out, ops::select(&img.image, channel, &ids, &by, &o)) }
    })
}

/// [`deepcut_select`] as a deep image, which flattens to the flat matte.
///
/// # Safety
/// As `deepcut_select`.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn deepcut_select_deep(
    image: *const DeepcutImage,
    channel: *const std::ffi::c_char,
    ranges: *const u32,
    range_count: usize,
    holdouts: *const *const DeepcutImage,
    holdout_count: usize,
    opts: *const DeepcutOptions,
    out: *mut *mut DeepcutImage,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let img = unsafe { reference(image, "image") }?;
        let channel = unsafe { text(channel, "channel") }?;
        let ids = unsafe { id_set(ranges, range_count) }?;
        let by = unsafe { images(holdouts, holdout_count, "holdouts") }?;
        let o = unsafe { options(opts) }?;
        unsafe { put_deep(out, ops::select_deep(&img.image, channel, &ids, &by, &o)) }
    })
}

/// A flat image of samples and volume samples per pixel (UINT channels `samples`,
/// `volumes`), read with `deepcut_flat_read_ids`.
///
/// # Safety
/// `image` is live; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_sample_counts(
    image: *const DeepcutImage,
    out: *mut *mut DeepcutFlat,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let img = unsafe { reference(image, "image") }?;
        unsafe { put_flat(out, Ok(ops::sample_counts(&img.image))) }
    })
}

/// What of `image` lies in `[near, far)`: points with `near <= Z < far`, volumes cut at `near`
/// and `far` under the options' model (the piece inside keeps its share of alpha and
/// colour). Slices of a partition of depth merge back to the image.
///
/// # Safety
/// `image` is live; `opts` is NULL or valid; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_slice(
    image: *const DeepcutImage,
    near: f32,
    far: f32,
    opts: *const DeepcutOptions,
    out: *mut *mut DeepcutImage,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let img = unsafe { reference(image, "image") }?;
        let o = unsafe { options(opts) }?;
        unsafe { put_deep(out, ops::slice(&img.image, near, far, &o)) }
    })
}
