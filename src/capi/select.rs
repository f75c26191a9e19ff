//! The toolkit from C: objects by id, depth slices, crops, recolouring, resizing, sample-count
//! maps.

use super::flat::DeepcutFlat;
use super::image::DeepcutImage;
use super::ops::{images, put_deep, put_flat};
use super::status::{guard, CResult, DeepcutStatus};
use super::types::{filter_of, DeepcutOptions, DeepcutWindow};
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

/// The image, id channel and id set of a select call.
unsafe fn selection<'a>(
    image: *const DeepcutImage,
    channel: *const std::ffi::c_char,
    ranges: *const u32,
    range_count: usize,
) -> CResult<(&'a crate::DeepImage, &'a str, IdSet)> {
    let img = unsafe { reference(image, "image") }?;
    let channel = unsafe { text(channel, "channel") }?;
    let ids = unsafe { id_set(ranges, range_count) }?;
    Ok((&img.image, channel, ids))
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
        let (img, channel, ids) = unsafe { selection(image, channel, ranges, range_count) }?;
        let by = unsafe { images(holdouts, holdout_count, "holdouts") }?;
        let o = unsafe { options(opts) }?;
        unsafe { put_flat(out, ops::select(img, channel, &ids, &by, &o)) }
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
        let (img, channel, ids) = unsafe { selection(image, channel, ranges, range_count) }?;
        let by = unsafe { images(holdouts, holdout_count, "holdouts") }?;
        let o = unsafe { options(opts) }?;
        unsafe { put_deep(out, ops::select_deep(img, channel, &ids, &by, &o)) }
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

/// `image` over the data window `*window` (inclusive bounds; smaller, larger or elsewhere):
/// pixels outside `image` are empty, samples of pixels outside `*window` are dropped, the
/// others are copied bit for bit, every channel.
///
/// # Safety
/// `image` is live; `window` is readable; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_crop(
    image: *const DeepcutImage,
    window: *const DeepcutWindow,
    out: *mut *mut DeepcutImage,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let img = unsafe { reference(image, "image") }?;
        let w: crate::Window = (*unsafe { reference(window, "window") }?).into();
        unsafe { put_deep(out, ops::crop(&img.image, w)) }
    })
}

/// `flat` over the data window `*window`: pixels outside `flat` are those of a flatten where
/// nothing is seen (0, `Z` and `ZBack` +inf, ids 0), the others keep their values.
///
/// # Safety
/// `flat` is live; `window` is readable; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_flat_crop(
    flat: *const DeepcutFlat,
    window: *const DeepcutWindow,
    out: *mut *mut DeepcutFlat,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let f = unsafe { reference(flat, "flat") }?;
        let w: crate::Window = (*unsafe { reference(window, "window") }?).into();
        unsafe { put_flat(out, ops::crop_flat(&f.flat, w)) }
    })
}

/// Makes a flat image over `*window` from `channel_count` channels named `names` and their
/// values interleaved per pixel, row-major (`channel_count` floats per pixel), copied: a
/// target for `deepcut_recolour`, say.
///
/// # Safety
/// `window` is readable; `names` holds `channel_count` NUL-terminated strings; `data` holds
/// `channel_count` floats per pixel of the window; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_flat_new(
    window: *const DeepcutWindow,
    names: *const *const std::ffi::c_char,
    channel_count: usize,
    data: *const f32,
    out: *mut *mut DeepcutFlat,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let w: crate::Window = (*unsafe { reference(window, "window") }?).into();
        let names = unsafe { slice(names, channel_count, "names") }?
            .iter()
            .map(|&n| unsafe { text(n, "names") }.map(str::to_string))
            .collect::<CResult<Vec<_>>>()?;
        let n = w
            .pixel_count()?
            .checked_mul(channel_count)
            .ok_or_else(|| crate::Error::overflow("flat image size"))?;
        let values = unsafe { slice(data, n, "data") }?;
        let mut copy = crate::alloc::with_capacity(values.len())?;
        copy.extend_from_slice(values);
        let flat = crate::FlatImage::new(w, names, copy)?;
        unsafe { put_flat(out, Ok(flat)) }
    })
}

/// `deep` with the colour of `flat`: each sample's colour is its alpha times the flat
/// pixel's colour over the deep pixel's flattened alpha, so the result flattens to `flat`'s
/// colour to float rounding; `match_alpha` ≠ 0 first raises each pixel's alphas to one power
/// so that its flattened alpha is `flat`'s. Pixels that could not be matched are counted in
/// `*unmatched` (may be NULL).
///
/// # Safety
/// `deep` and `flat` are live; `opts` is NULL or valid; `out` is writable; `unmatched` is NULL
/// or writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_recolour(
    deep: *const DeepcutImage,
    flat: *const DeepcutFlat,
    match_alpha: u32,
    opts: *const DeepcutOptions,
    out: *mut *mut DeepcutImage,
    unmatched: *mut u64,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let d = unsafe { reference(deep, "deep") }?;
        let f = unsafe { reference(flat, "flat") }?;
        let o = unsafe { options(opts) }?;
        let r = ops::recolour(&d.image, &f.flat, match_alpha != 0, &o)?;
        if !unmatched.is_null() {
            unsafe { super::write(unmatched, r.unmatched as u64, "unmatched") }?;
        }
        unsafe { put_deep(out, Ok(r.image)) }
    })
}

/// `image` (point samples) resized to `width` × `height` pixels with `filter`
/// (`DeepcutFilter`): each output pixel's accumulated functions are the weighted sum of its
/// footprint's, so its flatten is the resized flatten; the data window keeps its origin.
/// Volume samples are resized when the image is read linear; exponential volumes are refused
/// (`DEEPCUT_STATUS_UNSUPPORTED`).
///
/// # Safety
/// `image` is live; `opts` is NULL or valid; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_resize(
    image: *const DeepcutImage,
    width: u32,
    height: u32,
    filter: u32,
    opts: *const DeepcutOptions,
    out: *mut *mut DeepcutImage,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let img = unsafe { reference(image, "image") }?;
        let o = unsafe { options(opts) }?;
        let f = filter_of(filter)?;
        let r = ops::resize(&img.image, width as usize, height as usize, f, &o);
        unsafe { put_deep(out, r) }
    })
}

/// [`deepcut_resize`], and in `*max_error` (may be NULL) the error of clamping a filter's
/// negative lobes at 0: the largest |difference|, over every output pixel and flattened
/// channel but depths, between the flattened result and the true filter applied to the
/// flattened input (0 for box, triangle and gaussian, whose deep resize is exact).
///
/// # Safety
/// `image` is live; `opts` is NULL or valid; `out` is writable; `max_error` is NULL or
/// writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_resize_with_error(
    image: *const DeepcutImage,
    width: u32,
    height: u32,
    filter: u32,
    opts: *const DeepcutOptions,
    out: *mut *mut DeepcutImage,
    max_error: *mut f64,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let img = unsafe { reference(image, "image") }?;
        let o = unsafe { options(opts) }?;
        let f = filter_of(filter)?;
        let r = ops::resize_with_report(&img.image, width as usize, height as usize, f, &o)?;
        if !max_error.is_null() {
            unsafe { super::write(max_error, r.clamp_error, "max_error") }?;
        }
        unsafe { put_deep(out, Ok(r.image)) }
    })
}
