//! Flat image handles: inspection and reading channels out, float channels and id (UINT)
//! channels.

use super::status::{guard, CResult, DeepcutStatus};
use super::types::DeepcutWindow;
use super::{need, reference, text, write};
use crate::error::{Error, Result};
use crate::flat::FlatImage;
use std::ffi::{c_char, CString};

/// An immutable flat image.
pub struct DeepcutFlat {
    pub(crate) flat: FlatImage,
    names: Vec<CString>,
    id_names: Vec<CString>,
}

/// NUL-terminated copies of `names`.
fn c_names(names: &[String]) -> Vec<CString> {
    names
        .iter()
        .map(|n| CString::new(n.replace('\0', " ")).unwrap_or_default())
        .collect()
}

impl DeepcutFlat {
    /// Wraps `flat` with NUL-terminated copies of its channel names.
    pub(crate) fn boxed(flat: FlatImage) -> *mut DeepcutFlat {
        let names = c_names(flat.channel_names());
        let id_names = c_names(flat.id_names());
        Box::into_raw(Box::new(DeepcutFlat {
            flat,
            names,
            id_names,
        }))
    }
}

/// Frees a flat image; NULL is a no-op.
///
/// # Safety
/// `flat` is NULL or came from deepcut and is not used again.
#[no_mangle]
pub unsafe extern "C" fn deepcut_flat_free(flat: *mut DeepcutFlat) {
    if !flat.is_null() {
        drop(unsafe { Box::from_raw(flat) });
    }
}

/// The data window.
///
/// # Safety
/// `flat` is a live flat image; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_flat_window(
    flat: *const DeepcutFlat,
    out: *mut DeepcutWindow,
) -> DeepcutStatus {
    guard(|| {
        let f = unsafe { reference(flat, "flat") }?;
        unsafe { write(out, f.flat.window().into(), "out") }
    })
}

/// The number of channels.
///
/// # Safety
/// `flat` is a live flat image; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_flat_channel_count(
    flat: *const DeepcutFlat,
    out: *mut usize,
) -> DeepcutStatus {
    guard(|| {
        let f = unsafe { reference(flat, "flat") }?;
        unsafe { write(out, f.flat.channel_names().len(), "out") }
    })
}

/// The name of channel `index`, NUL-terminated, living as long as the flat image.
///
/// # Safety
/// `flat` is a live flat image; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_flat_channel_name(
    flat: *const DeepcutFlat,
    index: usize,
    out: *mut *const c_char,
) -> DeepcutStatus {
    guard(|| {
        let f = unsafe { reference(flat, "flat") }?;
        let name = nth_name(&f.names, index, "channel")?;
        unsafe { write(out, name.as_ptr(), "out") }
    })
}

/// Copies channel `name` into `out`: the value of pixel (x, y) goes to byte offset
/// `(x - x_min) * x_stride + (y - y_min) * y_stride` (0 strides: tightly packed floats).
///
/// # Safety
/// `flat` is a live flat image; `out` has room for every pixel at the strides.
#[no_mangle]
pub unsafe extern "C" fn deepcut_flat_read(
    flat: *const DeepcutFlat,
    name: *const c_char,
    out: *mut f32,
    x_stride: isize,
    y_stride: isize,
) -> DeepcutStatus {
    guard(|| {
        let f = &unsafe { reference(flat, "flat") }?.flat;
        let name = unsafe { text(name, "name") }?;
        let c = f
            .channel_index(name)
            .ok_or_else(|| Error::invalid_argument(format!("no channel {name}")))?;
        let n = f.channel_names().len();
        unsafe { copy_plane(f.window(), f.data(), n, c, out, x_stride, y_stride) }
    })
}

/// The number of id (UINT) channels: those of the inputs, each holding the id of the
/// front-most visible sample per pixel (0 where nothing is seen). They are not among the
/// float channels.
///
/// # Safety
/// `flat` is a live flat image; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_flat_id_count(
    flat: *const DeepcutFlat,
    out: *mut usize,
) -> DeepcutStatus {
    guard(|| {
        let f = unsafe { reference(flat, "flat") }?;
        unsafe { write(out, f.id_names.len(), "out") }
    })
}

/// The name of id channel `index`, NUL-terminated, living as long as the flat image.
///
/// # Safety
/// `flat` is a live flat image; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_flat_id_name(
    flat: *const DeepcutFlat,
    index: usize,
    out: *mut *const c_char,
) -> DeepcutStatus {
    guard(|| {
        let f = unsafe { reference(flat, "flat") }?;
        let name = nth_name(&f.id_names, index, "id channel")?;
        unsafe { write(out, name.as_ptr(), "out") }
    })
}

/// Copies id channel `name` into `out` as 32-bit unsigned integers, placed as
/// `deepcut_flat_read` places floats (0 strides: tightly packed).
///
/// # Safety
/// `flat` is a live flat image; `out` has room for every pixel at the strides.
#[no_mangle]
pub unsafe extern "C" fn deepcut_flat_read_ids(
    flat: *const DeepcutFlat,
    name: *const c_char,
    out: *mut u32,
    x_stride: isize,
    y_stride: isize,
) -> DeepcutStatus {
    guard(|| {
        let f = &unsafe { reference(flat, "flat") }?.flat;
        let name = unsafe { text(name, "name") }?;
        let c = f
            .id_index(name)
            .ok_or_else(|| Error::invalid_argument(format!("no id channel {name}")))?;
        let n = f.id_names().len();
        unsafe { copy_plane(f.window(), f.ids(), n, c, out, x_stride, y_stride) }
    })
}

/// Copies channel `c` of the `n` interleaved per pixel in `values` over `window` to `out` at
/// the strides (0: tightly packed `T`s).
///
/// # Safety
/// `out` has room for every pixel at the strides.
unsafe fn copy_plane<T: Copy>(
    window: crate::window::Window,
    values: &[T],
    n: usize,
    c: usize,
    out: *mut T,
    x_stride: isize,
    y_stride: isize,
) -> CResult<()> {
    let (w, h) = (window.width(), window.height());
    if w * h == 0 {
        return Ok(());
    }
    need(out, "out")?;
    let xs = if x_stride == 0 {
        std::mem::size_of::<T>() as isize
    } else {
        x_stride
    };
    let ys = if y_stride == 0 {
        xs.checked_mul(w as isize)
            .ok_or_else(|| Error::overflow("y stride"))?
    } else {
        y_stride
    };
    let last = (w as isize - 1).checked_mul(xs).and_then(|a| {
        (h as isize - 1)
            .checked_mul(ys)
            .and_then(|b| a.checked_add(b))
    });
    if last.is_none() {
        return Err(Error::overflow("byte offset").into());
    }
    for y in 0..h {
        for x in 0..w {
            let v = values[(y * w + x) * n + c];
            unsafe {
                out.cast::<u8>()
                    .offset(x as isize * xs + y as isize * ys)
                    .cast::<T>()
                    .write_unaligned(v)
            };
        }
    }
    Ok(())
}

/// Name `index` of `names` (float or id channels, said as `kind` in the error).
fn nth_name<'a>(names: &'a [CString], index: usize, kind: &str) -> Result<&'a CString> {
    names.get(index).ok_or_else(|| {
        Error::invalid_argument(format!(
            "{kind} index {index} out of range ({} {kind}s)",
            names.len()
        ))
    })
}
