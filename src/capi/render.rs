//! The render-time compositor from C: a mutable handle fed fragments front to back (or in any
//! order), finished into a flat image and, optionally, deep element and holdout images.

use super::flat::DeepcutFlat;
use super::image::DeepcutImage;
use super::status::{guard, CError, DeepcutStatus};
use super::{need, reference, slice, text, write};
use crate::error::Error;
use crate::render::{Alpha, Arrival, Compositor};
use std::ffi::c_char;
use std::sync::{Mutex, MutexGuard};

/// A streaming compositor. Unlike images it is mutable; it may still be shared between
/// threads: every call on it takes its lock, so calls on one compositor run one at a time.
pub struct DeepcutCompositor(Mutex<Compositor>);

impl DeepcutCompositor {
    /// The compositor, once the calls of other threads on it are over. A call that panicked
    /// while holding it (turned into a status) leaves it as that call left it.
    pub(crate) fn lock(&self) -> MutexGuard<'_, Compositor> {
        self.0
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }
}

/// Makes a compositor for `width`×`height` pixels of `subpixels`² subpixels with the named
/// premultiplied colour channels. `unsorted` ≠ 0: fragments may come in any order (they are
/// kept and sorted at the end); `record` ≠ 0: keep every fragment for
/// `deepcut_compositor_finish_deep`.
///
/// # Safety
/// `colour_names` holds `colour_count` NUL-terminated strings; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_compositor_new(
    width: u32,
    height: u32,
    subpixels: u32,
    colour_names: *const *const c_char,
    colour_count: usize,
    unsorted: u32,
    record: u32,
    out: *mut *mut DeepcutCompositor,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let names = unsafe { slice(colour_names, colour_count, "colour_names") }?
            .iter()
            .map(|&p| unsafe { text(p, "colour name") })
            .collect::<Result<Vec<_>, CError>>()?;
        let arrival = if unsorted != 0 {
            Arrival::Unsorted
        } else {
            Arrival::FrontToBack
        };
        let c = Compositor::new(width, height, subpixels, &names, arrival, record != 0)?;
        let handle = Box::new(DeepcutCompositor(Mutex::new(c)));
        unsafe { write(out, Box::into_raw(handle), "out") }
    })
}

/// Adds a fragment at subpixel (`sx`, `sy`) of pixel (`x`, `y`): depth, `colour_count`
/// premultiplied colours, `alpha_count` alphas (1: mono, 3: R, G, B), and `cutout` ≠ 0 for a
/// fragment that only holds out.
///
/// # Safety
/// `compositor` is live; `colour` and `alpha` hold their counts.
#[no_mangle]
pub unsafe extern "C" fn deepcut_compositor_add(
    compositor: *mut DeepcutCompositor,
    x: u32,
    y: u32,
    sx: u32,
    sy: u32,
    z: f32,
    colour: *const f32,
    colour_count: usize,
    alpha: *const f32,
    alpha_count: usize,
    cutout: u32,
) -> DeepcutStatus {
    guard(|| {
        let c = unsafe { reference(compositor, "compositor") }?;
        let colour = unsafe { slice(colour, colour_count, "colour") }?;
        let a = match unsafe { slice(alpha, alpha_count, "alpha") }? {
            [m] => Alpha::Mono(*m),
            [r, g, b] => Alpha::Rgb([*r, *g, *b]),
            _ => {
                return Err(Error::invalid_argument("alpha_count must be 1 or 3").into());
            }
        };
        c.lock().add(x, y, sx, sy, z, colour, a, cutout != 0)?;
        Ok(())
    })
}

/// Finishes into a flat image (colours, `A`, `AR`, `AG`, `AB`); the compositor stays usable
/// for `deepcut_compositor_finish_deep`.
///
/// # Safety
/// `compositor` is live; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_compositor_finish(
    compositor: *mut DeepcutCompositor,
    out: *mut *mut DeepcutFlat,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let c = unsafe { reference(compositor, "compositor") }?;
        let flat = c.lock().finish()?;
        unsafe { write(out, DeepcutFlat::boxed(flat), "out") }
    })
}

/// The recorded fragments as deep images at subpixel resolution: the elements and the
/// holdouts, so the cutout can be redone with `deepcut_cutout` (needs `record`).
///
/// # Safety
/// `compositor` is live; `elements` and `holdouts` are writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_compositor_finish_deep(
    compositor: *const DeepcutCompositor,
    elements: *mut *mut DeepcutImage,
    holdouts: *mut *mut DeepcutImage,
) -> DeepcutStatus {
    guard(|| {
        need(elements, "elements")?;
        need(holdouts, "holdouts")?;
        let c = unsafe { reference(compositor, "compositor") }?;
        let (e, h) = c.lock().finish_deep()?;
        unsafe { write(elements, DeepcutImage::boxed(e), "elements") }?;
        unsafe { write(holdouts, DeepcutImage::boxed(h), "holdouts") }
    })
}

/// The recorded fragments as deep images at pixel resolution with OpenDCX subpixel masks
/// (UINT channels `deepabuf.sp1`, `deepabuf.sp2`): the elements and the holdouts, each
/// fragment a sample covering its subpixel (the same fragment in several subpixels of a pixel
/// one sample). `deepcut_cutout` composites them per subpixel into
/// `deepcut_compositor_finish`'s pixels (needs `record`, and subpixels per side dividing 8).
///
/// # Safety
/// `compositor` is live; `elements` and `holdouts` are writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_compositor_finish_deep_masked(
    compositor: *const DeepcutCompositor,
    elements: *mut *mut DeepcutImage,
    holdouts: *mut *mut DeepcutImage,
) -> DeepcutStatus {
    guard(|| {
        need(elements, "elements")?;
        need(holdouts, "holdouts")?;
        let c = unsafe { reference(compositor, "compositor") }?;
        let (e, h) = c.lock().finish_deep_masked()?;
        unsafe { write(elements, DeepcutImage::boxed(e), "elements") }?;
        unsafe { write(holdouts, DeepcutImage::boxed(h), "holdouts") }
    })
}

/// Frees a compositor; NULL is a no-op.
///
/// # Safety
/// `compositor` is NULL or came from deepcut and is not used again.
#[no_mangle]
pub unsafe extern "C" fn deepcut_compositor_free(compositor: *mut DeepcutCompositor) {
    if !compositor.is_null() {
        drop(unsafe { Box::from_raw(compositor) });
    }
}
