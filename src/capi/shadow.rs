//! Deep shadow maps from C: an immutable handle made from a deep image, a visibility image
//! read back from a file, a recording compositor or other maps, looked up at (x, y, z).

use super::image::DeepcutImage;
use super::render::DeepcutCompositor;
use super::status::{guard, CError, CResult, DeepcutStatus};
use super::types::{DeepcutOptions, DeepcutReduction, DeepcutWindow};
use super::{need, options, reference, slice, write};
use crate::error::Error;
use crate::shadow::ShadowMap;

/// A deep shadow map and the options (volume model) it is read with. Immutable: lookups may
/// run on many threads at once.
pub struct DeepcutShadowMap(pub(crate) ShadowMap);

unsafe fn put_map(out: *mut *mut DeepcutShadowMap, m: crate::Result<ShadowMap>) -> CResult<()> {
    let m = m.map_err(CError::from)?;
    unsafe { write(out, Box::into_raw(Box::new(DeepcutShadowMap(m))), "out") }
}

/// Writes `t` to `out[0..3]`.
unsafe fn put_rgb(out: *mut f64, t: [f64; 3]) -> CResult<()> {
    if out.is_null() {
        return Err(CError::Null("out_rgb"));
    }
    unsafe { std::slice::from_raw_parts_mut(out, 3) }.copy_from_slice(&t);
    Ok(())
}

/// The shadow map of a deep image (what a light sees): its visibility, tidied; colour is
/// dropped. `options` (NULL: defaults) holds the volume model lookups use.
///
/// # Safety
/// `image` is a live image; `options` is NULL or valid; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_shadow_from_image(
    image: *const DeepcutImage,
    options: *const DeepcutOptions,
    out: *mut *mut DeepcutShadowMap,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let img = unsafe { reference(image, "image") }?;
        let o = unsafe { self::options(options) }?;
        unsafe { put_map(out, ShadowMap::from_image(&img.image, &o)) }
    })
}

/// A map from an image that already holds visibility (a shadow map read back with
/// `deepcut_read_exr`), taken as it is. Files do not record the volume model: pass the one
/// the map was made with in `options`.
///
/// # Safety
/// `image` is a live image; `options` is NULL or valid; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_shadow_from_visibility(
    image: *const DeepcutImage,
    options: *const DeepcutOptions,
    out: *mut *mut DeepcutShadowMap,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let img = unsafe { reference(image, "image") }?;
        let o = unsafe { self::options(options) }?;
        unsafe { put_map(out, ShadowMap::from_visibility(img.image.clone(), &o)) }
    })
}

/// The map of every fragment a compositor made with `record` ≠ 0 was fed (elements and
/// holdouts alike occlude the light), at subpixel resolution.
///
/// # Safety
/// `compositor` is live; `options` is NULL or valid; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_shadow_from_compositor(
    compositor: *const DeepcutCompositor,
    options: *const DeepcutOptions,
    out: *mut *mut DeepcutShadowMap,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let c = unsafe { reference(compositor, "compositor") }?;
        let o = unsafe { self::options(options) }?;
        unsafe { put_map(out, ShadowMap::from_compositor(&c.lock(), &o)) }
    })
}

/// Merges `count` ≥ 1 maps: transmittances multiply at every depth.
///
/// # Safety
/// `maps` holds `count` live maps; `options` is NULL or valid; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_shadow_merge(
    maps: *const *const DeepcutShadowMap,
    count: usize,
    options: *const DeepcutOptions,
    out: *mut *mut DeepcutShadowMap,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        if count == 0 {
            return Err(Error::invalid_argument("merging needs at least one map").into());
        }
        let maps = unsafe { slice(maps, count, "maps") }?
            .iter()
            .map(|&m| unsafe { reference(m, "maps") }.map(|m| &m.0))
            .collect::<CResult<Vec<_>>>()?;
        let o = unsafe { self::options(options) }?;
        unsafe { put_map(out, ShadowMap::merge(&maps, &o)) }
    })
}

/// The map with fewer samples, its transmittance within `tolerance` (finite, > 0) of the
/// original's at every depth; it is read with the linear model whatever the original's.
/// `report` (may be NULL) receives the samples in and out and the verified error.
///
/// # Safety
/// `map` is live; `out` is writable; `report` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_shadow_compress(
    map: *const DeepcutShadowMap,
    tolerance: f64,
    out: *mut *mut DeepcutShadowMap,
    report: *mut DeepcutReduction,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let m = unsafe { reference(map, "map") }?;
        let (compressed, r) = m.0.compress(tolerance)?;
        if !report.is_null() {
            unsafe { write(report, r.into(), "report") }?;
        }
        unsafe { put_map(out, Ok(compressed)) }
    })
}

