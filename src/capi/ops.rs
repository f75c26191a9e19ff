//! The operations: flatten, merge, cutout, tidy and the general composite.

use super::flat::DeepcutFlat;
use super::image::DeepcutImage;
use super::status::{guard, CError, CResult, DeepcutStatus};
use super::types::{part, DeepcutOptions};
use super::{need, options, reference, slice, write};
use crate::engine::Part;
use crate::image::DeepImage;
use crate::ops;

/// The images behind an array of handles; every handle must be non-NULL.
pub(crate) unsafe fn images<'a>(
    p: *const *const DeepcutImage,
    n: usize,
    what: &'static str,
) -> CResult<Vec<&'a DeepImage>> {
    unsafe { slice(p, n, what) }?
        .iter()
        .map(|&h| unsafe { reference(h, what) }.map(|i| &i.image))
        .collect()
}

/// Inputs with their parts (`DeepcutPart` values).
pub(crate) unsafe fn parts<'a>(
    p: *const *const DeepcutImage,
    roles: *const u32,
    n: usize,
) -> CResult<Vec<(&'a DeepImage, Part)>> {
    let imgs = unsafe { images(p, n, "images") }?;
    let roles = unsafe { slice(roles, n, "parts") }?;
    imgs.into_iter()
        .zip(roles)
        .map(|(i, &r)| Ok((i, part(r)?)))
        .collect()
}

pub(crate) unsafe fn put_flat(
    out: *mut *mut DeepcutFlat,
    f: crate::Result<crate::FlatImage>,
) -> CResult<()> {
    let f = f.map_err(CError::from)?;
    unsafe { write(out, DeepcutFlat::boxed(f), "out") }
}

pub(crate) unsafe fn put_deep(
    out: *mut *mut DeepcutImage,
    d: crate::Result<DeepImage>,
) -> CResult<()> {
    let d = d.map_err(CError::from)?;
    unsafe { write(out, DeepcutImage::boxed(d), "out") }
}

/// Flattens one deep image.
///
/// # Safety
/// `image` is a live image; `opts` is NULL or valid; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_flatten(
    image: *const DeepcutImage,
    opts: *const DeepcutOptions,
    out: *mut *mut DeepcutFlat,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let img = unsafe { reference(image, "image") }?;
        let o = unsafe { options(opts) }?;
        unsafe { put_flat(out, ops::flatten(&img.image, &o)) }
    })
}

/// Merges `count` deep images into one tidy deep image (seed eq. 2).
///
/// # Safety
/// `images` holds `count` live images; `opts` is NULL or valid; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_merge(
    images: *const *const DeepcutImage,
    count: usize,
    opts: *const DeepcutOptions,
    out: *mut *mut DeepcutImage,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let imgs = unsafe { self::images(images, count, "images") }?;
        let o = unsafe { options(opts) }?;
        unsafe { put_deep(out, ops::merge(&imgs, &o)) }
    })
}

/// Merges `count` deep images straight to a flat image.
///
/// # Safety
/// As `deepcut_merge`.
#[no_mangle]
pub unsafe extern "C" fn deepcut_merge_flat(
    images: *const *const DeepcutImage,
    count: usize,
    opts: *const DeepcutOptions,
    out: *mut *mut DeepcutFlat,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let imgs = unsafe { self::images(images, count, "images") }?;
        let o = unsafe { options(opts) }?;
        unsafe { put_flat(out, ops::merge_flat(&imgs, &o)) }
    })
}

/// The flat cutout of `image` by `holdout_count` holdout images (seed eq. 1).
///
/// # Safety
/// `image` and the holdouts are live images; `opts` is NULL or valid; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_cutout(
    image: *const DeepcutImage,
    holdouts: *const *const DeepcutImage,
    holdout_count: usize,
    opts: *const DeepcutOptions,
    out: *mut *mut DeepcutFlat,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let img = unsafe { reference(image, "image") }?;
        let hs = unsafe { images(holdouts, holdout_count, "holdouts") }?;
        let o = unsafe { options(opts) }?;
        unsafe { put_flat(out, ops::cutout(&img.image, &hs, &o)) }
    })
}

