//! Grade by depth from C, in memory and file to file.

use super::file_ops::put;
use super::file_options::{
    file_options, monitor, DeepcutFileOptions, DeepcutFileSummary, DeepcutProgressCallback,
};
use super::flat::DeepcutFlat;
use super::image::DeepcutImage;
use super::ops::put_deep;
use super::status::{guard, CResult, DeepcutStatus};
use super::types::DeepcutOptions;
use super::{need, options, reference, text, write};
use crate::ops::{Grade, Mask};
use std::ffi::{c_char, c_void};
use std::path::Path;

/// A colour correction by depth (`deepcut_grade`): per sample, saturation, gain, offset and
/// gamma on the colour unpremultiplied by the sample's alpha, premultiplied back, alpha
/// untouched; limited to `[near, far)` with ramps of the given widths in front and behind
/// (volumes across an edge cut there), weighted by a mask and `mix`. Fill with
/// `deepcut_grade_default` (a grade that changes nothing, everywhere) and change fields.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct DeepcutGrade {
    /// R, G, B: multiplies the unpremultiplied colour (default 1).
    pub gain: [f32; 3],
    /// R, G, B: added after the gain (default 0).
    pub offset: [f32; 3],
    /// R, G, B: the result `v` becomes `v^(1/gamma)` where positive (default 1; above 0).
    pub gamma: [f32; 3],
    /// Around Rec. 709 luma, before the gain (default 1: unchanged; 0: grey).
    pub saturation: f32,
    /// The range graded in full, `[near, far)` (default -infinity to +infinity).
    pub near: f32,
    /// The far end of the range, not included.
    pub far: f32,
    /// The width of the ramp in front of `near`, over which the grade rises from 0 (default 0).
    pub near_ramp: f32,
    /// The width of the ramp behind `far`, over which it falls back to 0 (default 0).
    pub far_ramp: f32,
    /// How much of the grade to apply, 0 to 1 (default 1).
    pub mix: f32,
}

impl From<Grade> for DeepcutGrade {
    fn from(g: Grade) -> Self {
        DeepcutGrade {
            gain: g.gain,
            offset: g.offset,
            gamma: g.gamma,
            saturation: g.saturation,
            near: g.near,
            far: g.far,
            near_ramp: g.near_ramp,
            far_ramp: g.far_ramp,
            mix: g.mix,
        }
    }
}

impl From<DeepcutGrade> for Grade {
    fn from(g: DeepcutGrade) -> Self {
        Grade {
            gain: g.gain,
            offset: g.offset,
            gamma: g.gamma,
            saturation: g.saturation,
            near: g.near,
            far: g.far,
            near_ramp: g.near_ramp,
            far_ramp: g.far_ramp,
            mix: g.mix,
        }
    }
}

/// The mask channel named `p`, `A` when NULL.
pub(crate) unsafe fn channel_or_alpha<'a>(p: *const c_char) -> CResult<&'a str> {
    match p.is_null() {
        true => Ok("A"),
        false => unsafe { text(p, "mask_channel") },
    }
}

/// Writes the grade that changes nothing (gain 1, offset 0, gamma 1, saturation 1, every
/// depth, mix 1) to `out`.
///
/// # Safety
/// `out` is NULL or points to writable memory for one `DeepcutGrade`.
#[no_mangle]
pub unsafe extern "C" fn deepcut_grade_default(out: *mut DeepcutGrade) -> DeepcutStatus {
    guard(|| unsafe { write(out, Grade::default().into(), "out") })
}

/// `image` graded by `*grade` (see `DeepcutGrade`), weighted per pixel by channel
/// `mask_channel` (NULL: `A`) of `mask` when it is not NULL: the mask's window must hold the
/// image's, its values lie within 0 to 1. A grade that changes nothing, a mask of 0 and what
/// lies outside the range leave every bit as it was.
///
/// # Safety
/// `image` is live; `grade` is readable; `mask` is NULL or live; `mask_channel` is NULL or
/// NUL-terminated; `opts` is NULL or valid; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_grade(
    image: *const DeepcutImage,
    grade: *const DeepcutGrade,
    mask: *const DeepcutFlat,
    mask_channel: *const c_char,
    opts: *const DeepcutOptions,
    out: *mut *mut DeepcutImage,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let img = unsafe { reference(image, "image") }?;
        let g: Grade = (*unsafe { reference(grade, "grade") }?).into();
        let o = unsafe { options(opts) }?;
        let channel = unsafe { channel_or_alpha(mask_channel) }?;
        let m = unsafe { mask.as_ref() }.map(|f| Mask {
            image: &f.flat,
            channel,
        });
        unsafe { put_deep(out, crate::ops::grade(&img.image, &g, m, &o)) }
    })
}

/// Grades the deep file `input` by `*grade` into `output`, a block of rows at a time; with
/// `mask` (a flat file path, or NULL), weighted by its channel `mask_channel` (NULL: `A`),
/// the mask of the input's frame (display window) and covering its data window.
///
/// # Safety
/// Paths are NULL (`mask` only) or NUL-terminated; `grade` is readable; as
/// `deepcut_file_flatten` otherwise.
#[no_mangle]
pub unsafe extern "C" fn deepcut_file_grade(
    input: *const c_char,
    grade: *const DeepcutGrade,
    mask: *const c_char,
    mask_channel: *const c_char,
    output: *const c_char,
    options: *const DeepcutFileOptions,
    callback: DeepcutProgressCallback,
    user_data: *mut c_void,
    summary: *mut DeepcutFileSummary,
) -> DeepcutStatus {
    guard(|| {
        let (input, output) = unsafe { (text(input, "input")?, text(output, "output")?) };
        let g: Grade = (*unsafe { reference(grade, "grade") }?).into();
        let channel = unsafe { channel_or_alpha(mask_channel) }?;
        let mask = match mask.is_null() {
            true => None,
            false => Some((Path::new(unsafe { text(mask, "mask") }?), channel)),
        };
        let fo = unsafe { file_options(options) }?;
        let m = &mut monitor(callback, user_data);
        let s = crate::files::grade(input, &g, mask, output, &fo, m)?;
        unsafe { put(summary, DeepcutFileSummary::of(&s)) }
    })
}