/// Transmittance (R, G, B; equal for a mono map) at depth `z` through pixel (`x`, `y`) into
/// `out_rgb[0..3]`: 1 outside the window; points at `z` count. A NaN `z` is
/// DEEPCUT_STATUS_INVALID_VALUE.
///
/// # Safety
/// `map` is live; `out_rgb` has room for 3 values.
#[no_mangle]
pub unsafe extern "C" fn deepcut_shadow_transmittance(
    map: *const DeepcutShadowMap,
    x: i32,
    y: i32,
    z: f32,
    out_rgb: *mut f64,
) -> DeepcutStatus {
    guard(|| {
        let m = unsafe { reference(map, "map") }?;
        need(out_rgb, "out_rgb")?;
        let t = m.0.transmittance(x, y, z)?;
        unsafe { put_rgb(out_rgb, t) }
    })
}

/// Bilinear (percentage-closer) lookup at continuous coordinates (`u`, `v`), pixel (x, y)
/// covering [x, x+1) × [y, y+1), into `out_rgb[0..3]`. Non-finite `u`, `v` or NaN `z` is
/// DEEPCUT_STATUS_INVALID_VALUE.
///
/// # Safety
/// `map` is live; `out_rgb` has room for 3 values.
#[no_mangle]
pub unsafe extern "C" fn deepcut_shadow_filtered(
    map: *const DeepcutShadowMap,
    u: f64,
    v: f64,
    z: f32,
    out_rgb: *mut f64,
) -> DeepcutStatus {
    guard(|| {
        let m = unsafe { reference(map, "map") }?;
        need(out_rgb, "out_rgb")?;
        let t = m.0.filtered(u, v, z)?;
        unsafe { put_rgb(out_rgb, t) }
    })
}

/// `count` lookups at (`x[i]`, `y[i]`, `z[i]`) in parallel (the map's `threads`), R, G, B of
/// lookup i into `out_rgb[3i..3i+3]`. Nothing is written when some `z[i]` is NaN.
///
/// # Safety
/// `map` is live; `x`, `y`, `z` hold `count` values; `out_rgb` has room for `3 * count`.
#[no_mangle]
pub unsafe extern "C" fn deepcut_shadow_lookup_many(
    map: *const DeepcutShadowMap,
    x: *const i32,
    y: *const i32,
    z: *const f32,
    count: usize,
    out_rgb: *mut f64,
) -> DeepcutStatus {
    guard(|| {
        let m = unsafe { reference(map, "map") }?;
        let (xs, ys, zs) = unsafe {
            (
                slice(x, count, "x")?,
                slice(y, count, "y")?,
                slice(z, count, "z")?,
            )
        };
        if count == 0 {
            return Ok(());
        }
        need(out_rgb, "out_rgb")?;
        count
            .checked_mul(3 * std::mem::size_of::<f64>())
            .filter(|&b| b <= isize::MAX as usize)
            .ok_or_else(|| Error::overflow("out_rgb size"))?;
        let mut queries = crate::alloc::with_capacity(count)?;
        queries.extend((0..count).map(|i| (xs[i], ys[i], zs[i])));
        let out = unsafe { std::slice::from_raw_parts_mut(out_rgb.cast::<[f64; 3]>(), count) };
        m.0.transmittance_many(&queries, out)?;
        Ok(())
    })
}

/// A copy of the map's visibility as a deep image (Z, ZBack when present, A or AR/AG/AB), for
/// `deepcut_write_exr`.
///
/// # Safety
/// `map` is live; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_shadow_image(
    map: *const DeepcutShadowMap,
    out: *mut *mut DeepcutImage,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let m = unsafe { reference(map, "map") }?;
        unsafe { write(out, DeepcutImage::boxed(m.0.image().clone()), "out") }
    })
}

/// The map's pixel window.
///
/// # Safety
/// `map` is live; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_shadow_window(
    map: *const DeepcutShadowMap,
    out: *mut DeepcutWindow,
) -> DeepcutStatus {
    guard(|| {
        let m = unsafe { reference(map, "map") }?;
        unsafe { write(out, m.0.window().into(), "out") }
    })
}

/// Frees a map; NULL is a no-op.
///
/// # Safety
/// `map` is NULL or came from deepcut and is not used again.
#[no_mangle]
pub unsafe extern "C" fn deepcut_shadow_free(map: *mut DeepcutShadowMap) {
    if !map.is_null() {
        drop(unsafe { Box::from_raw(map) });
    }
}