/// The deep cutout: a deep image whose accumulated functions are the cutout's; it flattens to
/// `deepcut_cutout`'s result.
///
/// # Safety
/// As `deepcut_cutout`.
#[no_mangle]
pub unsafe extern "C" fn deepcut_cutout_deep(
    image: *const DeepcutImage,
    holdouts: *const *const DeepcutImage,
    holdout_count: usize,
    opts: *const DeepcutOptions,
    out: *mut *mut DeepcutImage,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let img = unsafe { reference(image, "image") }?;
        let hs = unsafe { images(holdouts, holdout_count, "holdouts") }?;
        let o = unsafe { options(opts) }?;
        unsafe { put_deep(out, ops::cutout_deep(&img.image, &hs, &o)) }
    })
}

/// Sorts every pixel and combines coincident samples by the coincidence policy.
///
/// # Safety
/// `image` is a live image; `opts` is NULL or valid; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_tidy(
    image: *const DeepcutImage,
    opts: *const DeepcutOptions,
    out: *mut *mut DeepcutImage,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let img = unsafe { reference(image, "image") }?;
        let o = unsafe { options(opts) }?;
        unsafe { put_deep(out, ops::tidy(&img.image, &o)) }
    })
}

/// The general composite to flat: `parts[i]` (a `DeepcutPart`) says whether `images[i]` is
/// seen or only holds out.
///
/// # Safety
/// `images` and `parts` hold `count` entries; `opts` is NULL or valid; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_composite(
    images: *const *const DeepcutImage,
    parts: *const u32,
    count: usize,
    opts: *const DeepcutOptions,
    out: *mut *mut DeepcutFlat,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let inputs = unsafe { self::parts(images, parts, count) }?;
        let o = unsafe { options(opts) }?;
        unsafe { put_flat(out, ops::composite_flat(&inputs, &o)) }
    })
}

/// The general composite to a deep image (see `deepcut_composite`).
///
/// # Safety
/// As `deepcut_composite`.
#[no_mangle]
pub unsafe extern "C" fn deepcut_composite_deep(
    images: *const *const DeepcutImage,
    parts: *const u32,
    count: usize,
    opts: *const DeepcutOptions,
    out: *mut *mut DeepcutImage,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let inputs = unsafe { self::parts(images, parts, count) }?;
        let o = unsafe { options(opts) }?;
        unsafe { put_deep(out, ops::composite_deep(&inputs, &o)) }
    })
}

/// Composites one pixel in double precision, before any rounding to float: for conformance
/// tests and callers that want the engine's full precision. `names[i]` (a flat channel name:
/// a colour, `A`, `AR`, `AG`, `AB` or `Z`) goes to `values[i]`.
///
/// # Safety
/// `images` and `parts` hold `count` entries; `names` and `values` hold `name_count` entries;
/// `opts` is NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn deepcut_composite_pixel(
    images: *const *const DeepcutImage,
    parts: *const u32,
    count: usize,
    x: i32,
    y: i32,
    opts: *const DeepcutOptions,
    names: *const *const std::ffi::c_char,
    name_count: usize,
    values: *mut f64,
) -> DeepcutStatus {
    guard(|| {
        if name_count > 0 {
            need(values, "values")?;
        }
        let inputs = unsafe { self::parts(images, parts, count) }?;
        let o = unsafe { options(opts) }?;
        let names = unsafe { slice(names, name_count, "names") }?;
        let px = ops::composite_pixel_f64(&inputs, x, y, &o)?;
        let mut got = Vec::with_capacity(names.len());
        for &n in names {
            let name = unsafe { super::text(n, "name") }?;
            got.push(px.get(name).ok_or_else(|| {
                crate::Error::invalid_argument(format!("the composite has no channel {name}"))
            })?);
        }
        if got.is_empty() {
            return Ok(());
        }
        let out = unsafe { std::slice::from_raw_parts_mut(values, got.len()) };
        out.copy_from_slice(&got);
        Ok(())
    })
}

/// As `deepcut_composite_deep`, also writing to `*bound` the largest proven error inside any
/// stored volume sample (0 where the result is exact), which `opts->tolerance` keeps below the
/// tolerance by subdividing spans where f32 depths allow.
///
/// # Safety
/// As `deepcut_composite_deep`; `bound` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_composite_deep_bounded(
    images: *const *const DeepcutImage,
    parts: *const u32,
    count: usize,
    opts: *const DeepcutOptions,
    out: *mut *mut DeepcutImage,
    bound: *mut f64,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        need(bound, "bound")?;
        let inputs = unsafe { self::parts(images, parts, count) }?;
        let o = unsafe { options(opts) }?;
        let (image, b) = ops::composite_deep_bounded(&inputs, &o)?;
        unsafe { write(bound, b, "bound") }?;
        unsafe { write(out, DeepcutImage::boxed(image), "out") }
    })
}
