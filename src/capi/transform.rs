//! Transforms from C: moves by whole pixels, by fractions of a pixel and in depth, in memory
//! and file to file.

use super::file_ops::put;
use super::file_options::{
    file_options, monitor, DeepcutFileOptions, DeepcutFileSummary, DeepcutProgressCallback,
};
use super::image::DeepcutImage;
use super::ops::put_deep;
use super::status::{guard, DeepcutStatus};
use super::types::filter_of;
use super::types::DeepcutOptions;
use super::{need, options, reference, text};
use std::ffi::{c_char, c_void};

/// `image` moved by (`dx`, `dy`) whole pixels: every sample as it was, the data window
/// shifted.
///
/// # Safety
/// `image` is live; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_translate(
    image: *const DeepcutImage,
    dx: i32,
    dy: i32,
    out: *mut *mut DeepcutImage,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let img = unsafe { reference(image, "image") }?;
        unsafe { put_deep(out, crate::ops::translate(&img.image, dx, dy)) }
    })
}

/// `image` moved by (`dx`, `dy`) pixels, resampled with `filter` (`DeepcutFilter`: box,
/// triangle or gaussian, whose weights are not negative): each output pixel's accumulated
/// functions are the weighted sum of its footprint's, so the flatten of the result is the
/// same move of the flatten, to float rounding; outside the input is empty. Whole amounts
/// give `deepcut_translate`'s exact result. Volumes are resampled when read linear;
/// exponential volumes are refused (`DEEPCUT_STATUS_UNSUPPORTED`).
///
/// # Safety
/// `image` is live; `opts` is NULL or valid; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_translate_filtered(
    image: *const DeepcutImage,
    dx: f64,
    dy: f64,
    filter: u32,
    opts: *const DeepcutOptions,
    out: *mut *mut DeepcutImage,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let img = unsafe { reference(image, "image") }?;
        let o = unsafe { options(opts) }?;
        let f = filter_of(filter)?;
        let r = crate::ops::translate_filtered(&img.image, dx, dy, f, &o);
        unsafe { put_deep(out, r) }
    })
}

/// `image` with every depth `z` (and `ZBack`) made `z * scale + offset`, alphas and colours as
/// they were: its flatten changes in depth only. `scale` must be a finite number above 0,
/// `offset` finite (else `DEEPCUT_STATUS_INVALID_ARGUMENT`).
///
/// # Safety
/// `image` is live; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_depth_transform(
    image: *const DeepcutImage,
    scale: f64,
    offset: f64,
    out: *mut *mut DeepcutImage,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let img = unsafe { reference(image, "image") }?;
        let r = crate::ops::depth_transform(&img.image, scale, offset);
        unsafe { put_deep(out, r) }
    })
}

/// Moves the deep file `input` by (`dx`, `dy`) pixels into `output`: by whole pixels a block
/// of rows at a time, every sample bit for bit; by a fraction of a pixel resampled with
/// `filter` (as `deepcut_translate_filtered`), the image held whole in memory.
///
/// # Safety
/// As `deepcut_file_flatten`.
#[no_mangle]
pub unsafe extern "C" fn deepcut_file_translate(
    input: *const c_char,
    dx: f64,
    dy: f64,
    filter: u32,
    output: *const c_char,
    options: *const DeepcutFileOptions,
    callback: DeepcutProgressCallback,
    user_data: *mut c_void,
    summary: *mut DeepcutFileSummary,
) -> DeepcutStatus {
    guard(|| {
        let (input, output) = unsafe { (text(input, "input")?, text(output, "output")?) };
        let filter = filter_of(filter)?;
        let fo = unsafe { file_options(options) }?;
        let m = &mut monitor(callback, user_data);
        let s = crate::files::translate(input, dx, dy, filter, output, &fo, m)?;
        unsafe { put(summary, DeepcutFileSummary::of(&s)) }
    })
}

/// Makes every depth of the deep file `input` `z * scale + offset` into `output`, a block of
/// rows at a time.
///
/// # Safety
/// As `deepcut_file_flatten`.
#[no_mangle]
pub unsafe extern "C" fn deepcut_file_depth_transform(
    input: *const c_char,
    scale: f64,
    offset: f64,
    output: *const c_char,
    options: *const DeepcutFileOptions,
    callback: DeepcutProgressCallback,
    user_data: *mut c_void,
    summary: *mut DeepcutFileSummary,
) -> DeepcutStatus {
    guard(|| {
        let (input, output) = unsafe { (text(input, "input")?, text(output, "output")?) };
        let fo = unsafe { file_options(options) }?;
        let m = &mut monitor(callback, user_data);
        let s = crate::files::depth_transform(input, scale, offset, output, &fo, m)?;
        unsafe { put(summary, DeepcutFileSummary::of(&s)) }
    })
}
