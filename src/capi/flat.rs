//! Flat image handles: inspection and reading channels out.

use super::status::{guard, DeepcutStatus};
use super::types::DeepcutWindow;
use super::{need, reference, text, write};
use crate::error::Error;
use crate::flat::FlatImage;
use std::ffi::{c_char, CString};

/// An immutable flat image.
pub struct DeepcutFlat {
    pub(crate) flat: FlatImage,
    names: Vec<CString>,
}

impl DeepcutFlat {
    /// Wraps `flat` with NUL-terminated copies of its channel names.
    pub(crate) fn boxed(flat: FlatImage) -> *mut DeepcutFlat {
        let names = flat
            .channel_names()
            .iter()
            .map(|n| CString::new(n.replace('\0', " ")).unwrap_or_default())
            .collect();
        Box::into_raw(Box::new(DeepcutFlat { flat, names }))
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
        let name = f.names.get(index).ok_or_else(|| {
            Error::invalid_argument(format!(
                "channel index {index} out of range ({} channels)",
                f.names.len()
            ))
        })?;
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
        let (w, h) = (f.window().width(), f.window().height());
        if w * h == 0 {
            return Ok(());
        }
        need(out, "out")?;
        let xs = if x_stride == 0 { 4 } else { x_stride };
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
        let n = f.channel_names().len();
        for y in 0..h {
            for x in 0..w {
                let v = f.data()[(y * w + x) * n + c];
                unsafe {
                    out.cast::<u8>()
                        .offset(x as isize * xs + y as isize * ys)
                        .cast::<f32>()
                        .write_unaligned(v)
                };
            }
        }
        Ok(())
    })
}
