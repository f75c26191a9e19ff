//! Keymix from C: A where a flat mask is 1, B where it is 0, in memory and file to file.

use super::file_ops::put;
use super::file_options::{
    file_options, monitor, DeepcutFileOptions, DeepcutFileSummary, DeepcutProgressCallback,
};
use super::flat::DeepcutFlat;
use super::grade::channel_or_alpha;
use super::image::DeepcutImage;
use super::ops::put_deep;
use super::status::{guard, DeepcutStatus};
use super::{need, reference, text};
use crate::ops::Mask;
use std::ffi::{c_char, c_void};
use std::path::Path;

/// `a` where channel `mask_channel` (NULL: `A`) of `mask` is 1, `b` where it is 0; in
/// between, the pixel holds the samples of both, A's alphas and colours weighted by the mask
/// `m` and B's by `1 - m`. Samples are copied bit for bit where the mask is 0 or 1. The images
/// need the same channels; the result spans the union of their windows, which the mask's
/// window must hold; mask values lie within 0 to 1.
///
/// # Safety
/// `a`, `b` and `mask` are live; `mask_channel` is NULL or NUL-terminated; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_keymix(
    a: *const DeepcutImage,
    b: *const DeepcutImage,
    mask: *const DeepcutFlat,
    mask_channel: *const c_char,
    out: *mut *mut DeepcutImage,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let a = unsafe { reference(a, "a") }?;
        let b = unsafe { reference(b, "b") }?;
        let f = unsafe { reference(mask, "mask") }?;
        let m = Mask {
            image: &f.flat,
            channel: unsafe { channel_or_alpha(mask_channel) }?,
        };
        unsafe { put_deep(out, crate::ops::keymix(&a.image, &b.image, m)) }
    })
}

/// Mixes the deep files `a` and `b` by channel `mask_channel` (NULL: `A`) of the flat file
/// `mask` into `output`, both inputs a block of rows at a time; the mask of A's frame
/// (display window), covering both data windows.
///
/// # Safety
/// Paths are NUL-terminated; `mask_channel` is NULL or NUL-terminated; as
/// `deepcut_file_flatten` otherwise.
#[no_mangle]
pub unsafe extern "C" fn deepcut_file_keymix(
    a: *const c_char,
    b: *const c_char,
    mask: *const c_char,
    mask_channel: *const c_char,
    output: *const c_char,
    options: *const DeepcutFileOptions,
    callback: DeepcutProgressCallback,
    user_data: *mut c_void,
    summary: *mut DeepcutFileSummary,
) -> DeepcutStatus {
    guard(|| {
        let (a, b) = unsafe { (text(a, "a")?, text(b, "b")?) };
        let (mask, output) = unsafe { (text(mask, "mask")?, text(output, "output")?) };
        let channel = unsafe { channel_or_alpha(mask_channel) }?;
        let fo = unsafe { file_options(options) }?;
        let m = &mut monitor(callback, user_data);
        let s = crate::files::keymix(a, b, Path::new(mask), channel, output, &fo, m)?;
        unsafe { put(summary, DeepcutFileSummary::of(&s)) }
    })
}
